# hsc_device (and later the nact3d-device executable): IDL, 1 kHz device loop, safety,
# simulated arm, participant models, DDS and in-process device links.
# May depend on: hsc_core, Fast DDS (PRIVATE; generated types stay inside device/).
add_library(hsc_device STATIC
  clock.cpp
  device_config.cpp
  device_loop.cpp
  device_loop_controls.cpp
  device_loop_safety.cpp
  device_loop_status.cpp
  device_loop_tick.cpp
  fault_text.cpp
  loop_timing.cpp
  participant_spec.cpp
  period_stats.cpp
  real_time.cpp
  replay_participant.cpp
  safety_supervisor.cpp
  simulated_arm.cpp
  synthetic_participant.cpp
  synthetic_population.cpp
  unassisted_trials.cpp)
hsc_include_root(hsc_device device PUBLIC)
hsc_target_warnings(hsc_device)
find_package(Threads REQUIRED)
target_link_libraries(hsc_device PUBLIC hsc_core PRIVATE Threads::Threads)
add_subdirectory(dds)
