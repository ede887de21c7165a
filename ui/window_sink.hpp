#pragma once

// The on-screen backend: an OpenCV highgui window (Qt here). Qt aborts the process when it
// cannot reach an X display, so the display is checked first and a missing one is reported as
// an exception with a clear message instead.

#include <optional>
#include <string>

#include "hsc/ui/frame_sink.hpp"
#include "hsc/ui/image.hpp"

namespace hsc::ui {

/// Why no X display can be used, or nothing when $DISPLAY names a display that accepts a
/// connection. Checks without Xlib: parses $DISPLAY ("[host]:n[.s]") and connects to the
/// server's socket (/tmp/.X11-unix/Xn, its abstract twin, or TCP port 6000 + n on host).
/// When QT_QPA_PLATFORM picks a platform other than xcb, no X display is needed.
std::optional<std::string> XDisplayProblem();

class WindowSink final : public FrameSink {
 public:
  /// Opens a window titled `title` (the name `xdotool search --name` finds), with its top-left
  /// corner at `top_left` on the desktop when given (e.g. on the participant's monitor), else
  /// where the window system puts it.
  /// @throws std::runtime_error "cannot open window '<title>': <reason>; ..." when there is no
  /// usable display or highgui fails.
  explicit WindowSink(std::string title, std::optional<PixelPoint> top_left = std::nullopt);
  ~WindowSink() override;
  WindowSink(const WindowSink&) = delete;
  WindowSink& operator=(const WindowSink&) = delete;

  void Show(const Image& frame) override;
  long frames_shown() const override { return frames_; }

  /// Runs the window's event loop for up to wait_ms (≥ 1) and returns the key pressed, or −1.
  int PollKey(int wait_ms);

  const std::string& title() const { return title_; }

  /// Where the mouse pointer is over the window's frame (frame pixels, 1:1: the window is
  /// auto-sized), or nothing while it is outside the frame or the window is not placed yet.
  /// Asks the X server (XQueryPointer on a connection of its own) and highgui for the frame's
  /// place on the desktop: a poll, without waiting for the window's events.
  std::optional<PixelPoint> Pointer();

 private:
  std::string title_;
  void* x_display_ = nullptr;  // Display*, opened by the first Pointer()
  long frames_ = 0;
};

}  // namespace hsc::ui
