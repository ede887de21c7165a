# The operator application `hsc`: CLI, session runner, demo, simulate, timing self-test.
# hsc_app holds everything but main(), so tests link the same code the program runs.
# May depend on every hsc_* library, CLI11, spdlog/fmt (PRIVATE).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(hsc_app STATIC
  cli/demo_command.cpp
  cli/device_process.cpp
  cli/report_command.cpp
  cli/session_command.cpp
  cli/session_display.cpp
  cli/station.cpp
  cli/station_commands.cpp
  session/parameter_mapping.cpp
  session/session_runner.cpp
  session/session_setup.cpp
  session/session_state_machine.cpp
  session/storage_sink.cpp
  session/task_integrator.cpp
  session/trial_parameters.cpp)
hsc_include_root(hsc_app app PUBLIC)
hsc_target_warnings(hsc_app)
target_compile_definitions(hsc_app PRIVATE HSC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
target_link_libraries(hsc_app
  PUBLIC hsc_core hsc_protocols hsc_storage hsc_device hsc_device_dds hsc_ui Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(hsc main.cpp)
hsc_target_warnings(hsc)
target_link_libraries(hsc PRIVATE hsc_app CLI11::CLI11)
hsc_sanitizer_defaults(hsc FAST_DDS)
add_dependencies(hsc nact3d-device)
