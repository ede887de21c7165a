# The operator application `hsc`: CLI, session runner, demo, simulate, timing self-test.
# hsc_app holds everything but main(), so tests link the same code the program runs.
# May depend on every hsc_* library, CLI11, spdlog/fmt (PRIVATE).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# The heap allocation counter (app/timing/allocation_counter.hpp): its own target, so that
# each executable linking it (hsc, every test) has exactly one malloc interposer.
add_library(hsc_allocation_counter STATIC timing/allocation_counter.cpp)
hsc_include_root(hsc_allocation_counter app PUBLIC)
hsc_target_warnings(hsc_allocation_counter)

add_library(hsc_app STATIC
  cli/check_timing_command.cpp
  cli/check_timing_dds.cpp
  cli/check_timing_decisions.cpp
  cli/check_timing_figure.cpp
  cli/check_timing_frame.cpp
  cli/check_timing_loop.cpp
  cli/check_timing_storage.cpp
  cli/command_line.cpp
  cli/demo_command.cpp
  cli/device_process.cpp
  cli/participant_input.cpp
  cli/play_command.cpp
  cli/report_command.cpp
  cli/science_anova.cpp
  cli/science_comparisons.cpp
  cli/science_criteria.cpp
  cli/science_data.cpp
  cli/science_format.cpp
  cli/science_report.cpp
  cli/science_statistics.cpp
  cli/session_command.cpp
  cli/session_display.cpp
  cli/set_outcomes.cpp
  cli/simulate_command.cpp
  cli/site_command.cpp
  cli/station.cpp
  cli/station_commands.cpp
  session/parameter_mapping.cpp
  session/session_runner.cpp
  session/session_runner_exchange.cpp
  session/session_runner_health.cpp
  session/session_runner_setup.cpp
  session/session_runner_tick.cpp
  session/session_setup.cpp
  session/session_state_machine.cpp
  session/storage_sink.cpp
  session/trial_parameters.cpp
  site/site_credentials.cpp
  timing/decision_timing.cpp)
hsc_include_root(hsc_app app PUBLIC)
hsc_target_warnings(hsc_app)
target_compile_definitions(hsc_app PRIVATE HSC_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
# The program's version, stored with every session (sessions.software_version) and shown by
# `hsc --version`: the project's own, written once in the top-level CMakeLists.txt.
target_compile_definitions(hsc_app PUBLIC HSC_SOFTWARE_VERSION="hsc-trainer ${PROJECT_VERSION}")
target_link_libraries(hsc_app
  PUBLIC hsc_base hsc_core hsc_protocols hsc_storage hsc_device hsc_device_dds hsc_ui Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(hsc_app PUBLIC hsc_allocation_counter)  # check-timing's decision figures

find_package(Boost 1.74 REQUIRED)
target_link_libraries(hsc_app PRIVATE Boost::headers)
target_link_libraries(hsc_app PRIVATE CLI11::CLI11)  # cli/command_line
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(hsc_app PRIVATE OpenSSL::Crypto)  # site/site_credentials

# The operator station's window (`hsc station`, station/): Qt 5 Widgets, the Qt major version
# Debian 12's OpenCV highgui links (libopencv_highgui.so.406 → libQt5Widgets), since one process
# holds one Qt (app/README.md, "hsc station").
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
add_library(hsc_station STATIC
  station/participant_window.cpp
  station/session_page.cpp
  station/station_command.cpp
  station/station_window.cpp)
hsc_target_warnings(hsc_station)
target_compile_definitions(hsc_station PUBLIC QT_NO_KEYWORDS)
target_link_libraries(hsc_station PUBLIC hsc_app Qt5::Widgets PRIVATE CLI11::CLI11)

add_executable(hsc main.cpp)
hsc_target_warnings(hsc)
target_link_libraries(hsc PRIVATE hsc_app hsc_station CLI11::CLI11)
hsc_sanitizer_defaults(hsc FAST_DDS)
add_dependencies(hsc nact3d-device)
