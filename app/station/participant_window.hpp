#pragma once

// The participant's screen as a second top-level window of the station: the frames the ui
// library draws for the participant display (ui::ParticipantDisplay), shown as they come, to be
// moved to the participant's monitor (full screen there).

#include <QImage>
#include <QWidget>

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

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  QImage frame_;
};

}  // namespace hsc::app::station
