# Tests of ui/ (label ui): one test file per source file, mirroring its path.
include(HscOpenCV)
hsc_find_opencv(core imgcodecs videoio)
find_package(benchmark REQUIRED)

# Opens the participant and console windows and reports the keys it receives (window tests).
add_executable(hsc_ui_window_probe window_probe_main.cpp)
hsc_target_warnings(hsc_ui_window_probe)
target_link_libraries(hsc_ui_window_probe PRIVATE hsc_ui)
hsc_sanitizer_defaults(hsc_ui_window_probe)

# The window test starts a private Xvfb; it may take several seconds on a loaded machine.
hsc_add_gtest(NAME hsc_ui_tests LABEL ui TIMEOUT 180
  SOURCES
    detail/plot_test.cpp
    figures_test.cpp
    frame_pacer_test.cpp
    image_test.cpp
    offscreen_sinks_test.cpp
    operator_console_test.cpp
    operator_intent_test.cpp
    operator_keys_test.cpp
    runner_state_test.cpp
    participant_display_test.cpp
    replay_video_test.cpp
    scene_geometry_test.cpp
    window_sink_test.cpp
  LIBS hsc_ui hsc_test_support hsc::opencv_core hsc::opencv_imgcodecs hsc::opencv_videoio)
target_compile_definitions(hsc_ui_tests PRIVATE
  HSC_UI_WINDOW_PROBE="$<TARGET_FILE:hsc_ui_window_probe>"
  HSC_UI_PROBE_LSAN_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/window_probe.lsan.supp")
add_dependencies(hsc_ui_tests hsc_ui_window_probe)

# The gamepad through SDL's virtual joystick (label human-input).
find_package(SDL2 REQUIRED)
hsc_add_gtest(NAME hsc_ui_human_input_tests LABEL human-input
  SOURCES gamepad_input_test.cpp
  LIBS hsc_ui hsc_test_support SDL2::SDL2)

# Draw times and video throughput (run by hand; figures in ui/README.md).
add_executable(hsc_ui_benchmarks ui_benchmark.cpp)
hsc_target_warnings(hsc_ui_benchmarks)
target_link_libraries(hsc_ui_benchmarks PRIVATE hsc_ui hsc_test_support benchmark::benchmark)
hsc_sanitizer_defaults(hsc_ui_benchmarks)
