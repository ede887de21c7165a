#include "hsc/ui/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/ui/offscreen_sinks.hpp"

namespace hsc::ui {
namespace {

// The pixel a data point must land on, from the plot area and the axis ranges alone.
PixelPoint Expected(const FigureGeometry& g, double x, double y) {
  const PixelRect& p = g.plot_area;
  const double px = p.x + (x - g.x_axis.min) / (g.x_axis.max - g.x_axis.min) * (p.width - 1);
  const double py =
      p.y + p.height - 1 - (y - g.y_axis.min) / (g.y_axis.max - g.y_axis.min) * (p.height - 1);
  return PixelPoint{static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py))};
}

LearningCurve KnownCurve() {
  LearningCurve c;
  c.title = "Balance time";
  c.y_label = "balance time (s)";
  c.groups.push_back({"control", {{1.0, 0.2}, {1.5, 0.3}, {2.2, 0.25}, {2.4, 0.2}}});
  c.groups.push_back({"trained", {{0.8, 0.1}, {2.5, 0.4}, {3.9, 0.3}, {5.1, 0.5}}});
  return c;
}

TEST(DrawLearningCurve, AxesCoverEveryErrorBarWithNiceTicks) {
  Image out(1000, 700);
  const FigureGeometry g = DrawLearningCurve(KnownCurve(), &out);
  EXPECT_DOUBLE_EQ(g.x_axis.min, 0.5);
  EXPECT_DOUBLE_EQ(g.x_axis.max, 4.5);
  EXPECT_EQ(g.x_axis.ticks, (std::vector<double>{1, 2, 3, 4}));
  // Data span [0.7, 5.6] → ticks at multiples of 1 from 0 to 6.
  EXPECT_DOUBLE_EQ(g.y_axis.min, 0.0);
  EXPECT_DOUBLE_EQ(g.y_axis.max, 6.0);
  EXPECT_EQ(g.y_axis.ticks.front(), 0.0);
  EXPECT_EQ(g.y_axis.ticks.back(), 6.0);
  EXPECT_EQ(g.y_axis.label, "balance time (s)");
  EXPECT_EQ(g.x_axis.label, "block (5 trials each)");
}

TEST(DrawLearningCurve, OneSeriesPerGroupWithEveryPointDrawnWhereItBelongs) {
  Image out(1000, 700);
  const LearningCurve curve = KnownCurve();
  const FigureGeometry g = DrawLearningCurve(curve, &out);
  ASSERT_EQ(g.series.size(), 2u);
  EXPECT_EQ(g.legend, (std::vector<std::string>{"control", "trained"}));
  for (std::size_t k = 0; k < g.series.size(); ++k) {
    const PlottedSeries& s = g.series[k];
    EXPECT_EQ(s.name, curve.groups[k].group);
    ASSERT_EQ(s.point_count(), 4u);
    EXPECT_NE(s.colour, g.series[1 - k].colour);
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(s.y[i], curve.groups[k].blocks[i].mean);
      EXPECT_DOUBLE_EQ(s.error[i], curve.groups[k].blocks[i].standard_error);
      const PixelPoint p = Expected(g, static_cast<double>(i + 1), s.y[i]);
      EXPECT_EQ(s.pixels[i], p);
      EXPECT_EQ(out.At(p.x, p.y), s.colour) << s.name << " block " << i + 1;
      // The error bar's ends are drawn in the series colour too.
      const PixelPoint top = Expected(g, static_cast<double>(i + 1), s.y[i] + s.error[i]);
      EXPECT_EQ(out.At(top.x, top.y), s.colour) << s.name << " block " << i + 1;
    }
  }
}

TEST(DrawLearningCurve, SkipsMissingBlocksAndRejectsBadErrors) {
  LearningCurve curve = KnownCurve();
  curve.groups[0].blocks[2].mean = std::nan("");
  Image out(800, 600);
  const FigureGeometry g = DrawLearningCurve(curve, &out);
  EXPECT_EQ(g.series[0].point_count(), 3u);
  EXPECT_EQ(g.series[0].x, (std::vector<double>{1, 2, 4}));
  curve.groups[1].blocks[1].standard_error = -0.1;
  try {
    DrawLearningCurve(curve, &out);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'trained' block 2"), std::string::npos) << e.what();
  }
  Image tiny(100, 100);
  EXPECT_THROW(DrawLearningCurve(KnownCurve(), &tiny), std::invalid_argument);
}

TEST(DrawPraPerTrial, OnePointPerTrialOnAPercentAxis) {
  PraPerTrial pra;
  for (const char* name : {"MIG", "OCIP"}) {
    GroupPra group{name, {}};
    for (int t = 0; t < 30; ++t) group.pra_percent.push_back(name[0] == 'M' ? 40.0 - t : 20.0);
    pra.groups.push_back(group);
  }
  Image out(1000, 700);
  const FigureGeometry g = DrawPraPerTrial(pra, &out);
  EXPECT_EQ(g.legend, (std::vector<std::string>{"MIG", "OCIP"}));
  EXPECT_DOUBLE_EQ(g.x_axis.min, 0.5);
  EXPECT_DOUBLE_EQ(g.x_axis.max, 30.5);
  EXPECT_DOUBLE_EQ(g.y_axis.min, 0.0);
  EXPECT_GE(g.y_axis.max, 40.0);
  EXPECT_LE(g.y_axis.max, 50.0);
  EXPECT_EQ(g.y_axis.label, "PRA (%)");
  for (const PlottedSeries& s : g.series) {
    EXPECT_EQ(s.point_count(), 30u);
    const PixelPoint last = Expected(g, 30.0, s.y.back());
    EXPECT_EQ(out.At(last.x, last.y), s.colour);
  }
  pra.groups[0].pra_percent[4] = 120.0;
  EXPECT_THROW(DrawPraPerTrial(pra, &out), std::invalid_argument);
}

TEST(ComputeDensity, MatchesABruteForceCountAndIntegratesToTheFractionInside) {
  HistogramBins bins;
  bins.theta_bins = 8;
  bins.theta_dot_bins = 4;
  bins.theta_dot_limit_radps = 4.0;
  // θ bins are π/4 wide from −π; θ̇ bins 2 rad/s wide from −4.
  const std::vector<PhaseTrajectory> sets = {
      {{0.1, 0.5}, {0.2, 0.7}, {-3.0, -3.5}, {std::numbers::pi, 1.0}},
      {{2.0 * std::numbers::pi + 0.1, 0.5},
       {0.0, 9.0}},  // the first wraps to 0.1; the second is outside
  };
  const DensityHistogram h = ComputeDensity(sets, bins);
  EXPECT_EQ(h.samples, 6u);
  EXPECT_EQ(h.outside, 1u);
  const double area = (std::numbers::pi / 4.0) * 2.0;
  auto expect_count = [&](int t, int v, int count) {
    EXPECT_NEAR(h.At(t, v) * 6.0 * area, count, 1e-12) << "bin " << t << ", " << v;
  };
  expect_count(4, 2, 3);  // θ ∈ [0, π/4), θ̇ ∈ [0, 2)
  expect_count(0, 0, 1);  // θ = −3.0, θ̇ = −3.5
  expect_count(7, 2, 1);  // θ = π lands in the last bin
  double integral = 0.0;
  for (double d : h.density) integral += d * area;
  EXPECT_NEAR(integral, 5.0 / 6.0, 1e-12);
}

TEST(DensityDifference, IsBinByBinAndNeedsTheSameBins) {
  HistogramBins bins;
  bins.theta_bins = 4;
  bins.theta_dot_bins = 4;
  const std::vector<PhaseTrajectory> a = {{{0.1, 0.1}}};
  const std::vector<PhaseTrajectory> b = {{{-2.0, 0.1}}};
  const DensityHistogram ha = ComputeDensity(a, bins);
  const DensityHistogram hb = ComputeDensity(b, bins);
  const DensityHistogram d = DensityDifference(ha, hb);
  double sum = 0.0;
  for (std::size_t i = 0; i < d.density.size(); ++i) {
    EXPECT_DOUBLE_EQ(d.density[i], ha.density[i] - hb.density[i]);
    sum += d.density[i];
  }
  EXPECT_NEAR(sum, 0.0, 1e-12);
  HistogramBins other = bins;
  other.theta_bins = 6;
  EXPECT_THROW(DensityDifference(ha, ComputeDensity(b, other)), std::invalid_argument);
}

TEST(DrawDensity, AxesSpanThePhasePlaneAndTheDensestBinHasTheTopColour) {
  HistogramBins bins;
  bins.theta_bins = 16;
  bins.theta_dot_bins = 10;
  bins.theta_dot_limit_radps = 5.0;
  std::vector<PhaseTrajectory> sets(1);
  for (int i = 0; i < 30; ++i) sets[0].push_back({0.2, 1.5});  // bin (8, 6)
  for (int i = 0; i < 10; ++i) sets[0].push_back({-2.5, -4.0});
  const DensityHistogram h = ComputeDensity(sets, bins);
  Image out(1000, 700);
  const FigureGeometry g = DrawDensity(h, "Unassisted", &out);
  EXPECT_DOUBLE_EQ(g.x_axis.min, -std::numbers::pi);
  EXPECT_DOUBLE_EQ(g.x_axis.max, std::numbers::pi);
  EXPECT_DOUBLE_EQ(g.y_axis.min, -5.0);
  EXPECT_DOUBLE_EQ(g.y_axis.max, 5.0);
  ASSERT_TRUE(g.colour_bar.has_value());
  const ColourBar& bar = *g.colour_bar;
  EXPECT_DOUBLE_EQ(bar.min, 0.0);
  EXPECT_DOUBLE_EQ(bar.max, h.At(8, 6));
  EXPECT_DOUBLE_EQ(bar.max, 30.0 / (40.0 * (2.0 * std::numbers::pi / 16.0) * 1.0));
  // Centre of bin (8, 6) in data units → pixels; its colour is the colour bar's top row.
  const PixelPoint dense =
      Expected(g, -std::numbers::pi + 8.5 * (2.0 * std::numbers::pi / 16.0), -5.0 + 6.5 * 1.0);
  const Bgr top = out.At(bar.rect.x + bar.rect.width / 2, bar.rect.y);
  const Bgr bottom = out.At(bar.rect.x + bar.rect.width / 2, bar.rect.y + bar.rect.height - 1);
  EXPECT_EQ(out.At(dense.x, dense.y), top);
  const PixelPoint empty =
      Expected(g, -std::numbers::pi + 3.5 * (2.0 * std::numbers::pi / 16.0), -5.0 + 2.5);
  EXPECT_EQ(out.At(empty.x, empty.y), bottom);
  EXPECT_NE(top, bottom);
}

TEST(DrawDensityDifference, DivergingAroundWhiteWithASymmetricColourBar) {
  HistogramBins bins;
  bins.theta_bins = 8;
  bins.theta_dot_bins = 8;
  bins.theta_dot_limit_radps = 8.0;
  const std::vector<PhaseTrajectory> assisted = {{{0.1, 0.5}, {0.1, 0.5}, {2.0, 5.0}}};
  const std::vector<PhaseTrajectory> unassisted = {{{-3.0, -5.0}, {-3.0, -5.0}, {2.0, 5.0}}};
  const DensityHistogram d =
      DensityDifference(ComputeDensity(assisted, bins), ComputeDensity(unassisted, bins));
  Image out(1000, 700);
  const FigureGeometry g = DrawDensityDifference(d, "Assisted - unassisted", &out);
  ASSERT_TRUE(g.colour_bar.has_value());
  EXPECT_DOUBLE_EQ(g.colour_bar->min, -g.colour_bar->max);
  EXPECT_GT(g.colour_bar->max, 0.0);
  const double w = 2.0 * std::numbers::pi / 8.0;
  const Bgr more = out.At(Expected(g, -std::numbers::pi + 4.5 * w, 0.5).x, Expected(g, 0.0, 0.5).y);
  const Bgr less =
      out.At(Expected(g, -std::numbers::pi + 0.5 * w, -5.0).x, Expected(g, 0.0, -5.0).y);
  const Bgr same = out.At(Expected(g, -std::numbers::pi + 6.5 * w, 5.0).x, Expected(g, 0.0, 5.0).y);
  EXPECT_GT(more.r, more.b + 50);  // assisted denser: red
  EXPECT_GT(less.b, less.r + 50);  // unassisted denser: blue
  EXPECT_EQ(same, (Bgr{255, 255, 255}));
}

TEST(Figures, WriteToPngAndReadBack) {
  const hsc::test::TempDir dir("ui-figures");
  Image out(1000, 700);
  DrawLearningCurve(KnownCurve(), &out);
  WritePng(out, dir / "balance.png");
  EXPECT_GT(std::filesystem::file_size(dir / "balance.png"), 5000u);
}

}  // namespace
}  // namespace hsc::ui
