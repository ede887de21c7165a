# hsc_storage: SQLite schema, migrations, writer thread, recovery, CSV export.
# Its records are plain types the app maps protocol types into; the records core defines (a
# trial's status and metrics, the device sample) it stores as they are, so it uses base's and
# core's headers. SQLite, zlib and nlohmann-json are PRIVATE.
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(hsc_storage STATIC
  audit_log.cpp
  bids_exporter.cpp
  csv_writer.cpp
  database.cpp
  database_enrolment.cpp
  database_lock.cpp
  database_recovery.cpp
  database_sessions.cpp
  detail/database_rows.cpp
  detail/durable_file.cpp
  detail/recovery_codec.cpp
  device_chunk_codec.cpp
  exporter.cpp
  json_object.cpp
  records.cpp
  record_sql.cpp
  recovery_file.cpp
  recovery_import.cpp
  schema.cpp
  sqlite_connection.cpp
  trial_store.cpp
  trial_writer.cpp
  trial_writer_recovery.cpp
  trial_writer_thread.cpp)
hsc_include_root(hsc_storage storage PUBLIC)
hsc_target_warnings(hsc_storage)
target_link_libraries(hsc_storage
  PUBLIC hsc_base hsc_core Threads::Threads
  PRIVATE SQLite::SQLite3 ZLIB::ZLIB nlohmann_json::nlohmann_json)
