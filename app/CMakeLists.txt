# The operator application `hsc`: CLI, session runner, demo, simulate, timing self-test.
# hsc_app holds everything but main(), so tests link the same code the program runs.
# May depend on every hsc_* library, CLI11, spdlog/fmt (PRIVATE).
add_library(hsc_app STATIC
  session/parameter_mapping.cpp
  session/session_runner.cpp
  session/session_state_machine.cpp
  session/task_integrator.cpp)
hsc_include_root(hsc_app app PUBLIC)
hsc_target_warnings(hsc_app)
target_link_libraries(hsc_app PUBLIC hsc_core hsc_protocols hsc_storage hsc_device hsc_device_dds
  hsc_ui Threads::Threads)
