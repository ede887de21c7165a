# hsc_device: the 1 kHz device loop, safety, simulated arm, participant models, the device host,
# the DeviceLink interface and the in-process link: everything an in-process simulation needs,
# without Fast DDS (the DDS node, link and nact3d-device are device/dds).
# May depend on: hsc_base, hsc_core.
add_library(hsc_device STATIC
  clock.cpp
  device_command_line.cpp
  device_config.cpp
  device_host.cpp
  device_link.cpp
  device_loop.cpp
  device_loop_controls.cpp
  device_loop_safety.cpp
  device_loop_status.cpp
  device_loop_tick.cpp
  fault_text.cpp
  human_input.cpp
  in_process_device_link.cpp
  loop_timing.cpp
  participant_spec.cpp
  period_stats.cpp
  person_participant.cpp
  real_time.cpp
  replay_participant.cpp
  safety_supervisor.cpp
  simulated_arm.cpp
  synthetic_participant.cpp
  synthetic_population.cpp
  unassisted_trials.cpp)
# The earlier participant model keeps its own constants, named as the person model's are.
set_source_files_properties(synthetic_participant.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
hsc_include_root(hsc_device device PUBLIC)
hsc_target_warnings(hsc_device)
find_package(Threads REQUIRED)
target_link_libraries(hsc_device PUBLIC hsc_base hsc_core PRIVATE Threads::Threads)
add_subdirectory(dds)
