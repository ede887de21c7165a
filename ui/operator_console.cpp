#include "hsc/ui/operator_console.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "hsc/ui/detail/cv_image.hpp"

namespace hsc::ui {

namespace {

using detail::Align;
using detail::AsMat;
using detail::PutText;
using detail::ToScalar;

constexpr Bgr kConsoleBackground{32, 28, 26};
constexpr Bgr kLabel{170, 170, 170};
constexpr Bgr kValue{255, 255, 255};
constexpr Bgr kGood{90, 210, 90};
constexpr Bgr kWarn{40, 190, 250};
constexpr Bgr kBad{60, 60, 240};
constexpr Bgr kDimKey{95, 95, 95};

Bgr StateColour(RunnerState state) {
  switch (state) {
    case RunnerState::kTrial:
    case RunnerState::kCountdown:
      return kGood;
    case RunnerState::kPaused:
    case RunnerState::kSetBreak:
    case RunnerState::kRest:
      return kWarn;
    case RunnerState::kFaulted:
      return kBad;
    case RunnerState::kReady:
    case RunnerState::kDone:
    case RunnerState::kQuit:
      return kValue;
  }
  return kValue;
}

}  // namespace

OperatorConsole::OperatorConsole(const ConsoleLayout& layout) : layout_(layout) {
  if (layout.width_px < 960 || layout.height_px < 540 || layout.width_px > 16384 ||
      layout.height_px > 16384) {
    throw std::invalid_argument("console layout " + std::to_string(layout.width_px) + "x" +
                                std::to_string(layout.height_px) +
                                " px: expected at least 960x540 and at most 16384x16384");
  }
  const int margin = layout.width_px / 64;
  const int mirror_w = layout.width_px / 2;
  mirror_ = PixelRect{margin, margin + layout.height_px / 24, mirror_w, mirror_w * 9 / 16};
  const int legend_top = mirror_.y + mirror_.height + layout.height_px / 20;
  legend_ = PixelRect{margin, legend_top, layout.width_px - 2 * margin,
                      layout.height_px - legend_top - margin};
}

Image OperatorConsole::MakeFrame() const {
  return Image(layout_.width_px, layout_.height_px, kConsoleBackground);
}

void OperatorConsole::Draw(const ConsoleStatus& status, const Image& participant_frame,
                           Image* out) const {
  if (out->width() != layout_.width_px || out->height() != layout_.height_px) {
    std::fprintf(stderr, "OperatorConsole::Draw: frame is %dx%d, layout is %dx%d\n", out->width(),
                 out->height(), layout_.width_px, layout_.height_px);
    std::abort();
  }
  out->Fill(kConsoleBackground);
  cv::Mat mat = AsMat(*out);
  const double s = layout_.height_px / 720.0;  // text scale relative to 720 p
  const int thin = std::max(1, static_cast<int>(std::lround(s)));
  const int bold = std::max(2, static_cast<int>(std::lround(2 * s)));

  // The participant's view, scaled, with a frame around it.
  PutText(mat, "Participant view", mirror_.x, mirror_.y - static_cast<int>(8 * s), 0.6 * s, kLabel,
          thin);
  cv::Mat roi = mat(cv::Rect(mirror_.x, mirror_.y, mirror_.width, mirror_.height));
  if (!participant_frame.empty()) {
    cv::resize(detail::AsMat(participant_frame), roi, roi.size(), 0, 0, cv::INTER_AREA);
  }
  cv::rectangle(mat, cv::Rect(mirror_.x - 2, mirror_.y - 2, mirror_.width + 4, mirror_.height + 4),
                ToScalar(kLabel), 1, cv::LINE_8);

  // Status lines to the right of the mirror.
  const int col_x = mirror_.x + mirror_.width + layout_.width_px / 40;
  const int value_x = col_x + static_cast<int>(190 * s);
  int y = mirror_.y + static_cast<int>(20 * s);
  // One line more with the input device's: the lines close up to keep clear of the keys.
  const int step = static_cast<int>((status.input_device.empty() ? 34 : 31) * s);
  char buf[160];
  auto line = [&](const char* label, const char* value, Bgr colour) {
    PutText(mat, label, col_x, y, 0.65 * s, kLabel, thin);
    PutText(mat, value, value_x, y, 0.8 * s, colour, thin + (colour == kValue ? 0 : 1));
    y += step;
  };

  line("Participant", status.participant_code.empty() ? "-" : status.participant_code.c_str(),
       kValue);
  std::snprintf(buf, sizeof buf, "session %d, set %d of %d", status.session_number,
                status.set_number, status.set_count);
  line("Position", buf, kValue);
  std::snprintf(buf, sizeof buf, "trial %d of %d", status.trial_number, status.trial_count);
  line("", buf, kValue);
  line("Runner", RunnerStateName(status.runner_state), StateColour(status.runner_state));
  if (!status.setup_checklist.empty()) {
    // As many lines as the trial lines it replaces; the awaited step's prompt goes under the
    // keys.
    const char* label = "Set-up";
    const std::size_t shown = std::min<std::size_t>(status.setup_checklist.size(), 4);
    for (std::size_t i = 0; i < shown; ++i) {
      const std::string& item = status.setup_checklist[i];
      line(label, item.c_str(), item.rfind("[>]", 0) == 0 ? kBad : kValue);
      label = "";
    }
  } else {
    std::snprintf(buf, sizeof buf, "%.1f / %.0f s", status.trial_time_s, status.trial_duration_s);
    line("Trial clock", buf, kValue);
    if (std::isnan(status.live_pra_percent)) {
      std::snprintf(buf, sizeof buf, "-");
    } else {
      std::snprintf(buf, sizeof buf, "%.1f %%", status.live_pra_percent);
    }
    line("Live PRA", buf, kValue);
    line("Success", status.success ? "reached" : "not yet", status.success ? kGood : kValue);
    std::snprintf(buf, sizeof buf, "%s  (%.1f s total)", status.balanced_now ? "BALANCED" : "no",
                  status.balance_time_s);
    line("Balance", buf, status.balanced_now ? kGood : kValue);
  }
  line("Device", status.device_mode.empty() ? "-" : status.device_mode.c_str(), kValue);
  if (!status.input_device.empty()) {
    const bool trouble = status.input_device.find(" - ") != std::string::npos;
    line("Input", status.input_device.c_str(), trouble ? kWarn : kValue);
  }
  line("Fault", status.fault_text.empty() ? "none" : status.fault_text.c_str(),
       status.fault_text.empty() ? kGood : kBad);
  if (std::isnan(status.loop_jitter_p99_ms)) {
    std::snprintf(buf, sizeof buf, "-");
  } else {
    std::snprintf(buf, sizeof buf, "%.3f ms (p99)", status.loop_jitter_p99_ms);
  }
  line("Loop jitter", buf, kValue);
  line("Last note", status.last_note.empty() ? "-" : status.last_note.c_str(), kValue);

  // The key legend: keys usable in this state bright, the others dimmed.
  PutText(mat, "Keys", legend_.x, legend_.y, 0.65 * s, kLabel, thin);
  const auto legend = KeyLegend();
  const int columns = 4;
  const int cell_w = legend_.width / columns;
  const int row_h = static_cast<int>(66 * s);
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const KeyBinding& b = legend[i];
    const int cx = legend_.x + static_cast<int>(i % columns) * cell_w;
    const int cy = legend_.y + static_cast<int>(40 * s) + static_cast<int>(i / columns) * row_h;
    const bool usable = MapKey(b.key, status.runner_state) != OperatorIntent::kNone;
    const bool stop = b.intent == OperatorIntent::kEmergencyStop;
    const Bgr key_colour = !usable ? kDimKey : (stop ? kBad : kWarn);
    const Bgr text_colour = usable ? kValue : kDimKey;
    cv::rectangle(mat, cv::Rect(cx, cy - static_cast<int>(30 * s), cell_w - 12, row_h - 8),
                  ToScalar(key_colour), usable ? bold : thin, cv::LINE_8);
    PutText(mat, b.key_name, cx + static_cast<int>(10 * s), cy, 0.7 * s, key_colour, bold);
    PutText(mat, b.label, cx + static_cast<int>(10 * s), cy + static_cast<int>(22 * s), 0.55 * s,
            text_colour, thin);
  }
  if (!status.setup_prompt.empty()) {
    // The awaited set-up step in full, under the keys, across the console.
    PutText(mat, status.setup_prompt.c_str(), legend_.x, legend_.y + static_cast<int>(200 * s),
            0.7 * s, kWarn, thin + 1);
  }
  PutText(mat, "HSC Trainer - operator console", layout_.width_px - legend_.x,
          layout_.height_px - static_cast<int>(10 * s), 0.5 * s, kDimKey, thin, Align::kRight);
}

}  // namespace hsc::ui
