#include "hsc/ui/offscreen_sinks.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "hsc/ui/detail/cv_image.hpp"

namespace hsc::ui {

void WritePng(const Image& image, const std::filesystem::path& path) {
  if (image.empty()) throw std::runtime_error("PNG '" + path.string() + "': the image is empty");
  bool ok = false;
  std::string reason = "cv::imwrite returned false";
  try {
    ok = cv::imwrite(path.string(), detail::AsMat(image));
  } catch (const cv::Exception& e) {
    reason = e.what();
  }
  if (!ok) throw std::runtime_error("cannot write PNG '" + path.string() + "': " + reason);
}

PngSequenceSink::PngSequenceSink(std::filesystem::path directory, std::string prefix)
    : directory_(std::move(directory)), prefix_(std::move(prefix)) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec || !std::filesystem::is_directory(directory_)) {
    throw std::runtime_error("cannot create PNG frame directory '" + directory_.string() +
                             "': " + (ec ? ec.message() : std::string("not a directory")));
  }
}

std::filesystem::path PngSequenceSink::FramePath(long index) const {
  char name[32];
  std::snprintf(name, sizeof name, "_%06ld.png", index);
  return directory_ / (prefix_ + name);
}

void PngSequenceSink::Show(const Image& frame) {
  WritePng(frame, FramePath(frames_));
  ++frames_;
}

const char* VideoExtension(VideoFormat format) {
  return format == VideoFormat::kMjpgAvi ? ".avi" : ".mp4";
}

struct VideoSink::Writer {
  cv::VideoWriter writer;
};

VideoSink::VideoSink(const std::filesystem::path& path, VideoFormat format, double fps,
                     int width_px, int height_px)
    : writer_(std::make_unique<Writer>()), path_(path), width_px_(width_px), height_px_(height_px) {
  if (width_px < 16 || height_px < 16 || width_px % 2 != 0 || height_px % 2 != 0) {
    throw std::invalid_argument("video '" + path.string() + "' size " + std::to_string(width_px) +
                                "x" + std::to_string(height_px) +
                                ": expected even sides of at least 16 px");
  }
  if (!std::isfinite(fps) || fps <= 0.0 || fps > 240.0) {
    throw std::invalid_argument("video '" + path.string() + "' fps " + std::to_string(fps) +
                                ": expected a rate in (0, 240] frames/s");
  }
  const int fourcc = format == VideoFormat::kMjpgAvi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                                     : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  bool opened = false;
  try {
    opened = writer_->writer.open(path.string(), cv::CAP_FFMPEG, fourcc, fps,
                                  cv::Size(width_px, height_px), true);
  } catch (const cv::Exception&) {
    opened = false;
  }
  if (!opened) {
    throw std::runtime_error("cannot open video '" + path.string() + "' for writing (" +
                             (format == VideoFormat::kMjpgAvi ? "MJPG/AVI" : "mp4v/MP4") +
                             " through FFmpeg)");
  }
}

VideoSink::~VideoSink() {
  Close();
}

void VideoSink::Show(const Image& frame) {
  if (!writer_->writer.isOpened()) {
    throw std::runtime_error("video '" + path_.string() + "' is closed");
  }
  if (frame.width() != width_px_ || frame.height() != height_px_) {
    throw std::runtime_error("video '" + path_.string() + "': frame is " +
                             std::to_string(frame.width()) + "x" + std::to_string(frame.height()) +
                             ", expected " + std::to_string(width_px_) + "x" +
                             std::to_string(height_px_));
  }
  writer_->writer.write(detail::AsMat(frame));
  ++frames_;
}

void VideoSink::Close() {
  if (writer_ && writer_->writer.isOpened()) writer_->writer.release();
}

}  // namespace hsc::ui
