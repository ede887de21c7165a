# hsc_device (and later the nact3d-device executable): IDL, 1 kHz device loop, safety,
# simulated arm, participant models, DDS and in-process device links.
# May depend on: hsc_core, Fast DDS (PRIVATE; generated types stay inside device/).
add_library(hsc_device INTERFACE)
hsc_include_root(hsc_device device INTERFACE)
target_link_libraries(hsc_device INTERFACE hsc_core)
add_subdirectory(dds)
