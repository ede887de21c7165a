#include "hsc/ui/offscreen_sinks.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/ui/participant_display.hpp"

namespace hsc::ui {
namespace {

Image TestFrame() {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  ParticipantScreen screen;
  screen.task.x = core::State(0.5, 0.0, -1.0, 0.0);
  display.Draw(screen, &frame);
  return frame;
}

TEST(WritePng, FrameReadsBackByteForByte) {
  const hsc::test::TempDir dir("ui-png");
  const Image frame = TestFrame();
  const auto path = dir / "frame.png";
  WritePng(frame, path);
  const cv::Mat back = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(back.cols, frame.width());
  ASSERT_EQ(back.rows, frame.height());
  std::size_t differing = 0;
  for (int y = 0; y < back.rows; ++y) {
    for (int x = 0; x < back.cols; ++x) {
      const cv::Vec3b p = back.at<cv::Vec3b>(y, x);
      const Bgr q = frame.At(x, y);
      differing += (p[0] != q.b || p[1] != q.g || p[2] != q.r);
    }
  }
  EXPECT_EQ(differing, 0u);
}

TEST(WritePng, UnwritablePathNamesIt) {
  const hsc::test::TempDir dir("ui-png");
  const auto path = dir / "missing-dir" / "frame.png";
  try {
    WritePng(TestFrame(), path);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(PngSequenceSink, WritesNumberedFrames) {
  const hsc::test::TempDir dir("ui-png");
  PngSequenceSink sink(dir / "frames", "trial");
  const Image frame = TestFrame();
  for (int i = 0; i < 3; ++i) sink.Show(frame);
  EXPECT_EQ(sink.frames_shown(), 3);
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "trial_%06d.png", i);
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "frames" / name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "frames" / "trial_000003.png"));
}

void ExpectVideoReadsBack(VideoFormat format) {
  const hsc::test::TempDir dir("ui-video");
  const auto path = dir / (std::string("clip") + VideoExtension(format));
  const Image frame = TestFrame();
  {
    VideoSink sink(path, format, 30.0, frame.width(), frame.height());
    for (int i = 0; i < 12; ++i) sink.Show(frame);
    EXPECT_EQ(sink.frames_shown(), 12);
  }
  cv::VideoCapture capture(path.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened()) << path;
  int frames = 0;
  cv::Mat m;
  while (frames < 100 && capture.read(m)) {
    EXPECT_EQ(m.cols, frame.width());
    EXPECT_EQ(m.rows, frame.height());
    ++frames;
  }
  EXPECT_EQ(frames, 12);
}

TEST(VideoSink, MjpgAviReadsBackWithItsFrameCountAndSize) {
  ExpectVideoReadsBack(VideoFormat::kMjpgAvi);
}
TEST(VideoSink, Mp4vMp4ReadsBackWithItsFrameCountAndSize) {
  ExpectVideoReadsBack(VideoFormat::kMp4vMp4);
}

TEST(VideoSink, RejectsBadSettingsAndFrames) {
  const hsc::test::TempDir dir("ui-video");
  EXPECT_THROW(VideoSink(dir / "a.avi", VideoFormat::kMjpgAvi, 0.0, 640, 360),
               std::invalid_argument);
  EXPECT_THROW(VideoSink(dir / "a.avi", VideoFormat::kMjpgAvi, 30.0, 641, 360),
               std::invalid_argument);
  EXPECT_THROW(VideoSink(dir / "no-such-dir" / "a.avi", VideoFormat::kMjpgAvi, 30.0, 640, 360),
               std::runtime_error);
  VideoSink sink(dir / "b.avi", VideoFormat::kMjpgAvi, 30.0, 640, 360);
  EXPECT_THROW(sink.Show(TestFrame()), std::runtime_error);
}

}  // namespace
}  // namespace hsc::ui
