# Tests of device/ (label device): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_device_tests LABEL device
  SOURCES
    clock_test.cpp
    detail/visual_motor_memory_test.cpp
    device_command_line_test.cpp
    device_config_test.cpp
    device_loop_controls_test.cpp
    device_loop_safety_test.cpp
    device_loop_status_test.cpp
    device_loop_test.cpp
    device_loop_tick_test.cpp
    fault_text_test.cpp
    in_process_device_link_test.cpp
    loop_timing_test.cpp
    participant_spec_test.cpp
    period_stats_test.cpp
    real_time_test.cpp
    replay_participant_test.cpp
    rng_test.cpp
    safety_supervisor_test.cpp
    simulated_arm_test.cpp
    synthetic_participant_test.cpp
    synthetic_population_test.cpp
    unassisted_trials_test.cpp
    watchdog_test.cpp
  LIBS hsc_device hsc_protocols hsc_test_support)
target_compile_definitions(hsc_device_tests PRIVATE HSC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets"
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_device_tests nact3d-device)

# The participant models' learning rule and sanity checks (device/README.md, "Participant
# models"): trials through the lockstep harness, some assisted by the shipped criteria.
hsc_add_gtest(NAME hsc_participant_tests LABEL participants TIMEOUT 900
  SOURCES person_participant_test.cpp
  LIBS hsc_device hsc_protocols hsc_test_support)
target_compile_definitions(hsc_participant_tests PRIVATE HSC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")

# A person's mouse or gamepad as the participant at the simulated arm (device/human_input).
hsc_add_gtest(NAME hsc_device_human_input_tests LABEL human-input
  SOURCES human_input_test.cpp
  LIBS hsc_device hsc_test_support)

# Measured, never asserted: the cost of one tick, and the real-time loop against a bare
# clock_nanosleep loop in the same run (README: "Measured").
find_package(benchmark REQUIRED)
add_executable(hsc_device_benchmark device_loop_benchmark.cpp)
target_link_libraries(hsc_device_benchmark PRIVATE hsc_device benchmark::benchmark)
hsc_target_warnings(hsc_device_benchmark)
hsc_sanitizer_defaults(hsc_device_benchmark)

add_executable(hsc_device_loop_timing loop_timing_main.cpp)
target_link_libraries(hsc_device_loop_timing PRIVATE hsc_device Threads::Threads)
hsc_target_warnings(hsc_device_loop_timing)
hsc_sanitizer_defaults(hsc_device_loop_timing)

add_subdirectory(dds)

# Measured, never asserted: the synthetic population's unassisted outcomes against the paper's
# unassisted column (device/README.md, "Calibration").
add_executable(hsc_population_calibration population_calibration_main.cpp)
target_link_libraries(hsc_population_calibration PRIVATE hsc_device hsc_protocols)
hsc_target_warnings(hsc_population_calibration)
hsc_sanitizer_defaults(hsc_population_calibration)
