#include "hsc/ui/replay_video.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "hsc/ui/detail/cv_image.hpp"
#include "hsc/ui/detail/plot.hpp"
#include "hsc/ui/participant_display.hpp"

namespace hsc::ui {

namespace {

using detail::AsMat;
using detail::MapLinear;
using detail::PutText;
using detail::ToScalar;

constexpr Bgr kChartBackground{255, 255, 255};
constexpr Bgr kChartInk{0, 0, 0};
constexpr Bgr kUserColour{180, 119, 31};     // blue
constexpr Bgr kAppliedColour{14, 127, 255};  // orange
constexpr Bgr kAccepted{120, 200, 120};
constexpr Bgr kRejected{90, 90, 230};
constexpr Bgr kCursor{80, 80, 80};

}  // namespace

ReplayRenderer::ReplayRenderer(const DisplayConfig& config, std::span<const ReplaySample> samples,
                               const ReplayOptions& options)
    : config_(config),
      display_(config),
      scene_(display_.MakeFrame()),
      samples_(samples),
      options_(options) {
  if (samples.empty()) throw std::invalid_argument("replay: no samples, expected at least one");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double t = samples[i].t_s;
    if (!std::isfinite(t) || (i > 0 && t < samples[i - 1].t_s)) {
      throw std::invalid_argument("replay sample " + std::to_string(i) + " time " +
                                  std::to_string(t) + " s: expected finite, non-decreasing times");
    }
  }
  if (!std::isfinite(options.fps) || options.fps <= 0.0 || options.fps > 240.0) {
    throw std::invalid_argument("replay fps " + std::to_string(options.fps) +
                                ": expected a rate in (0, 240] frames/s");
  }
  if (options.chart_height_px < 120 || options.chart_height_px > 4096) {
    throw std::invalid_argument("replay chart_height_px " +
                                std::to_string(options.chart_height_px) +
                                ": expected 120..4096 px");
  }
  const double duration = samples.back().t_s - samples.front().t_s;
  frame_count_ = static_cast<int>(std::floor(duration * options.fps + 1e-9)) + 1;
  const int w = config.width_px;
  const int h = options.chart_height_px;
  const int left = w * 9 / 100;
  const int right = w * 17 / 100;
  chart_plot_ = PixelRect{left, config.height_px + h * 15 / 100, w - left - right, h * 56 / 100};
  u_limit_ = config.params.u_sat_mps2;
  for (const ReplaySample& s : samples) {
    u_limit_ = std::max({u_limit_, std::abs(s.u_user_mps2), std::abs(s.u_applied_mps2)});
  }
}

int ReplayRenderer::width_px() const {
  return config_.width_px;
}
int ReplayRenderer::height_px() const {
  return config_.height_px + options_.chart_height_px;
}

Image ReplayRenderer::MakeFrame() const {
  return Image(width_px(), height_px());
}

void ReplayRenderer::DrawFrame(int index, Image* out) const {
  if (index < 0 || index >= frame_count_ || out->width() != width_px() ||
      out->height() != height_px()) {
    std::fprintf(stderr, "ReplayRenderer::DrawFrame(%d) of %d into %dx%d (expected %dx%d)\n", index,
                 frame_count_, out->width(), out->height(), width_px(), height_px());
    std::abort();
  }
  const double t0 = samples_.front().t_s;
  const double t1 = samples_.back().t_s;
  const double t_frame = t0 + index / options_.fps;
  // The last sample at or before this frame's time.
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t_frame + 1e-9,
                                      [](double t, const ReplaySample& s) { return t < s.t_s; });
  const std::size_t current = static_cast<std::size_t>(
      std::max<std::ptrdiff_t>(0, std::distance(samples_.begin(), after) - 1));

  // The participant's view, exactly as it was shown.
  ParticipantScreen screen;
  screen.kind = ScreenKind::kTrial;
  screen.task.trial_time_s = samples_[current].t_s;
  screen.task.x = samples_[current].x;
  display_.Draw(screen, &scene_);
  cv::Mat mat = AsMat(*out);
  AsMat(scene_).copyTo(mat(cv::Rect(0, 0, scene_.width(), scene_.height())));

  // The strip chart.
  const cv::Rect chart_area(0, config_.height_px, width_px(), options_.chart_height_px);
  mat(chart_area).setTo(ToScalar(kChartBackground));
  const cv::Rect plot(chart_plot_.x, chart_plot_.y, chart_plot_.width, chart_plot_.height);
  const double t_end = t1 > t0 ? t1 : t0 + 1.0;
  const double ts = 0.45 * options_.chart_height_px / 240.0;
  auto px_x = [&](double t) {
    return static_cast<int>(std::lround(MapLinear(t, t0, t_end, plot.x, plot.x + plot.width - 1)));
  };
  auto px_y = [&](double u) {
    return static_cast<int>(
        std::lround(MapLinear(u, -u_limit_, u_limit_, plot.y + plot.height - 1, plot.y)));
  };
  // Accepted (green) / rejected (red) band above the plot.
  const int band_h = std::max(6, options_.chart_height_px * 6 / 100);
  const int band_y = config_.height_px + options_.chart_height_px * 5 / 100;
  for (std::size_t i = 0; i <= current; ++i) {
    const int xa = px_x(samples_[i].t_s);
    const int xb = i + 1 <= current ? px_x(samples_[i + 1].t_s) : xa + 1;
    cv::rectangle(mat, cv::Point(xa, band_y), cv::Point(std::max(xa, xb - 1), band_y + band_h),
                  ToScalar(samples_[i].accepted ? kAccepted : kRejected), cv::FILLED, cv::LINE_8);
  }
  cv::line(mat, cv::Point(plot.x, px_y(0.0)), cv::Point(plot.x + plot.width - 1, px_y(0.0)),
           ToScalar(Bgr{200, 200, 200}), 1, cv::LINE_8);
  for (std::size_t i = 1; i <= current; ++i) {
    const int xa = px_x(samples_[i - 1].t_s);
    const int xb = px_x(samples_[i].t_s);
    cv::line(mat, cv::Point(xa, px_y(samples_[i - 1].u_user_mps2)),
             cv::Point(xb, px_y(samples_[i].u_user_mps2)), ToScalar(kUserColour), 2, cv::LINE_AA);
    cv::line(mat, cv::Point(xa, px_y(samples_[i - 1].u_applied_mps2)),
             cv::Point(xb, px_y(samples_[i].u_applied_mps2)), ToScalar(kAppliedColour), 2,
             cv::LINE_AA);
  }
  const int cursor = px_x(samples_[current].t_s);
  cv::line(mat, cv::Point(cursor, band_y), cv::Point(cursor, plot.y + plot.height - 1),
           ToScalar(kCursor), 1, cv::LINE_8);
  double lo = -u_limit_;
  double hi = u_limit_;
  std::vector<double> y_ticks = detail::TicksInside(lo, hi, 4);
  std::vector<double> x_ticks = detail::TicksInside(t0, t_end, 10);
  detail::DrawAxesFrame(mat, plot, t0, t_end, x_ticks, lo, hi, y_ticks, "t (s)", "u (m/s^2)", ts);
  // Legend to the right.
  const int lx = plot.x + plot.width + width_px() / 60;
  const int step = options_.chart_height_px / 7;
  const struct {
    const char* name;
    Bgr colour;
  } entries[] = {{"u_user", kUserColour},
                 {"u_applied", kAppliedColour},
                 {"accepted", kAccepted},
                 {"rejected", kRejected}};
  int ly = plot.y + step / 2;
  for (const auto& e : entries) {
    cv::rectangle(mat, cv::Point(lx, ly - 8), cv::Point(lx + 24, ly + 2), ToScalar(e.colour),
                  cv::FILLED, cv::LINE_8);
    PutText(mat, e.name, lx + 32, ly + 2, ts * 1.1, kChartInk, 1);
    ly += step;
  }
}

int WriteReplayVideo(const DisplayConfig& config, std::span<const ReplaySample> samples,
                     const ReplayOptions& options, const std::filesystem::path& path) {
  const ReplayRenderer renderer(config, samples, options);
  VideoSink sink(path, options.format, options.fps, renderer.width_px(), renderer.height_px());
  Image frame = renderer.MakeFrame();
  for (int k = 0; k < renderer.frame_count(); ++k) {
    renderer.DrawFrame(k, &frame);
    sink.Show(frame);
  }
  sink.Close();
  return static_cast<int>(sink.frames_shown());
}

}  // namespace hsc::ui
