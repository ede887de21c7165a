# hsc_ui: participant display, operator console, report figures, replay video.
# May depend on: hsc_core, OpenCV (PRIVATE: the public headers speak hsc::ui::Image, not cv::Mat).
include(HscOpenCV)
hsc_find_opencv(core imgproc imgcodecs videoio highgui)
add_library(hsc_ui STATIC
  detail/cv_image.cpp
  detail/plot.cpp
  figures.cpp
  frame_pacer.cpp
  gamepad_input.cpp
  image.cpp
  offscreen_sinks.cpp
  operator_console.cpp
  operator_intent.cpp
  operator_keys.cpp
  participant_display.cpp
  replay_video.cpp
  runner_state.cpp
  scene_geometry.cpp
  window_sink.cpp)
hsc_include_root(hsc_ui ui PUBLIC)
hsc_target_warnings(hsc_ui)
target_link_libraries(hsc_ui PUBLIC hsc_core PRIVATE hsc::opencv_core hsc::opencv_imgproc
                      hsc::opencv_imgcodecs hsc::opencv_videoio hsc::opencv_highgui)
# The participant's gamepad (ui/gamepad_input): SDL2's game-controller API, no window.
find_package(SDL2 REQUIRED)
target_link_libraries(hsc_ui PRIVATE SDL2::SDL2)
# The participant's mouse over the participant window (WindowSink::Pointer): Xlib.
find_package(X11 REQUIRED)
target_link_libraries(hsc_ui PRIVATE X11::X11)
