#pragma once

// Session report figures (PNG through WritePng): learning curves per block of trials with
// standard-error bars (the paper's Figs. 7 and 9), PRA per trial, the (θ, θ̇) density histogram
// of a set of trajectories (Fig. 6) and the difference of two histograms (Fig. 8). Every Draw
// function returns what it plotted — axis ranges, ticks, points, legend — so tests and the
// report can check the picture against the data.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hsc/ui/image.hpp"

namespace hsc::ui {

// ---- what a figure plotted ---------------------------------------------------------------

struct Axis {
  double min = 0.0;
  double max = 1.0;
  std::vector<double> ticks;
  std::string label;  ///< With its unit: "balance time (s)".
};

struct PlottedSeries {
  std::string name;
  Bgr colour;
  std::vector<double> x;  ///< Data coordinates of the plotted points.
  std::vector<double> y;
  std::vector<double> error;       ///< ± half-length of each error bar (empty when none).
  std::vector<PixelPoint> pixels;  ///< Where each point's marker was drawn.
  std::size_t point_count() const { return x.size(); }
};

struct ColourBar {
  double min = 0.0;
  double max = 1.0;
  std::vector<double> ticks;
  std::string label;
  PixelRect rect;  ///< The gradient; min at the bottom row, max at the top row.
};

struct FigureGeometry {
  PixelRect plot_area;  ///< Inside the axes frame; x_axis.min at its left column, max at its right.
  Axis x_axis;
  Axis y_axis;  ///< y_axis.min at the bottom row, max at the top row.
  std::vector<PlottedSeries> series;
  std::vector<std::string> legend;  ///< Legend entries, top to bottom.
  std::optional<ColourBar> colour_bar;
};

/// The series colours in order (group 1, 2, …), on a white background.
std::span<const Bgr> SeriesColours();

// ---- learning curves ---------------------------------------------------------------------

struct BlockStat {
  double mean = 0.0;
  double standard_error = 0.0;  ///< Standard error of the mean across participants.
};

struct GroupBlocks {
  std::string group;              ///< Legend entry.
  std::vector<BlockStat> blocks;  ///< Block 1, 2, …; a NaN mean leaves that block out.
};

struct LearningCurve {
  std::string title;    ///< "Balance time".
  std::string y_label;  ///< With its unit: "balance time (s)".
  int trials_per_block = 5;
  std::vector<GroupBlocks> groups;
};

/// One line per group with error bars at block 1..N; x axis "block (5 trials each)".
/// @throws std::invalid_argument if there is no group, no finite point, a standard error is
/// negative or non-finite, or the image is smaller than 480×360.
FigureGeometry DrawLearningCurve(const LearningCurve& curve, Image* out);

// ---- percent of rejected actions per trial -----------------------------------------------

struct GroupPra {
  std::string group;
  std::vector<double> pra_percent;  ///< Trial 1, 2, …, each in [0, 100]; NaN leaves it out.
};

struct PraPerTrial {
  std::string title = "Percent of rejected actions";
  std::vector<GroupPra> groups;
};

/// @throws std::invalid_argument if there is no finite point, a value is outside [0, 100], or
/// the image is smaller than 480×360.
FigureGeometry DrawPraPerTrial(const PraPerTrial& pra, Image* out);

// ---- (θ, θ̇) density ---------------------------------------------------------------------

struct PhasePoint {
  double theta_rad = 0.0;
  double theta_dot_radps = 0.0;
};
using PhaseTrajectory = std::vector<PhasePoint>;

struct HistogramBins {
  int theta_bins = 64;      ///< Over θ ∈ (−π, π].
  int theta_dot_bins = 64;  ///< Over θ̇ ∈ [−limit, limit].
  double theta_dot_limit_radps = 10.0;
};

/// Probability density over (θ, θ̇) in s/rad² (count / (samples × bin area)), so it integrates
/// to the fraction of samples inside the θ̇ range. θ is wrapped first; samples with |θ̇| above
/// the limit are counted in `outside` and in `samples`, not in a bin.
struct DensityHistogram {
  HistogramBins bins;
  std::vector<double> density;  ///< Row-major: [theta_dot_bin * theta_bins + theta_bin].
  std::size_t samples = 0;
  std::size_t outside = 0;
  double At(int theta_bin, int theta_dot_bin) const;
  double theta_bin_width_rad() const;
  double theta_dot_bin_width_radps() const;
};

/// @throws std::invalid_argument for bins outside 2..1000, a non-positive limit, or
/// non-finite samples (naming the trajectory and sample).
DensityHistogram ComputeDensity(std::span<const PhaseTrajectory> trajectories,
                                const HistogramBins& bins);

/// a − b, bin by bin. @throws std::invalid_argument if their bins differ.
DensityHistogram DensityDifference(const DensityHistogram& a, const DensityHistogram& b);

/// Heat map (sequential colours, colour bar from 0 to the largest density).
/// @throws std::invalid_argument if the histogram is empty or the image is below 480×360.
FigureGeometry DrawDensity(const DensityHistogram& histogram, const std::string& title, Image* out);

/// Heat map of a difference (diverging colours, white at 0, colour bar symmetric about 0).
FigureGeometry DrawDensityDifference(const DensityHistogram& difference, const std::string& title,
                                     Image* out);

}  // namespace hsc::ui
