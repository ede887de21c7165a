# Tests of device/dds (label device).
hsc_add_gtest(NAME hsc_device_dds_tests LABEL device USES_FAST_DDS
  SOURCES
    dds_device_link_test.cpp
    dds_entities_test.cpp
    idl_conversions_test.cpp
    latency_stats_test.cpp
    participant_factory_test.cpp
    round_trip_timing_test.cpp
  LIBS hsc_device_dds hsc_device_idl hsc_test_support_dds fastrtps)
target_compile_definitions(hsc_device_dds_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Tests that start the real nact3d-device (integration: one device process per case).
hsc_add_gtest(NAME hsc_device_dds_process_tests LABEL device USES_FAST_DDS TIMEOUT 60
  SOURCES
    device_link_test.cpp
    nact3d_device_test.cpp
  LIBS hsc_device_dds hsc_test_support_dds)
target_compile_definitions(hsc_device_dds_process_tests PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>"
  HSC_DEVICE_APP_PROBE="$<TARGET_FILE:hsc_device_app_probe>")
add_dependencies(hsc_device_dds_process_tests nact3d-device hsc_device_app_probe)

# A minimal app process for the tests that kill the app.
find_package(CLI11 REQUIRED)
add_executable(hsc_device_app_probe device_app_probe_main.cpp)
hsc_target_warnings(hsc_device_app_probe)
target_link_libraries(hsc_device_app_probe PRIVATE hsc_device_dds CLI11::CLI11)
hsc_sanitizer_defaults(hsc_device_app_probe FAST_DDS)

# The bare Fast DDS ping-pong the lockstep step round trip is measured against (not a test).
add_executable(hsc_dds_pingpong dds_pingpong_main.cpp)
hsc_target_warnings(hsc_dds_pingpong)
target_link_libraries(hsc_dds_pingpong PRIVATE hsc_device_dds hsc_device_idl fastrtps CLI11::CLI11)
hsc_sanitizer_defaults(hsc_dds_pingpong FAST_DDS)

# Lockstep step round trip against the bare ping-pong, same run (a benchmark, not a test).
add_executable(hsc_lockstep_latency lockstep_latency_main.cpp)
hsc_target_warnings(hsc_lockstep_latency)
target_link_libraries(hsc_lockstep_latency PRIVATE hsc_device_dds hsc_device_idl hsc_test_support
  fastrtps CLI11::CLI11)
target_compile_definitions(hsc_lockstep_latency PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>"
  HSC_DDS_PINGPONG="$<TARGET_FILE:hsc_dds_pingpong>")
add_dependencies(hsc_lockstep_latency nact3d-device hsc_dds_pingpong)
hsc_sanitizer_defaults(hsc_lockstep_latency FAST_DDS)

# The person's input device over DDS to the real nact3d-device (label human-input).
hsc_add_gtest(NAME hsc_device_dds_human_input_tests LABEL human-input USES_FAST_DDS TIMEOUT 60
  SOURCES handle_input_over_dds_test.cpp
  LIBS hsc_device_dds hsc_test_support_dds)
target_compile_definitions(hsc_device_dds_human_input_tests PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_device_dds_human_input_tests nact3d-device)

# The site profile: a host folder's config and DDS Security between the real nact3d-device and
# the link on loopback (label site; the credentials come from hsc_app's site init).
hsc_add_gtest(NAME hsc_site_profile_tests LABEL site USES_FAST_DDS TIMEOUT 120
  SOURCES site_profile_test.cpp
  LIBS hsc_device_dds hsc_app hsc_test_support_dds)
target_compile_definitions(hsc_site_profile_tests PRIVATE
  HSC_NACT3D_DEVICE="$<TARGET_FILE:nact3d-device>")
add_dependencies(hsc_site_profile_tests nact3d-device)

# A site observer printing the device's mode as it changes (the two-host test's robot-side eye).
add_executable(hsc_site_status_watch site_status_watch_main.cpp)
hsc_target_warnings(hsc_site_status_watch)
target_link_libraries(hsc_site_status_watch PRIVATE hsc_device_dds hsc_device_idl fastrtps
  CLI11::CLI11)
hsc_sanitizer_defaults(hsc_site_status_watch FAST_DDS)
