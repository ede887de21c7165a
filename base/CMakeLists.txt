# hsc_base: the small pieces several folders share (lock-free hand-offs between threads, SHA-256, UTC
# time and dates as text, child processes).
# May depend on: the standard library only in its headers; its .cpp files may use the libraries
# linked PRIVATE here, OpenSSL's libcrypto, and POSIX (tests/architecture checks the includes). Every other
# folder may depend on it; it depends on none of them.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(hsc_base STATIC
  child_process.cpp
  sha256.cpp
  utc_time.cpp)
hsc_include_root(hsc_base base PUBLIC)
hsc_target_warnings(hsc_base)
target_link_libraries(hsc_base PRIVATE OpenSSL::Crypto)
