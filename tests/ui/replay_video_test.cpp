#include "hsc/ui/replay_video.hpp"

#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "colour_search.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/ui/palette.hpp"

namespace hsc::ui {
namespace {

// A trial of n ticks at 60 Hz: the cart sways, inputs alternate accepted/rejected in runs.
std::vector<ReplaySample> Trial(int n, int run = 10) {
  std::vector<ReplaySample> samples;
  for (int i = 0; i < n; ++i) {
    ReplaySample s;
    s.t_s = i / 60.0;
    s.x = core::State(3.0 - 0.02 * i, 0.0, std::sin(s.t_s), 0.0);
    s.u_user_mps2 = 12.0 * std::sin(4.0 * s.t_s);
    s.accepted = (i / run) % 2 == 0;
    s.u_applied_mps2 = s.accepted ? s.u_user_mps2 : 0.0;
    samples.push_back(s);
  }
  return samples;
}

TEST(ReplayRenderer, FrameCountFollowsDurationTimesRate) {
  const std::vector<ReplaySample> samples = Trial(61);  // exactly 1 s
  EXPECT_EQ(ReplayRenderer(DisplayConfig{}, samples, ReplayOptions{60.0}).frame_count(), 61);
  EXPECT_EQ(ReplayRenderer(DisplayConfig{}, samples, ReplayOptions{25.0}).frame_count(), 26);
  EXPECT_EQ(ReplayRenderer(DisplayConfig{}, Trial(1), ReplayOptions{}).frame_count(), 1);
}

TEST(ReplayRenderer, ShowsTheSceneAboveAndTheAcceptanceBandBelow) {
  const std::vector<ReplaySample> samples = Trial(40);
  DisplayConfig config;
  const ReplayRenderer renderer(config, samples);
  Image frame = renderer.MakeFrame();
  EXPECT_EQ(frame.width(), 1280);
  EXPECT_EQ(frame.height(), 720 + 240);
  renderer.DrawFrame(renderer.frame_count() - 1, &frame);
  // The bob is in the scene part, where the participant display puts it for the last state.
  const SceneGeometry g = MakeSceneGeometry(config);
  const PixelPoint bob = BobPixel(g, samples.back().x);
  const test::ColourBlob found =
      test::FindColour(frame.data(), frame.width(), frame.height(), palette::kBob, 0, 0,
                       frame.width(), config.height_px);
  EXPECT_NEAR(found.centroid_x, bob.x, 1.5);
  EXPECT_NEAR(found.centroid_y, bob.y, 1.5);
  // The chart's band is green over accepted runs and red over rejected ones, in time order.
  const PixelRect plot = renderer.chart_plot_rect();
  const int band_y = config.height_px + 240 * 5 / 100 + 3;
  auto colour_at_time = [&](double t) {
    const double x = plot.x + (t - samples.front().t_s) /
                                  (samples.back().t_s - samples.front().t_s) * (plot.width - 1);
    return frame.At(static_cast<int>(std::lround(x)), band_y);
  };
  const Bgr accepted = colour_at_time(5.0 / 60.0);   // ticks 0..9
  const Bgr rejected = colour_at_time(15.0 / 60.0);  // ticks 10..19
  EXPECT_GT(accepted.g, accepted.r + 40);
  EXPECT_GT(rejected.r, rejected.g + 40);
  EXPECT_EQ(colour_at_time(25.0 / 60.0), accepted);
  EXPECT_EQ(colour_at_time(35.0 / 60.0), rejected);
  // Early frames draw the band only up to their own time.
  renderer.DrawFrame(5, &frame);
  EXPECT_EQ(colour_at_time(15.0 / 60.0), (Bgr{255, 255, 255}));
}

TEST(WriteReplayVideo, ShortTrialReadsBackWithTheRightFrameCountAndSize) {
  const hsc::test::TempDir dir("ui-replay");
  const std::vector<ReplaySample> samples = Trial(31);  // 0.5 s
  for (const VideoFormat format : {VideoFormat::kMjpgAvi, VideoFormat::kMp4vMp4}) {
    ReplayOptions options;
    options.fps = 30.0;
    options.format = format;
    const auto path = dir / (std::string("replay") + VideoExtension(format));
    const int written = WriteReplayVideo(DisplayConfig{}, samples, options, path);
    EXPECT_EQ(written, 16);  // floor(0.5 s × 30) + 1
    cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(capture.isOpened()) << path;
    cv::Mat m;
    int frames = 0;
    while (frames < 100 && capture.read(m)) {
      EXPECT_EQ(m.cols, 1280);
      EXPECT_EQ(m.rows, 960);
      ++frames;
    }
    EXPECT_EQ(frames, 16) << path;
  }
}

TEST(ReplayRenderer, RejectsEmptyOrUnorderedSamplesNamingTheSample) {
  EXPECT_THROW(ReplayRenderer(DisplayConfig{}, std::vector<ReplaySample>{}), std::invalid_argument);
  std::vector<ReplaySample> samples = Trial(5);
  samples[3].t_s = 0.0;
  try {
    ReplayRenderer renderer(DisplayConfig{}, samples);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hsc::ui
