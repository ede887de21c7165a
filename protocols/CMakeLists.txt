# hsc_protocols: protocol files, validation, allocation tables, schedules, eligibility, consent.
# May depend on: hsc_core, nlohmann-json (PRIVATE).
add_library(hsc_protocols INTERFACE)
hsc_include_root(hsc_protocols protocols INTERFACE)
target_link_libraries(hsc_protocols INTERFACE hsc_core)
