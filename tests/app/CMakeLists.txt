# Tests of app/ (label app): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_app_tests LABEL app
  SOURCES
    cli/session_command_test.cpp
    cli/station_commands_test.cpp
    session/latest_value_test.cpp
    session/parameter_mapping_test.cpp
    session/session_runner_test.cpp
    session/session_state_machine_test.cpp
    session/task_integrator_test.cpp
  LIBS hsc_app hsc_test_support
  TIMEOUT 300)
target_compile_definitions(hsc_app_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
