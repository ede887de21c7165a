# hsc_ui: participant display, operator console, report figures, replay video.
# May depend on: hsc_core, OpenCV (PRIVATE).
add_library(hsc_ui INTERFACE)
hsc_include_root(hsc_ui ui INTERFACE)
target_link_libraries(hsc_ui INTERFACE hsc_core)
