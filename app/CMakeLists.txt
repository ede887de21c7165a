# The operator application `hsc`: CLI, session runner, demo, simulate, timing self-test.
# May depend on every hsc_* library, CLI11, spdlog/fmt (PRIVATE).
add_library(hsc_app INTERFACE)
hsc_include_root(hsc_app app INTERFACE)
target_link_libraries(hsc_app INTERFACE hsc_core hsc_protocols hsc_storage hsc_device hsc_ui)
