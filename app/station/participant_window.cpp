#include "hsc/app/station/participant_window.hpp"

#include <QGuiApplication>
#include <QMouseEvent>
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
  // The pointer is followed without a button held (`--arm mouse`).
  setMouseTracking(true);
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

QRect ParticipantWindow::FrameRect() const {
  const QSize scaled = frame_.size().scaled(size(), Qt::KeepAspectRatio);
  return {(width() - scaled.width()) / 2, (height() - scaled.height()) / 2, scaled.width(),
          scaled.height()};
}

std::optional<ui::PixelPoint> ParticipantWindow::Pointer() const {
  const std::lock_guard<std::mutex> lock(pointer_mutex_);
  return pointer_;
}

void ParticipantWindow::mouseMoveEvent(QMouseEvent* event) {
  std::optional<ui::PixelPoint> pointer;
  const QRect target = FrameRect();
  if (!frame_.isNull() && target.contains(event->pos()) && target.width() > 0) {
    const double scale = static_cast<double>(frame_.width()) / target.width();
    pointer = ui::PixelPoint{static_cast<int>((event->pos().x() - target.x()) * scale),
                             static_cast<int>((event->pos().y() - target.y()) * scale)};
  }
  const std::lock_guard<std::mutex> lock(pointer_mutex_);
  pointer_ = pointer;
}

void ParticipantWindow::leaveEvent(QEvent* /*event*/) {
  const std::lock_guard<std::mutex> lock(pointer_mutex_);
  pointer_.reset();
}

void ParticipantWindow::paintEvent(QPaintEvent* /*event*/) {
  if (frame_.isNull()) return;
  QPainter painter(this);
  const QRect target = FrameRect();
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.drawImage(target, frame_);
}

}  // namespace hsc::app::station
