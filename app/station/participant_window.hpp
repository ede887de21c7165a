#pragma once

// The participant's screen as a second top-level window of the station: the frames the ui
// library draws for the participant display (ui::ParticipantDisplay), shown as they come, to be
// moved to the participant's monitor (full screen there).

#include <QImage>
#include <QWidget>
#include <mutex>
#include <optional>

#include "hsc/ui/image.hpp"

namespace hsc::app::station {

class ParticipantWindow : public QWidget {
 public:
  ParticipantWindow();
  /// The newest participant frame; drawn scaled to the window, its aspect kept.
  void SetFrame(const QImage& frame);
  const QImage& frame() const { return frame_; }
  /// Full screen on the given screen (index into QGuiApplication::screens()); a bad index
  /// leaves the window where it is, shown normally.
  void ShowOnScreen(int screen_index);
  /// `--arm mouse`: where the mouse pointer is over the drawn frame, in the frame's pixels;
  /// nothing while it is outside the frame. Thread-safe (the display loop asks).
  std::optional<ui::PixelPoint> Pointer() const;

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  // Where the frame is drawn: scaled to the window, its aspect kept, centred.
  QRect FrameRect() const;

  QImage frame_;
  mutable std::mutex pointer_mutex_;
  std::optional<ui::PixelPoint> pointer_;
};

}  // namespace hsc::app::station
