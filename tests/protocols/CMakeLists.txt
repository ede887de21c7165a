# Tests of protocols/ (label protocols): one test file per source file, mirroring its path.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
hsc_add_gtest(NAME hsc_protocols_tests LABEL protocols
  SOURCES
    allocation_test.cpp
    detail/json_fields_test.cpp
    detail/schedule_sections_test.cpp
    detail/settings_sections_test.cpp
    detail/strict_json_test.cpp
    detail/study_sections_test.cpp
    eligibility_test.cpp
    enrolment_test.cpp
    protocol_loader_fuzz_test.cpp
    protocol_loader_test.cpp
    protocol_test.cpp
    schedule_test.cpp
    settings_test.cpp
    text_file_test.cpp
  LIBS hsc_protocols hsc_test_support nlohmann_json::nlohmann_json Boost::headers)
target_compile_definitions(hsc_protocols_tests PRIVATE HSC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
