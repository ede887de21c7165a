# Tests of app/ (label app): one test file per source file, mirroring its path.
hsc_add_gtest(NAME hsc_app_tests LABEL app
  SOURCES
    session/latest_value_test.cpp
    session/parameter_mapping_test.cpp
    session/session_runner_test.cpp
    session/session_state_machine_test.cpp
    session/task_integrator_test.cpp
  LIBS hsc_app hsc_test_support)
target_compile_definitions(hsc_app_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
