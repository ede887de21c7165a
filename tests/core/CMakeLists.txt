# Tests of core/ (label core): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_core_tests LABEL core
  SOURCES
    model/cart_pendulum_test.cpp
  LIBS hsc_core hsc_test_support)
