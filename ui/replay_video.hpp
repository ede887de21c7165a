#pragma once

// A stored trial rendered as a movie: the participant's view above a strip chart of u_user,
// u_applied and accepted (the paper's Fig. 5, drawn up to the current time).

#include <filesystem>
#include <span>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/ui/image.hpp"
#include "hsc/ui/offscreen_sinks.hpp"
#include "hsc/ui/participant_display.hpp"
#include "hsc/ui/scene_geometry.hpp"

namespace hsc::ui {

/// One stored filter tick of a trial.
struct ReplaySample {
  double t_s = 0.0;                     ///< Trial time.
  core::State x = core::State::Zero();  ///< Displayed state at t_s.
  double u_user_mps2 = 0.0;             ///< The participant's input.
  double u_applied_mps2 = 0.0;          ///< What the filter let through (u_user or the rejection).
  bool accepted = true;
};

struct ReplayOptions {
  double fps = 60.0;
  int chart_height_px = 240;  ///< Below the participant view.
  VideoFormat format = VideoFormat::kMjpgAvi;
};

/// Frames of a replay. The participant view is config's size; the strip chart spans its width.
/// Frame k shows time t_first + k / fps with the last sample at or before it, so a trial of
/// duration D has floor(D · fps) + 1 frames.
class ReplayRenderer {
 public:
  /// @throws std::invalid_argument if samples is empty, a time is non-finite or decreasing
  /// (naming the sample), fps is outside (0, 240], or the chart height is below 120 px.
  ReplayRenderer(const DisplayConfig& config, std::span<const ReplaySample> samples,
                 const ReplayOptions& options = {});

  int frame_count() const { return frame_count_; }
  int width_px() const;
  int height_px() const;
  /// Where the strip chart's plot is (inside the frame).
  PixelRect chart_plot_rect() const { return chart_plot_; }
  Image MakeFrame() const;
  /// Draws frame `index` (0 ≤ index < frame_count(); aborts otherwise). Uses an internal scene
  /// buffer: one renderer draws on one thread at a time.
  void DrawFrame(int index, Image* out) const;

 private:
  DisplayConfig config_;
  ParticipantDisplay display_;
  mutable Image scene_;
  std::span<const ReplaySample> samples_;
  ReplayOptions options_;
  int frame_count_ = 0;
  PixelRect chart_plot_;
  double u_limit_ = 1.0;
};

/// Renders every frame to a video file; returns the number of frames written.
/// @throws what ReplayRenderer and VideoSink throw.
int WriteReplayVideo(const DisplayConfig& config, std::span<const ReplaySample> samples,
                     const ReplayOptions& options, const std::filesystem::path& path);

}  // namespace hsc::ui
