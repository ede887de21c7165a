#include "hsc/ui/participant_display.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hsc/ui/detail/cv_image.hpp"
#include "hsc/ui/palette.hpp"

namespace hsc::ui {

namespace {

using detail::Align;
using detail::AsMat;
using detail::PutText;
using detail::ToCv;
using detail::ToScalar;

void RequireFrameSize(const DisplayConfig& config, const Image& frame) {
  if (frame.width() != config.width_px || frame.height() != config.height_px) {
    std::fprintf(stderr, "ParticipantDisplay::Draw: frame is %dx%d, display is %dx%d\n",
                 frame.width(), frame.height(), config.width_px, config.height_px);
    std::abort();
  }
}

/// Text size in units of the frame height, so the screens scale with the resolution.
double TextScale(const Image& frame, double at_720) {
  return at_720 * frame.height() / 720.0;
}
int Thick(const Image& frame, int at_720) {
  return std::max(1, static_cast<int>(std::lround(at_720 * frame.height() / 720.0)));
}

void DrawCentredLines(Image* frame, const char* const* lines, int count, double scale_720,
                      int first_y_720, int step_720, Bgr colour) {
  cv::Mat mat = AsMat(*frame);
  const double scale = TextScale(*frame, scale_720);
  const int thickness = Thick(*frame, 3);
  for (int i = 0; i < count; ++i) {
    const int y = (first_y_720 + i * step_720) * frame->height() / 720;
    PutText(mat, lines[i], frame->width() / 2, y, scale, colour, thickness, Align::kCentre);
  }
}

}  // namespace

ParticipantDisplay::ParticipantDisplay(const DisplayConfig& config)
    : config_(config), geometry_(MakeSceneGeometry(config)) {
  background_ = Image(config.width_px, config.height_px, palette::kBackground);
  cv::Mat mat = AsMat(background_);
  const SceneGeometry& g = geometry_;
  // The rail runs under the cart; the posts mark where the cart's centre must stop.
  const int rail_y = g.track_y_px + g.cart_half_height_px + std::max(3, g.rod_thickness_px);
  cv::line(mat, cv::Point(g.track_left_px, rail_y), cv::Point(g.track_right_px, rail_y),
           ToScalar(palette::kTrack), std::max(2, g.rod_thickness_px / 2 + 1), cv::LINE_AA);
  const int post_half_height = 2 * g.cart_half_height_px;
  for (int x : {g.track_left_px, g.track_right_px}) {
    cv::line(mat, cv::Point(x, rail_y - post_half_height), cv::Point(x, rail_y + 6),
             ToScalar(palette::kTrackEnd), g.rod_thickness_px, cv::LINE_AA);
  }
}

Image ParticipantDisplay::MakeFrame() const {
  return Image(config_.width_px, config_.height_px, palette::kBackground);
}

void ParticipantDisplay::DrawScene(const core::TaskState& task, bool show_clock,
                                   Image* frame) const {
  std::memcpy(frame->data(), background_.data(), background_.stride_bytes() * background_.height());
  cv::Mat mat = AsMat(*frame);
  const SceneGeometry& g = geometry_;
  const PixelPoint cart = CartPixel(g, task.x);
  const PixelPoint bob = BobPixel(g, task.x);
  const PixelPoint goal = GoalPixel(g, task.x);

  cv::circle(mat, ToCv(goal), g.goal_radius_px, ToScalar(palette::kGoal),
             std::max(2, g.rod_thickness_px / 2), cv::LINE_AA);
  cv::rectangle(mat, cv::Point(cart.x - g.cart_half_width_px, cart.y - g.cart_half_height_px),
                cv::Point(cart.x + g.cart_half_width_px, cart.y + g.cart_half_height_px),
                ToScalar(palette::kCart), cv::FILLED, cv::LINE_8);
  cv::line(mat, ToCv(cart), ToCv(bob), ToScalar(palette::kRod), g.rod_thickness_px, cv::LINE_AA);
  cv::circle(mat, ToCv(cart), g.rod_thickness_px, ToScalar(palette::kRod), cv::FILLED, cv::LINE_AA);
  cv::circle(mat, ToCv(bob), g.bob_radius_px, ToScalar(palette::kBob), cv::FILLED, cv::LINE_AA);

  if (!show_clock) return;
  // The clock: seconds left, counted up to the next whole second, and a bar that empties.
  const double duration = config_.trial_duration_s;
  const double elapsed = std::clamp(task.trial_time_s, 0.0, duration);
  const int left_s = static_cast<int>(std::ceil(duration - elapsed - 1e-9));
  char text[48];
  std::snprintf(text, sizeof text, "%d s", std::max(0, left_s));
  const int w = frame->width();
  const int h = frame->height();
  PutText(mat, text, w / 2, h * 95 / 720, TextScale(*frame, 2.2), palette::kText, Thick(*frame, 4),
          Align::kCentre);
  const int bar_left = w / 4;
  const int bar_width = w / 2;
  const int bar_y = h * 120 / 720;
  const int bar_h = std::max(4, h * 10 / 720);
  const int filled = static_cast<int>(std::lround(bar_width * (1.0 - elapsed / duration)));
  cv::rectangle(mat, cv::Point(bar_left, bar_y), cv::Point(bar_left + bar_width, bar_y + bar_h),
                ToScalar(palette::kTextDim), 1, cv::LINE_8);
  if (filled > 0) {
    cv::rectangle(mat, cv::Point(bar_left, bar_y), cv::Point(bar_left + filled, bar_y + bar_h),
                  ToScalar(palette::kClockBar), cv::FILLED, cv::LINE_8);
  }
}

void ParticipantDisplay::Draw(const ParticipantScreen& screen, Image* frame) const {
  RequireFrameSize(config_, *frame);
  switch (screen.kind) {
    case ScreenKind::kTrial:
      DrawScene(screen.task, true, frame);
      return;
    case ScreenKind::kCountdown: {
      DrawScene(screen.task, false, frame);
      cv::Mat mat = AsMat(*frame);
      char digit[16];
      std::snprintf(digit, sizeof digit, "%d", std::clamp(screen.countdown, 0, 9));
      const int w = frame->width();
      const int h = frame->height();
      PutText(mat, "Get ready", w / 2 - w / 8, h * 100 / 720, TextScale(*frame, 1.8),
              palette::kText, Thick(*frame, 3), Align::kRight);
      PutText(mat, digit, w / 2 + w / 16, h * 115 / 720, TextScale(*frame, 3.6), palette::kBob,
              Thick(*frame, 8), Align::kCentre);
      return;
    }
    case ScreenKind::kInstructions: {
      frame->Fill(palette::kBackground);
      static constexpr const char* kLines[] = {"Swing the pendulum up",
                                               "and balance it as long as you can.",
                                               "Keep trying until the trial ends."};
      DrawCentredLines(frame, kLines, 3, 1.7, 250, 90, palette::kText);
      return;
    }
    case ScreenKind::kRest: {
      frame->Fill(palette::kBackground);
      static constexpr const char* kLines[] = {"Relax,", "the robot is moving back"};
      DrawCentredLines(frame, kLines, 2, 2.0, 300, 110, palette::kText);
      return;
    }
    case ScreenKind::kSetBreak: {
      frame->Fill(palette::kBackground);
      cv::Mat mat = AsMat(*frame);
      char line1[64];
      if (screen.set_count > 0) {
        std::snprintf(line1, sizeof line1, "Set %d of %d done", screen.sets_done, screen.set_count);
      } else {
        std::snprintf(line1, sizeof line1, "Set %d done", screen.sets_done);
      }
      const int w = frame->width();
      const int h = frame->height();
      PutText(mat, line1, w / 2, h * 250 / 720, TextScale(*frame, 2.0), palette::kText,
              Thick(*frame, 3), Align::kCentre);
      PutText(mat, "Take a break", w / 2, h * 360 / 720, TextScale(*frame, 2.0), palette::kText,
              Thick(*frame, 3), Align::kCentre);
      if (screen.break_remaining_s >= 0.0) {
        const int left = static_cast<int>(std::ceil(screen.break_remaining_s - 1e-9));
        char line3[64];
        std::snprintf(line3, sizeof line3, "Next set in %d:%02d", left / 60, left % 60);
        PutText(mat, line3, w / 2, h * 470 / 720, TextScale(*frame, 1.6), palette::kTextDim,
                Thick(*frame, 3), Align::kCentre);
      }
      return;
    }
    case ScreenKind::kSessionComplete: {
      frame->Fill(palette::kBackground);
      static constexpr const char* kLines[] = {"Session complete", "Thank you!"};
      DrawCentredLines(frame, kLines, 2, 2.2, 310, 120, palette::kText);
      return;
    }
  }
}

}  // namespace hsc::ui
