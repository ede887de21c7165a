# Tests of storage/ (label storage): one test file per source file, mirroring its path.
find_package(SQLite3 REQUIRED)

# A program that holds or writes the database, so tests can see a second program and a kill.
add_executable(hsc_storage_probe storage_probe_main.cpp)
target_link_libraries(hsc_storage_probe PRIVATE hsc_storage)
hsc_target_warnings(hsc_storage_probe)
hsc_sanitizer_defaults(hsc_storage_probe)

hsc_add_gtest(NAME hsc_storage_tests LABEL storage
  SOURCES
    audit_log_test.cpp
    csv_writer_test.cpp
    database_enrolment_test.cpp
    database_lock_test.cpp
    database_recovery_test.cpp
    database_sessions_test.cpp
    database_test.cpp
    detail/durable_file_test.cpp
    detail/recovery_codec_test.cpp
    device_chunk_codec_test.cpp
    exporter_test.cpp
    json_object_test.cpp
    record_fields_test.cpp
    record_sql_test.cpp
    records_test.cpp
    recovery_file_test.cpp
    recovery_import_test.cpp
    schema_test.cpp
    sqlite_connection_test.cpp
    trial_store_test.cpp
    trial_writer_recovery_test.cpp
    trial_writer_test.cpp
    trial_writer_thread_test.cpp
  LIBS hsc_storage hsc_test_support SQLite::SQLite3)
target_compile_definitions(hsc_storage_tests PRIVATE
  HSC_STORAGE_PROBE="$<TARGET_FILE:hsc_storage_probe>"
  HSC_EXPORT_CHECKER="${CMAKE_CURRENT_SOURCE_DIR}/export_roundtrip_check.py")
add_dependencies(hsc_storage_tests hsc_storage_probe)

# Benchmarks of the writer's budgets and of a whole-study export (not a test: run by hand).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(hsc_storage_benchmark storage_benchmark.cpp)
  target_link_libraries(hsc_storage_benchmark PRIVATE hsc_storage hsc_test_support benchmark::benchmark)
  hsc_target_warnings(hsc_storage_benchmark)
  hsc_sanitizer_defaults(hsc_storage_benchmark)
endif()

# The BIDS export (label bids): its files read back by Python's csv and json modules.
find_package(nlohmann_json 3 REQUIRED)
hsc_add_gtest(NAME hsc_bids_tests LABEL bids
  SOURCES bids_exporter_test.cpp
  LIBS hsc_storage hsc_test_support nlohmann_json::nlohmann_json)
target_compile_definitions(hsc_bids_tests PRIVATE
  HSC_BIDS_CHECKER="${CMAKE_CURRENT_SOURCE_DIR}/bids_roundtrip_check.py")
