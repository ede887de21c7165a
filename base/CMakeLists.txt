# hsc_base: the small pieces several folders share (lock-free hand-offs between threads).
# May depend on: the standard library only (tests/architecture checks the includes). Every other
# folder may depend on it; it depends on none of them.
add_library(hsc_base INTERFACE)
hsc_include_root(hsc_base base INTERFACE)
