#include "hsc/ui/window_sink.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <opencv2/highgui.hpp>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "hsc/ui/detail/cv_image.hpp"

// Last: Xlib defines macros (None, Status, Bool) other headers use as names.
#include <X11/Xlib.h>

namespace hsc::ui {

namespace {

bool ConnectUnix(const std::string& path, bool abstract) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::size_t offset = abstract ? 1 : 0;
  if (path.size() + offset >= sizeof addr.sun_path) {
    ::close(fd);
    return false;
  }
  std::memcpy(addr.sun_path + offset, path.data(), path.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + offset + path.size() +
                                          (abstract ? 0 : 1));
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len) == 0;
  ::close(fd);
  return ok;
}

bool ConnectTcp(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return false;
  bool ok = false;
  for (addrinfo* a = found; a != nullptr && !ok; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    ok = ::connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return ok;
}

}  // namespace

std::optional<std::string> XDisplayProblem() {
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  if (platform != nullptr && *platform != '\0' && std::strncmp(platform, "xcb", 3) != 0) {
    return std::nullopt;
  }
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    return std::string("no X display: DISPLAY is not set");
  }
  const std::string value(display);
  const std::size_t colon = value.rfind(':');
  if (colon == std::string::npos || colon + 1 >= value.size()) {
    return "DISPLAY='" + value + "' is not of the form [host]:number[.screen]";
  }
  const std::string host = value.substr(0, colon);
  const std::string rest = value.substr(colon + 1);
  char* end = nullptr;
  errno = 0;
  const long number = std::strtol(rest.c_str(), &end, 10);
  if (end == rest.c_str() || errno != 0 || number < 0 || number > 9999 ||
      (*end != '\0' && *end != '.')) {
    return "DISPLAY='" + value + "' is not of the form [host]:number[.screen]";
  }
  bool reachable = false;
  if (host.empty() || host == "unix") {
    const std::string socket_path = "/tmp/.X11-unix/X" + std::to_string(number);
    reachable = ConnectUnix(socket_path, true) || ConnectUnix(socket_path, false);
  } else {
    reachable = ConnectTcp(host, 6000 + static_cast<int>(number));
  }
  if (!reachable) return "cannot connect to X display DISPLAY='" + value + "'";
  return std::nullopt;
}

WindowSink::WindowSink(std::string title, std::optional<PixelPoint> top_left)
    : title_(std::move(title)) {
  const std::string advice =
      "; run with a display (or under xvfb-run) or use the offscreen backend";
  if (const auto problem = XDisplayProblem()) {
    throw std::runtime_error("cannot open window '" + title_ + "': " + *problem + advice);
  }
  try {
    cv::namedWindow(title_, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    if (top_left) cv::moveWindow(title_, top_left->x, top_left->y);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot open window '" + title_ + "': " + e.what() + advice);
  }
}

WindowSink::~WindowSink() {
  if (x_display_ != nullptr) XCloseDisplay(static_cast<Display*>(x_display_));
  try {
    cv::destroyWindow(title_);
  } catch (const cv::Exception&) {
    // The window is gone already (closed by the user); nothing to release.
  }
}

void WindowSink::Show(const Image& frame) {
  try {
    cv::imshow(title_, detail::AsMat(frame));
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot show a frame in window '" + title_ + "': " + e.what());
  }
  ++frames_;
}

int WindowSink::PollKey(int wait_ms) {
  return cv::waitKey(std::max(1, wait_ms));
}

}  // namespace hsc::ui

namespace hsc::ui {

std::optional<PixelPoint> WindowSink::Pointer() {
  if (x_display_ == nullptr) {
    x_display_ = XOpenDisplay(nullptr);
    if (x_display_ == nullptr) return std::nullopt;
  }
  Display* display = static_cast<Display*>(x_display_);
  Window root = 0;
  Window child = 0;
  int root_x = 0;
  int root_y = 0;
  int window_x = 0;
  int window_y = 0;
  unsigned int mask = 0;
  if (!XQueryPointer(display, DefaultRootWindow(display), &root, &child, &root_x, &root_y,
                     &window_x, &window_y, &mask)) {
    return std::nullopt;  // on another screen
  }
  cv::Rect frame;
  try {
    frame = cv::getWindowImageRect(title_);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  const int x = root_x - frame.x;
  const int y = root_y - frame.y;
  if (frame.width <= 0 || x < 0 || y < 0 || x >= frame.width || y >= frame.height) {
    return std::nullopt;
  }
  return PixelPoint{x, y};
}

}  // namespace hsc::ui
