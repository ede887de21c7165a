# hsc_storage: SQLite schema, migrations, writer thread, recovery, CSV export.
# May depend on: hsc_core, hsc_protocols, SQLite and zlib (PRIVATE).
add_library(hsc_storage INTERFACE)
hsc_include_root(hsc_storage storage INTERFACE)
target_link_libraries(hsc_storage INTERFACE hsc_core hsc_protocols)
