# Tests of app/ (label app): one test file per source file, mirroring its path.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
hsc_add_gtest(NAME hsc_app_tests LABEL app
  SOURCES
    cli/command_line_test.cpp
    cli/science_criteria_test.cpp
    cli/science_data_test.cpp
    cli/science_format_test.cpp
    cli/science_report_test.cpp
    cli/session_command_test.cpp
    cli/simulate_command_test.cpp
    cli/session_display_test.cpp
    cli/set_outcomes_test.cpp
    cli/station_commands_test.cpp
    cli/station_test.cpp
    session/parameter_mapping_test.cpp
    session/session_runner_test.cpp
    session/session_setup_test.cpp
    session/session_state_machine_test.cpp
    session/storage_sink_test.cpp
    session/trial_parameters_test.cpp
  LIBS hsc_app hsc_test_support nlohmann_json::nlohmann_json CLI11::CLI11
  TIMEOUT 300)
target_compile_definitions(hsc_app_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The hsc program with real processes (nact3d-device over DDS on loopback).
find_package(SQLite3 REQUIRED)
hsc_add_gtest(NAME hsc_program_tests LABEL app USES_FAST_DDS
  SOURCES main_test.cpp
  LIBS hsc_device hsc_test_support SQLite::SQLite3 nlohmann_json::nlohmann_json
  TIMEOUT 400)
target_compile_definitions(hsc_program_tests PRIVATE
  HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>"
  HSC_WINDOW_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/tests/ui/window_probe.lsan.supp")
add_dependencies(hsc_program_tests hsc nact3d-device)

# hsc check-timing in-process, with the real nact3d-device and the bare echo (hsc dds-echo).
find_package(nlohmann_json REQUIRED)
hsc_add_gtest(NAME hsc_check_timing_tests LABEL app USES_FAST_DDS
  SOURCES
    cli/check_timing_command_test.cpp
    cli/check_timing_dds_test.cpp
    cli/check_timing_decisions_test.cpp
    cli/check_timing_figure_test.cpp
    cli/check_timing_frame_test.cpp
    cli/check_timing_loop_test.cpp
    cli/check_timing_storage_test.cpp
    timing/decision_timing_test.cpp
  LIBS hsc_app hsc_test_support
  TIMEOUT 120)
target_compile_definitions(hsc_check_timing_tests PRIVATE
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>"
  HSC_WINDOW_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/tests/ui/window_probe.lsan.supp")
target_link_libraries(hsc_check_timing_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(hsc_check_timing_tests hsc nact3d-device)

# hsc export --bids of a short simulated study, checked by the official BIDS validator (label
# bids). The validator is installed under the build tree by tools/install-bids-validator.sh (npm,
# needs Debian's nodejs) when the test first runs.
hsc_add_gtest(NAME hsc_bids_validator_tests LABEL bids
  SOURCES cli/bids_validator_test.cpp
  LIBS hsc_app hsc_test_support nlohmann_json::nlohmann_json CLI11::CLI11
  TIMEOUT 300)
target_compile_definitions(hsc_bids_validator_tests PRIVATE
  HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HSC_BIDS_VALIDATOR_DIR="${CMAKE_BINARY_DIR}/bids-validator"
  HSC_BIDS_CHECKER="${CMAKE_SOURCE_DIR}/tests/storage/bids_roundtrip_check.py")

# The science report's statistics (label statistics): the tests, the comparisons, the ANOVAs, and
# the whole report against R (tools/science-report.R run by Rscript, skipped without it).
hsc_add_gtest(NAME hsc_statistics_tests LABEL statistics
  SOURCES
    cli/science_anova_test.cpp
    cli/science_comparisons_test.cpp
    cli/science_statistics_test.cpp
    ../tools/science_report_r_test.cpp
  LIBS hsc_app hsc_test_support nlohmann_json::nlohmann_json
  TIMEOUT 120)
target_compile_definitions(hsc_statistics_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# A person at the mouse (`hsc session run --arm mouse`) under xvfb-run, moved by xdotool.
hsc_add_gtest(NAME hsc_human_input_program_tests LABEL human-input
  SOURCES cli/participant_input_test.cpp
  LIBS hsc_app hsc_test_support SQLite::SQLite3 nlohmann_json::nlohmann_json
  TIMEOUT 300)
target_compile_definitions(hsc_human_input_program_tests PRIVATE
  HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  HSC_WINDOW_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/tests/ui/window_probe.lsan.supp")
add_dependencies(hsc_human_input_program_tests hsc)

# Measured, never asserted: a pointer change to the cart moving on the participant frame.
add_executable(hsc_human_input_latency cli/participant_input_latency_main.cpp)
hsc_target_warnings(hsc_human_input_latency)
find_package(X11 REQUIRED)
target_link_libraries(hsc_human_input_latency PRIVATE hsc_app X11::X11)
hsc_sanitizer_defaults(hsc_human_input_latency)

# The session runner against the real nact3d-device in lockstep over DDS.
hsc_add_gtest(NAME hsc_app_dds_tests LABEL app USES_FAST_DDS
  SOURCES session/session_runner_setup_test.cpp
  LIBS hsc_app hsc_device_dds hsc_test_support_dds
  TIMEOUT 180)
target_include_directories(hsc_app_dds_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/device/dds)
target_compile_definitions(hsc_app_dds_tests PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_app_dds_tests nact3d-device)

# The display loop with a gamepad through SDL's virtual joystick (label human-input).
find_package(SDL2 REQUIRED)
hsc_add_gtest(NAME hsc_human_input_app_tests LABEL human-input USES_FAST_DDS
  SOURCES cli/session_display_input_test.cpp
  LIBS hsc_app hsc_device_dds hsc_test_support_dds SDL2::SDL2
  TIMEOUT 120)
target_include_directories(hsc_human_input_app_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/device/dds)
target_compile_definitions(hsc_human_input_app_tests PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_human_input_app_tests nact3d-device)

# The site's credentials and its DDS Security profile (label site; the two-host test needs root
# for its network namespaces).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
hsc_add_gtest(NAME hsc_site_tests LABEL site USES_FAST_DDS
  SOURCES
    cli/check_timing_dds_site_test.cpp
    site/site_credentials_test.cpp
  LIBS hsc_app hsc_test_support OpenSSL::Crypto nlohmann_json::nlohmann_json
  TIMEOUT 240)
target_compile_definitions(hsc_site_tests PRIVATE
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_site_tests hsc nact3d-device)

# Two hosts: network namespaces and a veth pair made by the test (root), nact3d-device in one,
# hsc and the intruders (the device tests' app probe) in the other. tests/support/two_hosts's
# own test is here too: it needs root, as these do.
hsc_add_gtest(NAME hsc_site_network_tests LABEL site USES_FAST_DDS
  SOURCES
    site/site_network_test.cpp
    ../support/two_hosts_test.cpp
  LIBS hsc_app hsc_test_support SQLite::SQLite3 nlohmann_json::nlohmann_json
  TIMEOUT 240)
target_compile_definitions(hsc_site_network_tests PRIVATE
  HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>"
  HSC_DEVICE_APP_PROBE="$<TARGET_FILE:hsc_device_app_probe>"
  HSC_SITE_STATUS_WATCH="$<TARGET_FILE:hsc_site_status_watch>")
add_dependencies(hsc_site_network_tests hsc nact3d-device hsc_device_app_probe
  hsc_site_status_watch)

# `hsc check-timing --site` across a link on one machine, for measuring by hand (root).
add_executable(hsc_site_link_timing site/site_link_timing_main.cpp)
hsc_target_warnings(hsc_site_link_timing)
target_link_libraries(hsc_site_link_timing PRIVATE hsc_app hsc_test_support)
target_compile_definitions(hsc_site_link_timing PRIVATE
  HSC_BIN="$<TARGET_FILE:hsc>"
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_site_link_timing hsc nact3d-device)
hsc_sanitizer_defaults(hsc_site_link_timing)

# The operator station (`hsc station`, label station): a clinic day driven through the window on
# Qt's offscreen platform, and the screens photographed under xvfb-run.
find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
hsc_add_gtest(NAME hsc_station_tests LABEL station NO_MAIN
  SOURCES
    station/station_command_test.cpp
    station/station_window_test.cpp
    station/qt_test_main.cpp
  LIBS hsc_station hsc_test_support Qt5::Test
  TIMEOUT 300)
target_compile_definitions(hsc_station_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HSC_QT_OFFSCREEN)
# The Session screen against a real nact3d-device over DDS (the test profile, a leased domain),
# the device lost, a full disk (a tmpfs; skipped when not root).
hsc_add_gtest(NAME hsc_station_session_tests LABEL station NO_MAIN USES_FAST_DDS
  SOURCES station/session_page_test.cpp station/qt_test_main.cpp
  LIBS hsc_station hsc_test_support Qt5::Test SDL2::SDL2
  TIMEOUT 300)
target_compile_definitions(hsc_station_session_tests PRIVATE
  HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" HSC_QT_OFFSCREEN
  HSC_DEVICE_BIN="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_station_session_tests nact3d-device)
# A station test binary with its own main, run under xvfb-run on a 1400 x 800 screen as one CTest
# test of label station. Under the sanitizer build, as the other window tests: libxkbcommon-x11
# reads past a string through strndup (third-party), so that one interceptor is off.
function(hsc_add_station_xvfb_test target source test_name)
  add_executable(${target} ${source} station/qt_test_main.cpp)
  hsc_target_warnings(${target})
  hsc_sanitizer_defaults(${target})
  target_link_libraries(${target} PRIVATE hsc_station hsc_test_support Qt5::Test GTest::gtest)
  target_compile_definitions(${target} PRIVATE
    HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HSC_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME ${test_name}
    COMMAND xvfb-run -a -s "-screen 0 1400x800x24" $<TARGET_FILE:${target}>)
  # A GTEST_SKIP is reported by CTest as skipped, not passed.
  set_tests_properties(${test_name} PROPERTIES
    LABELS station TIMEOUT 300
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/ui/window_probe.lsan.supp;ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:intercept_strndup=0")
endfunction()
hsc_add_station_xvfb_test(hsc_station_screens_tests station/station_screens_test.cpp
  StationScreens.EachScreenOfAClinicDayIsDrawnShowingWhatItIsFor)
# A person's mouse at the station, the X pointer moved by xdotool.
hsc_add_station_xvfb_test(hsc_station_mouse_tests station/station_mouse_test.cpp
  StationMouse.APersonsMouseOverTheParticipantWindowPushesTheStoredCartRightThenLeft)
