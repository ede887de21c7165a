# device/dds: the IDL and its generated types, the DDS participant factory, the nact3d-device
# executable and the app-side DDS link. Fast DDS stays PRIVATE to these targets.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(HSC_FASTDDSGEN fastddsgen REQUIRED)

# --- IDL types, generated at build time into the build tree ----------------------------------
set(idl_file ${CMAKE_CURRENT_SOURCE_DIR}/device_topics.idl)
set(idl_out ${CMAKE_CURRENT_BINARY_DIR}/idl)
set(idl_sources
  ${idl_out}/device_topics.h
  ${idl_out}/device_topics.cxx
  ${idl_out}/device_topicsPubSubTypes.h
  ${idl_out}/device_topicsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${idl_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${idl_out}
  COMMAND ${HSC_FASTDDSGEN} -replace -d ${idl_out} ${idl_file}
  DEPENDS ${idl_file}
  COMMENT "fastddsgen device_topics.idl"
  VERBATIM)

# The generated sources alone (the lint build needs their headers, not their objects).
add_custom_target(hsc_device_idl_sources DEPENDS ${idl_sources})

# Internal to device/: only device/dds sources and its tests/benchmarks include these.
add_library(hsc_device_idl STATIC ${idl_sources})
target_include_directories(hsc_device_idl SYSTEM PUBLIC ${idl_out})
target_link_libraries(hsc_device_idl PUBLIC fastrtps fastcdr)
set_target_properties(hsc_device_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- DDS layer: conversions, participant factory, device node, DDS link ----------------------
# (the DeviceLink interface, DeviceHost and the in-process link are hsc_device's)
add_library(hsc_device_dds STATIC
  dds_device_link.cpp
  dds_entities.cpp
  device_node.cpp
  idl_conversions.cpp
  participant_factory.cpp
  round_trip_timing.cpp
  site_profile.cpp
  topic_qos.cpp)
# Their Impl classes hold listener types of an anonymous namespace, which GCC's
# -Wsubobject-linkage refuses in a file that is not the translation unit's main file.
set_source_files_properties(device_node.cpp round_trip_timing.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
hsc_target_warnings(hsc_device_dds)
target_link_libraries(hsc_device_dds PUBLIC hsc_device PRIVATE hsc_device_idl fastrtps fastcdr)
target_compile_definitions(hsc_device_dds PRIVATE
  HSC_DEFAULT_DDS_PROFILE="${CMAKE_SOURCE_DIR}/assets/dds/default-loopback.xml")

# --- the device process ----------------------------------------------------------------------
find_package(CLI11 REQUIRED)
add_executable(nact3d-device nact3d_device_main.cpp)
hsc_target_warnings(nact3d-device)
target_link_libraries(nact3d-device PRIVATE hsc_device_dds CLI11::CLI11)
hsc_sanitizer_defaults(nact3d-device FAST_DDS)
