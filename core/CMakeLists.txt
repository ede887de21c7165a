# hsc_core: the control science. Pure computation: the standard library and Eigen
# headers only; no I/O, threads, DDS, OpenCV or SQLite (tests/architecture checks the includes).
# Eigen is PUBLIC by design: the task state, inputs and horizons are Eigen types in the API.
add_library(hsc_core STATIC
  control/cost.cpp
  control/horizon.cpp
  control/lqr.cpp
  control/nominal_controller.cpp
  control/sac_phase_states.cpp
  control/sac.cpp
  filter/criterion.cpp
  filter/criterion_params.cpp
  filter/filter_tick.cpp
  filter/hybrid_filter.cpp
  filter/mig_criterion.cpp
  filter/ocip_criterion.cpp
  filter/offline_reevaluation.cpp
  filter/shared_control.cpp
  metrics/ergodic_metric.cpp
  metrics/trial_metrics.cpp
  metrics/trial_metrics_accumulator.cpp
  model/cart_pendulum.cpp)
hsc_include_root(hsc_core core PUBLIC)
hsc_target_warnings(hsc_core)
target_link_libraries(hsc_core PUBLIC Eigen3::Eigen)
# -O3 for the optimised builds: more inlining of Eigen's fixed-size kernels in the scalar horizon
# code than -O2 (the lane loops, kept rolled by `#pragma GCC unroll 1` so that the loop vectoriser
# takes them, vectorise at either level). No -ffast-math and no FMA (the baseline x86-64 target has none, and ISO C++
# mode leaves -ffp-contract off), so every result is the same bits as at -O2: stored decisions
# re-evaluate bit for bit (core/README.md, "Performance"). The sanitizer build keeps its -O1 and
# full instrumentation here too: the lanes are plain loops over plain arrays, as cheap at -O1 as
# the scalar code, so nothing in core needs a different optimisation level to be tested in time.
if(NOT HSC_SANITIZE)
  target_compile_options(hsc_core PRIVATE "$<$<CONFIG:RelWithDebInfo,Release>:-O3;-ffp-contract=off>")
endif()
