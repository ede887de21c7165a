# hsc_protocols: protocol files, validation, allocation tables, schedules, eligibility, consent.
# May depend on: hsc_base, hsc_core, nlohmann-json (PRIVATE).
find_package(nlohmann_json 3.10 REQUIRED)
add_library(hsc_protocols STATIC
  allocation.cpp
  detail/json_fields.cpp
  detail/schedule_sections.cpp
  detail/settings_sections.cpp
  detail/strict_json.cpp
  detail/study_sections.cpp
  eligibility.cpp
  enrolment.cpp
  protocol.cpp
  protocol_loader.cpp
  schedule.cpp
  text_file.cpp)
hsc_include_root(hsc_protocols protocols PUBLIC)
hsc_target_warnings(hsc_protocols)
target_link_libraries(hsc_protocols PUBLIC hsc_base hsc_core
  PRIVATE nlohmann_json::nlohmann_json)
