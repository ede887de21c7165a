# Tests of device/ (label device): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_device_tests LABEL device
  SOURCES
    device_loop_test.cpp
  LIBS hsc_device hsc_test_support)
add_subdirectory(dds)
