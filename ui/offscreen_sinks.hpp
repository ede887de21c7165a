#pragma once

// The offscreen backends: numbered PNG frames and video files (cv::VideoWriter; MJPG in AVI
// and mp4v in MP4 both work with Debian's OpenCV).

#include <filesystem>
#include <memory>
#include <string>

#include "hsc/ui/frame_sink.hpp"

namespace hsc::ui {

/// Writes one image as PNG.
/// @throws std::runtime_error naming the path if it cannot be written.
void WritePng(const Image& image, const std::filesystem::path& path);

/// Writes <directory>/<prefix>_000000.png, _000001.png, … (the directory is created).
class PngSequenceSink final : public FrameSink {
 public:
  /// @throws std::runtime_error naming the directory if it cannot be created.
  PngSequenceSink(std::filesystem::path directory, std::string prefix);
  void Show(const Image& frame) override;
  long frames_shown() const override { return frames_; }
  /// Path of frame `index`.
  std::filesystem::path FramePath(long index) const;

 private:
  std::filesystem::path directory_;
  std::string prefix_;
  long frames_ = 0;
};

enum class VideoFormat {
  kMjpgAvi,  ///< Motion JPEG in AVI: plays everywhere, larger files.
  kMp4vMp4,  ///< MPEG-4 part 2 in MP4.
};

/// The container's usual extension: ".avi" or ".mp4".
const char* VideoExtension(VideoFormat format);

/// A video file of fixed frame size and rate.
class VideoSink final : public FrameSink {
 public:
  /// @throws std::invalid_argument for a size below 16×16 or odd, or fps outside (0, 240].
  /// @throws std::runtime_error naming the path if the writer cannot be opened.
  VideoSink(const std::filesystem::path& path, VideoFormat format, double fps, int width_px,
            int height_px);
  ~VideoSink() override;
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;

  /// @throws std::runtime_error if the frame's size differs from the video's.
  void Show(const Image& frame) override;
  long frames_shown() const override { return frames_; }
  /// Finishes the file (also done by the destructor).
  void Close();

 private:
  struct Writer;
  std::unique_ptr<Writer> writer_;
  std::filesystem::path path_;
  int width_px_;
  int height_px_;
  long frames_ = 0;
};

}  // namespace hsc::ui
