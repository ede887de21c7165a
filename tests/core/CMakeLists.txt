# Tests of core/ (label core): one test file per source file, mirroring its path.
# TIMEOUT: the 100-start swing-ups (in chunks of 25) and the MIG re-simulation statistics take
# about a second each in release but up to ~45 s under ASan on a loaded 2-core machine.
hsc_add_gtest(NAME hsc_core_tests LABEL core TIMEOUT 300
  SOURCES
    control/cost_test.cpp
    control/horizon_test.cpp
    control/lqr_test.cpp
    control/nominal_controller_test.cpp
    control/sac_phase_states_test.cpp
    control/sac_test.cpp
    filter/criterion_params_test.cpp
    filter/criterion_test.cpp
    filter/filter_tick_test.cpp
    filter/hybrid_filter_test.cpp
    filter/mig_criterion_test.cpp
    filter/ocip_criterion_test.cpp
    filter/offline_reevaluation_test.cpp
    filter/shared_control_test.cpp
    metrics/ergodic_metric_test.cpp
    metrics/trial_metrics_test.cpp
    metrics/trial_metrics_accumulator_test.cpp
    model/cart_pendulum_test.cpp
    model/sin_cos_shift_test.cpp
    records/trial_status_test.cpp
  LIBS hsc_core hsc_test_support)
target_include_directories(hsc_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Benchmark of the filter tick (built, not run by ctest): hsc_core_bench --benchmark_format=json
find_package(benchmark REQUIRED)
add_executable(hsc_core_bench bench/core_bench.cpp)
target_link_libraries(hsc_core_bench PRIVATE hsc_core benchmark::benchmark)
target_include_directories(hsc_core_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
hsc_target_warnings(hsc_core_bench)
hsc_sanitizer_defaults(hsc_core_bench)
