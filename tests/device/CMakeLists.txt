# Tests of device/ (label device): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_device_tests LABEL device
  SOURCES
    clock_test.cpp
    device_config_test.cpp
    device_loop_test.cpp
    participant_spec_test.cpp
    period_stats_test.cpp
    real_time_test.cpp
    replay_participant_test.cpp
    rng_test.cpp
    safety_supervisor_test.cpp
    simulated_arm_test.cpp
    spsc_ring_test.cpp
    synthetic_participant_test.cpp
    triple_buffer_test.cpp
    watchdog_test.cpp
  LIBS hsc_device hsc_test_support)
add_subdirectory(dds)
