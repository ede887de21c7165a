#include "hsc/ui/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/ui/detail/cv_image.hpp"
#include "hsc/ui/detail/plot.hpp"

namespace hsc::ui {

namespace {

using detail::Align;
using detail::AsMat;
using detail::MapLinear;
using detail::PutText;
using detail::ToScalar;

constexpr Bgr kWhite{255, 255, 255};
constexpr Bgr kInk{0, 0, 0};
constexpr std::array<Bgr, 6> kSeriesColours{{
    {180, 119, 31},   // blue
    {14, 127, 255},   // orange
    {44, 160, 44},    // green
    {40, 39, 214},    // red
    {189, 103, 148},  // purple
    {75, 86, 140},    // brown
}};
constexpr double kPi = std::numbers::pi;

void RequireImage(const Image* out, const char* figure) {
  if (out == nullptr || out->width() < 480 || out->height() < 360) {
    throw std::invalid_argument(
        std::string(figure) + " figure image " +
        (out == nullptr ? std::string("null")
                        : std::to_string(out->width()) + "x" + std::to_string(out->height())) +
        ": expected at least 480x360 px");
  }
}

double TextScale(const Image& out) {
  return 0.55 * out.height() / 700.0;
}

cv::Rect PlotRect(const Image& out, bool wide_right) {
  const int left = out.width() * 13 / 100;
  const int right = out.width() * (wide_right ? 24 : 5) / 100;
  const int top = out.height() * 11 / 100;
  const int bottom = out.height() * 16 / 100;
  return cv::Rect(left, top, out.width() - left - right, out.height() - top - bottom);
}

PixelPoint ToPixel(const FigureGeometry& g, double x, double y) {
  const PixelRect& p = g.plot_area;
  return PixelPoint{static_cast<int>(std::lround(
                        MapLinear(x, g.x_axis.min, g.x_axis.max, p.x, p.x + p.width - 1))),
                    static_cast<int>(std::lround(
                        MapLinear(y, g.y_axis.min, g.y_axis.max, p.y + p.height - 1, p.y)))};
}

/// The k-th group's series, in its colour.
PlottedSeries GroupSeries(const std::string& group, std::size_t k) {
  PlottedSeries s;
  s.name = group;
  s.colour = kSeriesColours[k % kSeriesColours.size()];
  return s;
}

/// An axis of the positions 1 … count (blocks, trials), half a position wider on each side.
void SetPositionAxis(Axis* axis, std::size_t count, int target, std::string label) {
  axis->min = 0.5;
  axis->max = static_cast<double>(count) + 0.5;
  axis->ticks = detail::IntegerTicks(1, static_cast<int>(count), target);
  axis->label = std::move(label);
}

/// Title, axes, error bars, lines, markers and the legend to the right of the plot, which fills
/// the figure's plot area (set here).
void DrawLinePlot(const std::string& title, FigureGeometry* g, Image* out) {
  const cv::Rect area = PlotRect(*out, true);
  g->plot_area = PixelRect{area.x, area.y, area.width, area.height};
  out->Fill(kWhite);
  cv::Mat mat = AsMat(*out);
  const double ts = TextScale(*out);
  const cv::Rect plot(g->plot_area.x, g->plot_area.y, g->plot_area.width, g->plot_area.height);
  PutText(mat, title, plot.x + plot.width / 2, plot.y - out->height() / 30, ts * 1.4, kInk, 1,
          Align::kCentre);
  detail::DrawAxesFrame(mat, plot, g->x_axis.min, g->x_axis.max, g->x_axis.ticks, g->y_axis.min,
                        g->y_axis.max, g->y_axis.ticks, g->x_axis.label, g->y_axis.label, ts);
  const int cap = std::max(3, out->width() / 200);
  const int marker = std::max(3, out->width() / 180);
  for (PlottedSeries& s : g->series) {
    s.pixels.clear();
    for (std::size_t i = 0; i < s.x.size(); ++i) s.pixels.push_back(ToPixel(*g, s.x[i], s.y[i]));
  }
  cv::Mat clipped = mat(plot);
  const cv::Point offset(-plot.x, -plot.y);
  for (const PlottedSeries& s : g->series) {
    for (std::size_t i = 0; i < s.error.size(); ++i) {
      const PixelPoint lo = ToPixel(*g, s.x[i], s.y[i] - s.error[i]);
      const PixelPoint hi = ToPixel(*g, s.x[i], s.y[i] + s.error[i]);
      cv::line(clipped, cv::Point(lo.x, lo.y) + offset, cv::Point(hi.x, hi.y) + offset,
               ToScalar(s.colour), 2, cv::LINE_AA);
      for (const PixelPoint& e : {lo, hi}) {
        cv::line(clipped, cv::Point(e.x - cap, e.y) + offset, cv::Point(e.x + cap, e.y) + offset,
                 ToScalar(s.colour), 2, cv::LINE_AA);
      }
    }
    for (std::size_t i = 1; i < s.pixels.size(); ++i) {
      cv::line(clipped, detail::ToCv(s.pixels[i - 1]) + offset, detail::ToCv(s.pixels[i]) + offset,
               ToScalar(s.colour), 2, cv::LINE_AA);
    }
  }
  for (const PlottedSeries& s : g->series) {
    for (const PixelPoint& p : s.pixels) {
      cv::circle(clipped, detail::ToCv(p) + offset, marker, ToScalar(s.colour), cv::FILLED,
                 cv::LINE_AA);
    }
  }
  // Legend: a line and marker in the series colour, then its name.
  const int lx = plot.x + plot.width + out->width() / 40;
  int ly = plot.y + out->height() / 30;
  for (const PlottedSeries& s : g->series) {
    const int swatch = out->width() / 25;
    cv::line(mat, cv::Point(lx, ly), cv::Point(lx + swatch, ly), ToScalar(s.colour), 2,
             cv::LINE_AA);
    cv::circle(mat, cv::Point(lx + swatch / 2, ly), marker, ToScalar(s.colour), cv::FILLED,
               cv::LINE_AA);
    PutText(mat, s.name, lx + swatch + 8, ly + static_cast<int>(7 * ts / 0.55), ts, kInk, 1);
    g->legend.push_back(s.name);
    ly += out->height() / 18;
  }
}

void SetAxisFromData(Axis* axis, double lo, double hi, int target) {
  axis->min = lo;
  axis->max = hi;
  axis->ticks = detail::NiceTicks(&axis->min, &axis->max, target);
}

}  // namespace

std::span<const Bgr> SeriesColours() {
  return kSeriesColours;
}

FigureGeometry DrawLearningCurve(const LearningCurve& curve, Image* out) {
  RequireImage(out, "learning curve");
  if (curve.groups.empty()) {
    throw std::invalid_argument("learning curve '" + curve.title + "': no group to plot");
  }
  FigureGeometry g;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  std::size_t blocks = 0;
  for (std::size_t k = 0; k < curve.groups.size(); ++k) {
    const GroupBlocks& group = curve.groups[k];
    PlottedSeries s = GroupSeries(group.group, k);
    for (std::size_t b = 0; b < group.blocks.size(); ++b) {
      const BlockStat& stat = group.blocks[b];
      if (std::isnan(stat.mean)) continue;
      if (!std::isfinite(stat.mean) || !std::isfinite(stat.standard_error) ||
          stat.standard_error < 0.0) {
        throw std::invalid_argument("learning curve '" + curve.title + "' group '" + group.group +
                                    "' block " + std::to_string(b + 1) + ": mean " +
                                    std::to_string(stat.mean) + ", standard error " +
                                    std::to_string(stat.standard_error) +
                                    ": expected finite values and a standard error >= 0");
      }
      s.x.push_back(static_cast<double>(b + 1));
      s.y.push_back(stat.mean);
      s.error.push_back(stat.standard_error);
      lo = std::min(lo, stat.mean - stat.standard_error);
      hi = std::max(hi, stat.mean + stat.standard_error);
      blocks = std::max(blocks, b + 1);
    }
    g.series.push_back(std::move(s));
  }
  if (blocks == 0) {
    throw std::invalid_argument("learning curve '" + curve.title + "': no finite block mean");
  }
  SetPositionAxis(&g.x_axis, blocks, 12,
                  "block (" + std::to_string(curve.trials_per_block) + " trials each)");
  SetAxisFromData(&g.y_axis, lo, hi, 6);
  g.y_axis.label = curve.y_label;
  DrawLinePlot(curve.title, &g, out);
  return g;
}

FigureGeometry DrawPraPerTrial(const PraPerTrial& pra, Image* out) {
  RequireImage(out, "PRA");
  FigureGeometry g;
  double hi = 0.0;
  std::size_t trials = 0;
  for (std::size_t k = 0; k < pra.groups.size(); ++k) {
    const GroupPra& group = pra.groups[k];
    PlottedSeries s = GroupSeries(group.group, k);
    for (std::size_t t = 0; t < group.pra_percent.size(); ++t) {
      const double v = group.pra_percent[t];
      if (std::isnan(v)) continue;
      if (!(v >= 0.0 && v <= 100.0)) {
        throw std::invalid_argument("PRA figure group '" + group.group + "' trial " +
                                    std::to_string(t + 1) + ": " + std::to_string(v) +
                                    " %: expected a percentage in [0, 100]");
      }
      s.x.push_back(static_cast<double>(t + 1));
      s.y.push_back(v);
      hi = std::max(hi, v);
      trials = std::max(trials, t + 1);
    }
    g.series.push_back(std::move(s));
  }
  if (trials == 0) throw std::invalid_argument("PRA figure '" + pra.title + "': no finite value");
  SetPositionAxis(&g.x_axis, trials, 10, "trial");
  SetAxisFromData(&g.y_axis, 0.0, std::max(hi, 1.0), 5);
  g.y_axis.max = std::min(g.y_axis.max, 100.0);
  g.y_axis.ticks.erase(std::remove_if(g.y_axis.ticks.begin(), g.y_axis.ticks.end(),
                                      [&](double t) { return t > g.y_axis.max + 1e-9; }),
                       g.y_axis.ticks.end());
  g.y_axis.label = "PRA (%)";
  DrawLinePlot(pra.title, &g, out);
  return g;
}

// ---- density histograms ------------------------------------------------------------------

double DensityHistogram::At(int theta_bin, int theta_dot_bin) const {
  return density[static_cast<std::size_t>(theta_dot_bin) *
                     static_cast<std::size_t>(bins.theta_bins) +
                 static_cast<std::size_t>(theta_bin)];
}
double DensityHistogram::theta_bin_width_rad() const {
  return 2.0 * kPi / bins.theta_bins;
}
double DensityHistogram::theta_dot_bin_width_radps() const {
  return 2.0 * bins.theta_dot_limit_radps / bins.theta_dot_bins;
}

DensityHistogram ComputeDensity(std::span<const PhaseTrajectory> trajectories,
                                const HistogramBins& bins) {
  if (bins.theta_bins < 2 || bins.theta_bins > 1000 || bins.theta_dot_bins < 2 ||
      bins.theta_dot_bins > 1000) {
    throw std::invalid_argument("histogram bins " + std::to_string(bins.theta_bins) + "x" +
                                std::to_string(bins.theta_dot_bins) + ": expected 2..1000 each");
  }
  if (!(std::isfinite(bins.theta_dot_limit_radps) && bins.theta_dot_limit_radps > 0.0)) {
    throw std::invalid_argument("histogram theta_dot_limit_radps " +
                                std::to_string(bins.theta_dot_limit_radps) +
                                ": expected a finite rate > 0 rad/s");
  }
  DensityHistogram h;
  h.bins = bins;
  h.density.assign(static_cast<std::size_t>(bins.theta_bins) * bins.theta_dot_bins, 0.0);
  const double limit = bins.theta_dot_limit_radps;
  for (std::size_t t = 0; t < trajectories.size(); ++t) {
    for (std::size_t i = 0; i < trajectories[t].size(); ++i) {
      const PhasePoint& p = trajectories[t][i];
      if (!std::isfinite(p.theta_rad) || !std::isfinite(p.theta_dot_radps)) {
        throw std::invalid_argument("trajectory " + std::to_string(t) + " sample " +
                                    std::to_string(i) + ": (" + std::to_string(p.theta_rad) + ", " +
                                    std::to_string(p.theta_dot_radps) +
                                    "): expected finite theta and theta-dot");
      }
      ++h.samples;
      if (std::abs(p.theta_dot_radps) > limit) {
        ++h.outside;
        continue;
      }
      const double theta = core::WrapAngle(p.theta_rad);  // (−π, π]
      int ti = static_cast<int>(std::floor((theta + kPi) / (2.0 * kPi) * bins.theta_bins));
      int vi = static_cast<int>(
          std::floor((p.theta_dot_radps + limit) / (2.0 * limit) * bins.theta_dot_bins));
      ti = std::clamp(ti, 0, bins.theta_bins - 1);
      vi = std::clamp(vi, 0, bins.theta_dot_bins - 1);
      h.density[static_cast<std::size_t>(vi) * bins.theta_bins + ti] += 1.0;
    }
  }
  if (h.samples > 0) {
    const double norm = 1.0 / (static_cast<double>(h.samples) * h.theta_bin_width_rad() *
                               h.theta_dot_bin_width_radps());
    for (double& d : h.density) d *= norm;
  }
  return h;
}

DensityHistogram DensityDifference(const DensityHistogram& a, const DensityHistogram& b) {
  if (a.bins.theta_bins != b.bins.theta_bins || a.bins.theta_dot_bins != b.bins.theta_dot_bins ||
      a.bins.theta_dot_limit_radps != b.bins.theta_dot_limit_radps ||
      a.density.size() != b.density.size()) {
    throw std::invalid_argument(
        "density difference: bins " + std::to_string(a.bins.theta_bins) + "x" +
        std::to_string(a.bins.theta_dot_bins) + " vs " + std::to_string(b.bins.theta_bins) + "x" +
        std::to_string(b.bins.theta_dot_bins) + ": expected the same bins and range");
  }
  DensityHistogram d = a;
  for (std::size_t i = 0; i < d.density.size(); ++i) d.density[i] = a.density[i] - b.density[i];
  d.samples = a.samples + b.samples;
  d.outside = a.outside + b.outside;
  return d;
}

namespace {

enum class HeatColours { kSequential, kDiverging };

Bgr DivergingColour(double t) {  // t in [−1, 1]
  constexpr Bgr kBlue{172, 102, 33};
  constexpr Bgr kRed{43, 24, 178};
  const Bgr end = t < 0.0 ? kBlue : kRed;
  const double a = std::min(1.0, std::abs(t));
  auto mix = [a](std::uint8_t e) {
    return static_cast<std::uint8_t>(std::lround(255.0 + a * (static_cast<double>(e) - 255.0)));
  };
  return Bgr{mix(end.b), mix(end.g), mix(end.r)};
}

FigureGeometry DrawHeatMap(const DensityHistogram& h, const std::string& title, HeatColours kind,
                           Image* out) {
  RequireImage(out, "density");
  if (h.density.empty() ||
      h.density.size() != static_cast<std::size_t>(h.bins.theta_bins) *
                              static_cast<std::size_t>(h.bins.theta_dot_bins)) {
    throw std::invalid_argument("density figure '" + title + "': the histogram has no bins");
  }
  FigureGeometry g;
  const cv::Rect plot = PlotRect(*out, true);
  g.plot_area = PixelRect{plot.x, plot.y, plot.width, plot.height};
  g.x_axis = Axis{-kPi, kPi, detail::TicksInside(-kPi, kPi, 6), "theta (rad)"};
  const double limit = h.bins.theta_dot_limit_radps;
  g.y_axis = Axis{-limit, limit, detail::TicksInside(-limit, limit, 8), "theta-dot (rad/s)"};

  double max_abs = 0.0;
  for (double d : h.density) max_abs = std::max(max_abs, std::abs(d));
  if (max_abs <= 0.0) max_abs = 1.0;
  ColourBar bar;
  bar.min = kind == HeatColours::kSequential ? 0.0 : -max_abs;
  bar.max = max_abs;
  bar.label = kind == HeatColours::kSequential ? "density (s/rad^2)" : "difference (s/rad^2)";
  bar.ticks = detail::TicksInside(bar.min, bar.max, kind == HeatColours::kSequential ? 5 : 6);

  // One pixel per bin, highest theta-dot in the top row, then scaled up without smoothing.
  const int nt = h.bins.theta_bins;
  const int nv = h.bins.theta_dot_bins;
  cv::Mat bins_bgr(nv, nt, CV_8UC3);
  if (kind == HeatColours::kSequential) {
    cv::Mat level(nv, nt, CV_8UC1);
    for (int v = 0; v < nv; ++v) {
      for (int t = 0; t < nt; ++t) {
        level.at<std::uint8_t>(nv - 1 - v, t) =
            static_cast<std::uint8_t>(std::lround(255.0 * h.At(t, v) / max_abs));
      }
    }
    cv::applyColorMap(level, bins_bgr, cv::COLORMAP_VIRIDIS);
  } else {
    for (int v = 0; v < nv; ++v) {
      for (int t = 0; t < nt; ++t) {
        const Bgr c = DivergingColour(h.At(t, v) / max_abs);
        bins_bgr.at<cv::Vec3b>(nv - 1 - v, t) = cv::Vec3b(c.b, c.g, c.r);
      }
    }
  }
  out->Fill(kWhite);
  cv::Mat mat = AsMat(*out);
  cv::resize(bins_bgr, mat(plot), plot.size(), 0, 0, cv::INTER_NEAREST);
  const double ts = TextScale(*out);
  PutText(mat, title, plot.x + plot.width / 2, plot.y - out->height() / 30, ts * 1.4, kInk, 1,
          Align::kCentre);
  detail::DrawAxesFrame(mat, plot, g.x_axis.min, g.x_axis.max, g.x_axis.ticks, g.y_axis.min,
                        g.y_axis.max, g.y_axis.ticks, g.x_axis.label, g.y_axis.label, ts);

  // The colour bar: one colour per row, min at the bottom.
  bar.rect =
      PixelRect{plot.x + plot.width + out->width() / 30, plot.y, out->width() / 36, plot.height};
  cv::Mat gradient(bar.rect.height, 1, CV_8UC3);
  cv::Mat level(bar.rect.height, 1, CV_8UC1);
  for (int r = 0; r < bar.rect.height; ++r) {
    const double value = MapLinear(r, bar.rect.height - 1, 0, bar.min, bar.max);
    if (kind == HeatColours::kSequential) {
      level.at<std::uint8_t>(r, 0) =
          static_cast<std::uint8_t>(std::lround(255.0 * value / max_abs));
    } else {
      const Bgr c = DivergingColour(value / max_abs);
      gradient.at<cv::Vec3b>(r, 0) = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  if (kind == HeatColours::kSequential) cv::applyColorMap(level, gradient, cv::COLORMAP_VIRIDIS);
  const cv::Rect bar_rect(bar.rect.x, bar.rect.y, bar.rect.width, bar.rect.height);
  cv::resize(gradient, mat(bar_rect), bar_rect.size(), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(mat,
                cv::Rect(bar_rect.x - 1, bar_rect.y - 1, bar_rect.width + 2, bar_rect.height + 2),
                ToScalar(kInk), 1, cv::LINE_8);
  for (double t : bar.ticks) {
    const int py = static_cast<int>(
        std::lround(MapLinear(t, bar.min, bar.max, bar.rect.y + bar.rect.height - 1, bar.rect.y)));
    const int x0 = bar.rect.x + bar.rect.width;
    cv::line(mat, cv::Point(x0, py), cv::Point(x0 + 5, py), ToScalar(kInk), 1);
    PutText(mat, detail::TickText(t), x0 + 9, py + static_cast<int>(6 * ts / 0.55), ts * 0.9, kInk,
            1);
  }
  detail::PutVerticalText(mat, bar.label, bar.rect.x + bar.rect.width + out->width() / 11,
                          bar.rect.y + bar.rect.height / 2, ts, kInk, 1);
  g.colour_bar = std::move(bar);
  return g;
}

}  // namespace

FigureGeometry DrawDensity(const DensityHistogram& histogram, const std::string& title,
                           Image* out) {
  return DrawHeatMap(histogram, title, HeatColours::kSequential, out);
}

FigureGeometry DrawDensityDifference(const DensityHistogram& difference, const std::string& title,
                                     Image* out) {
  return DrawHeatMap(difference, title, HeatColours::kDiverging, out);
}

}  // namespace hsc::ui
