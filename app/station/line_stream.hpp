#pragma once

// An output stream that hands each line written to it to a function: what a command prints on
// the terminal goes, line by line, to a log in the station's window. Writes from several
// threads are serialised.

#include <functional>
#include <mutex>
#include <ostream>
#include <streambuf>
#include <string>

namespace hsc::app::station {

class LineBuffer : public std::streambuf {
 public:
  explicit LineBuffer(std::function<void(const std::string&)> on_line)
      : on_line_(std::move(on_line)) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (traits_type::to_char_type(c) == '\n') {
      on_line_(line_);
      line_.clear();
    } else {
      line_.push_back(traits_type::to_char_type(c));
    }
    return c;
  }
  int sync() override {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!line_.empty()) {
      on_line_(line_);
      line_.clear();
    }
    return 0;
  }

 private:
  std::function<void(const std::string&)> on_line_;
  std::mutex mutex_;
  std::string line_;
};

class LineStream : public std::ostream {
 public:
  explicit LineStream(std::function<void(const std::string&)> on_line)
      : std::ostream(nullptr), buffer_(std::move(on_line)) {
    rdbuf(&buffer_);
  }

 private:
  LineBuffer buffer_;
};

}  // namespace hsc::app::station
