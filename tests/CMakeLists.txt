find_package(GTest REQUIRED)
find_package(fastrtps REQUIRED)
include(GoogleTest)

# --- tests/support: helpers every test may use -----------------------------------------------
add_library(hsc_test_support STATIC
  support/child_process.cpp
  support/dds_domain.cpp
  support/dds_test_profile.cpp
  support/include_policy.cpp
  support/process_sockets.cpp
  support/small_file_system.cpp
  support/temp_dir.cpp
  support/two_hosts.cpp
  support/xwd_image.cpp)
hsc_include_root(hsc_test_support tests PUBLIC)
hsc_target_warnings(hsc_test_support)
target_compile_definitions(hsc_test_support PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(hsc_test_support PUBLIC hsc_allocation_counter hsc_base Threads::Threads)

# LoadTestDdsProfile(): the only helper that needs Fast DDS.
add_library(hsc_test_support_dds STATIC support/dds_test_profile_loader.cpp)
hsc_target_warnings(hsc_test_support_dds)
target_link_libraries(hsc_test_support_dds PUBLIC hsc_test_support PRIVATE fastrtps)

add_executable(hsc_dds_probe support/dds_probe_main.cpp)
hsc_target_warnings(hsc_dds_probe)
target_link_libraries(hsc_dds_probe PRIVATE hsc_test_support_dds fastrtps)
hsc_sanitizer_defaults(hsc_dds_probe FAST_DDS)

add_executable(hsc_domain_lease_probe support/domain_lease_probe_main.cpp)
hsc_target_warnings(hsc_domain_lease_probe)
target_link_libraries(hsc_domain_lease_probe PRIVATE hsc_test_support)
hsc_sanitizer_defaults(hsc_domain_lease_probe)

hsc_add_gtest(NAME hsc_support_tests LABEL support
  SOURCES
    support/allocation_counter_test.cpp
    support/child_process_test.cpp
    support/dds_domain_test.cpp
    support/include_policy_test.cpp
    support/process_sockets_test.cpp
    support/small_file_system_test.cpp
    support/temp_dir_test.cpp
    support/xwd_image_test.cpp
  LIBS hsc_test_support Eigen3::Eigen)
target_compile_definitions(hsc_support_tests PRIVATE
  HSC_DOMAIN_LEASE_PROBE="$<TARGET_FILE:hsc_domain_lease_probe>")
add_dependencies(hsc_support_tests hsc_domain_lease_probe)

hsc_add_gtest(NAME hsc_support_dds_tests LABEL support USES_FAST_DDS
  SOURCES support/dds_test_profile_test.cpp
  LIBS hsc_test_support_dds fastrtps)
target_compile_definitions(hsc_support_dds_tests PRIVATE HSC_DDS_PROBE="$<TARGET_FILE:hsc_dds_probe>")
add_dependencies(hsc_support_dds_tests hsc_dds_probe)

# --- tests/architecture: rules about the code base itself ------------------------------------
hsc_add_gtest(NAME hsc_architecture_tests LABEL architecture
  SOURCES
    architecture/base_includes_test.cpp
    architecture/core_includes_test.cpp
    architecture/folder_dependencies_test.cpp
  LIBS hsc_test_support)
target_compile_definitions(hsc_architecture_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# --- one folder of tests per source folder ----------------------------------------------------
add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(protocols)
add_subdirectory(storage)
add_subdirectory(device)
add_subdirectory(ui)
add_subdirectory(app)
