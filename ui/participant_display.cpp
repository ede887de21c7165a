#include "hsc/ui/participant_display.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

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

constexpr int kClockFont = cv::FONT_HERSHEY_DUPLEX;
constexpr double kClockScale720 = 2.2;
constexpr int kClockThickness720 = 4;

/// Text size in units of the frame height, so the screens scale with the resolution.
double TextScale(const Image& frame, double at_720) {
  return at_720 * frame.height() / 720.0;
}
int Thick(const Image& frame, int at_720) {
  return std::max(1, static_cast<int>(std::lround(at_720 * frame.height() / 720.0)));
}

int GoalThickness(const SceneGeometry& g) {
  return std::max(2, g.rod_thickness_px / 2);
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
    : config_(config),
      geometry_(MakeSceneGeometry(config)),
      background_(config.width_px, config.height_px, palette::kBackground) {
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

  // The goal ring, rendered once: drawn per frame it costs hundreds of small allocations.
  const int ring_half = g.goal_radius_px + g.rod_thickness_px + 2;
  goal_patch_ = Image(2 * ring_half + 1, 2 * ring_half + 1, palette::kBackground);
  cv::Mat ring = AsMat(goal_patch_);
  cv::circle(ring, cv::Point(ring_half, ring_half), g.goal_radius_px, ToScalar(palette::kGoal),
             GoalThickness(g), cv::LINE_AA);

  // The clock's characters, rendered once on the background colour.
  const double scale = TextScale(background_, kClockScale720);
  const int thickness = Thick(background_, kClockThickness720);
  int baseline = 0;
  const cv::Size digit = cv::getTextSize("0", kClockFont, scale, thickness, &baseline);
  clock_glyph_pad_px_ = thickness + 3;
  clock_glyph_ascent_px_ = digit.height;
  const char chars[] = "0123456789 s";
  for (std::size_t i = 0; i < clock_glyphs_.size(); ++i) {
    const std::string text(1, chars[i]);
    const cv::Size size = cv::getTextSize(text, kClockFont, scale, thickness, &baseline);
    Glyph& glyph = clock_glyphs_[i];
    glyph.advance_px = size.width;
    glyph.patch = Image(size.width + 2 * clock_glyph_pad_px_,
                        digit.height + baseline + 2 * clock_glyph_pad_px_, palette::kBackground);
    cv::Mat patch = AsMat(glyph.patch);
    cv::putText(patch, text, cv::Point(clock_glyph_pad_px_, clock_glyph_pad_px_ + digit.height),
                kClockFont, scale, ToScalar(palette::kText), thickness, cv::LINE_AA);
  }
}

void ParticipantDisplay::DrawClockText(int seconds_left, Image* frame) const {
  // Digits of seconds_left, most significant first, then " s".
  std::array<int, 16> glyphs{};
  int count = 0;
  int digits[10];
  int n = 0;
  int v = std::max(0, seconds_left);
  do {
    digits[n++] = v % 10;
    v /= 10;
  } while (v > 0 && n < 10);
  while (n > 0) glyphs[static_cast<std::size_t>(count++)] = digits[--n];
  glyphs[static_cast<std::size_t>(count++)] = 10;
  glyphs[static_cast<std::size_t>(count++)] = 11;
  int total = 0;
  for (int i = 0; i < count; ++i)
    total +=
        clock_glyphs_[static_cast<std::size_t>(glyphs[static_cast<std::size_t>(i)])].advance_px;

  cv::Mat mat = AsMat(*frame);
  const cv::Rect bounds(0, 0, frame->width(), frame->height());
  const int baseline_y = frame->height() * 95 / 720;
  int x = frame->width() / 2 - total / 2;
  for (int i = 0; i < count; ++i) {
    const Glyph& glyph =
        clock_glyphs_[static_cast<std::size_t>(glyphs[static_cast<std::size_t>(i)])];
    const cv::Rect place(x - clock_glyph_pad_px_,
                         baseline_y - clock_glyph_ascent_px_ - clock_glyph_pad_px_,
                         glyph.patch.width(), glyph.patch.height());
    const cv::Rect inside = place & bounds;
    if (inside.area() == place.area()) {
      // Light text on the dark background: the brighter of the two keeps both glyphs' edges.
      cv::Mat roi = mat(place);
      cv::max(roi, AsMat(glyph.patch), roi);
    }
    x += glyph.advance_px;
  }
}

Image ParticipantDisplay::MakeFrame() const {
  return Image(config_.width_px, config_.height_px, palette::kBackground);
}

void ParticipantDisplay::DrawSpring(const core::TaskState& task, double hand_cart_m,
                                    Image* frame) const {
  if (!std::isfinite(hand_cart_m)) return;
  cv::Mat mat = AsMat(*frame);
  const SceneGeometry& g = geometry_;
  const int cart_x = CartPixelX(g, task.x[core::kCartPos]);
  const int hand_x = std::clamp(CartPixelX(g, hand_cart_m), 0, mat.cols - 1);
  // Below the track, so it never hides the cart or the pendulum: a zig-zag of a fixed number
  // of coils between the cart's centre and the hand, which stretches as they part.
  const int y = g.track_y_px + 2 * g.cart_half_height_px + g.bob_radius_px;
  const int amplitude = std::max(3, g.cart_half_height_px / 2);
  constexpr int kCoils = 10;
  constexpr int kCorners = 2 * kCoils + 1;
  const cv::Scalar colour = ToScalar(palette::kSpring);
  cv::line(mat, cv::Point(cart_x, g.track_y_px), cv::Point(cart_x, y), colour, 2, cv::LINE_8);
  cv::Point previous(cart_x, y);
  for (int i = 0; i <= kCorners; ++i) {
    // The corners alternate above and below the axis; the last point is the hand.
    const double along = (i + 0.5) / kCorners;
    const cv::Point next =
        i == kCorners ? cv::Point(hand_x, y)
                      : cv::Point(cart_x + static_cast<int>(std::lround(along * (hand_x - cart_x))),
                                  y + (i % 2 == 0 ? -amplitude : amplitude));
    cv::line(mat, previous, next, colour, 2, cv::LINE_8);
    previous = next;
  }
  cv::circle(mat, cv::Point(hand_x, y), std::max(4, g.bob_radius_px / 2), colour, cv::FILLED,
             cv::LINE_8);
}

void ParticipantDisplay::DrawScene(const core::TaskState& task, bool show_clock,
                                   Image* frame) const {
  std::memcpy(frame->data(), background_.data(), background_.stride_bytes() * background_.height());
  cv::Mat mat = AsMat(*frame);
  const SceneGeometry& g = geometry_;
  const PixelPoint cart = CartPixel(g, task.x);
  const PixelPoint bob = BobPixel(g, task.x);
  const PixelPoint goal = GoalPixel(g, task.x);

  const int ring_half = goal_patch_.width() / 2;
  const cv::Rect ring_place(goal.x - ring_half, goal.y - ring_half, goal_patch_.width(),
                            goal_patch_.height());
  if ((ring_place & cv::Rect(0, 0, mat.cols, mat.rows)) == ring_place) {
    // The ring is brighter than the background in every channel: max keeps it exactly.
    cv::Mat roi = mat(ring_place);
    cv::max(roi, AsMat(goal_patch_), roi);
  } else {
    cv::circle(mat, ToCv(goal), g.goal_radius_px, ToScalar(palette::kGoal), GoalThickness(g),
               cv::LINE_AA);
  }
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
  DrawClockText(left_s, frame);
  const int w = frame->width();
  const int h = frame->height();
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
      if (screen.hand_cart_m) DrawSpring(screen.task, *screen.hand_cart_m, frame);
      return;
    case ScreenKind::kCountdown: {
      DrawScene(screen.task, false, frame);
      if (screen.hand_cart_m) DrawSpring(screen.task, *screen.hand_cart_m, frame);
      cv::Mat mat = AsMat(*frame);
      char digit[16];
      std::snprintf(digit, sizeof digit, "%d", std::clamp(screen.countdown, 0, 9));
      const int w = frame->width();
      const int h = frame->height();
      PutText(mat, "Get ready", w / 2 - w / 8, h * 100 / 720, TextScale(*frame, 1.8),
              palette::kText, Thick(*frame, 3), Align::kRight);
      PutText(mat, digit, w / 2 + w / 16, h * 115 / 720, TextScale(*frame, 3.6), palette::kText,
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
