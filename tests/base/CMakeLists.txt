# Tests of base/ (label base): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_base_tests LABEL base
  SOURCES
    child_process_test.cpp
    sha256_test.cpp
    spsc_ring_test.cpp
    triple_buffer_test.cpp
    utc_time_test.cpp
  LIBS hsc_base hsc_test_support)
