#include "hsc/app/station/participant_window.hpp"

#include <QGuiApplication>
#include <QPainter>
#include <QScreen>
#include <QWindow>

namespace hsc::app::station {

ParticipantWindow::ParticipantWindow() {
  setWindowTitle("HSC Trainer - participant");
  setObjectName("participant_window");
  resize(960, 540);
  QPalette black = palette();
  black.setColor(QPalette::Window, Qt::black);
  setPalette(black);
  setAutoFillBackground(true);
  // Shown when a session starts: the operator's window keeps the keyboard (its keys, the
  // console's keys on the live view), the participant never needs it.
  setAttribute(Qt::WA_ShowWithoutActivating);
}

void ParticipantWindow::SetFrame(const QImage& frame) {
  frame_ = frame;
  update();
}

void ParticipantWindow::ShowOnScreen(int screen_index) {
  const QList<QScreen*> screens = QGuiApplication::screens();
  if (screen_index < 0 || screen_index >= screens.size()) {
    showNormal();
    return;
  }
  QScreen* screen = screens[screen_index];
  if (windowHandle() == nullptr) create();
  windowHandle()->setScreen(screen);
  setGeometry(screen->geometry());
  showFullScreen();
}

void ParticipantWindow::paintEvent(QPaintEvent* /*event*/) {
  if (frame_.isNull()) return;
  QPainter painter(this);
  const QSize scaled = frame_.size().scaled(size(), Qt::KeepAspectRatio);
  const QRect target((width() - scaled.width()) / 2, (height() - scaled.height()) / 2,
                     scaled.width(), scaled.height());
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.drawImage(target, frame_);
}

}  // namespace hsc::app::station
