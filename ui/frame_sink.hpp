#pragma once

// Where finished frames go: a window on screen, PNG files or a video file, behind one
// interface so the session runner does not care which.

#include "hsc/ui/image.hpp"

namespace hsc::ui {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  /// Presents or stores one frame.
  /// @throws std::runtime_error naming the target if the frame cannot be shown or written.
  virtual void Show(const Image& frame) = 0;
  /// Frames taken so far.
  virtual long frames_shown() const = 0;
};

}  // namespace hsc::ui
