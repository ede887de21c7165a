#include "hsc/device/replay_participant.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hsc::device {

namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
      cell = cell.substr(1, cell.size() - 2);
    }
    cells.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

int FindColumn(const std::vector<std::string>& header, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

ReplayParticipant::ReplayParticipant(std::vector<double> force_x_n)
    : force_x_n_(std::move(force_x_n)) {}

ReplayParticipant::ReplayParticipant(std::vector<double> time_s, std::vector<double> force_x_n)
    : time_s_(std::move(time_s)), force_x_n_(std::move(force_x_n)) {
  if (time_s_.size() != force_x_n_.size()) {
    throw std::invalid_argument("replay trace: " + std::to_string(time_s_.size()) + " times but " +
                                std::to_string(force_x_n_.size()) +
                                " forces; expected as many of each");
  }
  for (std::size_t i = 1; i < time_s_.size(); ++i) {
    if (!(time_s_[i] > time_s_[i - 1])) {
      throw std::invalid_argument("replay trace: time " + std::to_string(time_s_[i]) + " at row " +
                                  std::to_string(i) +
                                  " is not after the previous one; expected increasing times");
    }
  }
}

ReplayParticipant ReplayParticipant::FromCsv(const std::filesystem::path& path,
                                             const std::string& column) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("replay file " + path.string() + ": cannot be opened");
  std::string line;
  if (!std::getline(in, line)) {
    throw std::runtime_error("replay file " + path.string() + ": empty; expected a header row");
  }
  const auto header = SplitCsvLine(line);
  const int force_col = column.empty()
                            ? FindColumn(header, {"handle_force_n", "force_x_n", "handle_force_x_n",
                                                  "f_user_x_n", "force_n"})
                            : FindColumn(header, {column.c_str()});
  if (force_col < 0) {
    throw std::runtime_error("replay file " + path.string() + ": no force column (" +
                             (column.empty()
                                  ? std::string("handle_force_n, force_x_n, handle_force_x_n, "
                                                "f_user_x_n or force_n")
                                  : column) +
                             ") in the header \"" + line + "\"");
  }
  const int time_col = FindColumn(header, {"time_s", "t_s"});
  std::vector<double> times;
  std::vector<double> forces;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r") continue;
    const auto cells = SplitCsvLine(line);
    auto number = [&](int col, const char* what) {
      if (col >= static_cast<int>(cells.size())) {
        throw std::runtime_error("replay file " + path.string() + " line " +
                                 std::to_string(line_number) + ": no " + what + " cell");
      }
      const std::string& text = cells[static_cast<std::size_t>(col)];
      double value = 0.0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
        throw std::runtime_error("replay file " + path.string() + " line " +
                                 std::to_string(line_number) + ": " + what + " \"" + text +
                                 "\"; expected a finite number");
      }
      return value;
    };
    forces.push_back(number(force_col, header[static_cast<std::size_t>(force_col)].c_str()));
    if (time_col >= 0) times.push_back(number(time_col, "time"));
  }
  if (time_col < 0) return ReplayParticipant(std::move(forces));
  try {
    return ReplayParticipant(std::move(times), std::move(forces));
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error("replay file " + path.string() + ": " + error.what());
  }
}

void ReplayParticipant::ObserveTrialStart() {
  in_trial_ = true;
  started_ = false;
  next_ = 0;
}

Vec3 ReplayParticipant::HandleForce(const HandleState& handle) {
  if (!in_trial_) return {};
  if (time_s_.empty()) {
    if (next_ >= force_x_n_.size()) return {};
    return {force_x_n_[next_++], 0.0, 0.0};
  }
  if (!started_) {
    started_ = true;
    start_time_s_ = handle.time_s;
  }
  // The row in force: the last one whose time has come. Times are compared to 10 µs: above
  // the float32 rounding of an exported trial's times, below any device tick.
  constexpr double kTimeTolerance_s = 1e-5;
  const double elapsed = handle.time_s - start_time_s_ + kTimeTolerance_s;
  const std::size_t n = time_s_.size();
  while (next_ < n && time_s_[next_] - time_s_[0] <= elapsed) ++next_;
  if (next_ == 0) return {};
  const std::size_t row = next_ - 1;
  // The last row lasts as long as the interval before it.
  if (row == n - 1) {
    const double last_span = n > 1 ? time_s_[n - 1] - time_s_[n - 2] : 0.0;
    if (elapsed >= time_s_[n - 1] - time_s_[0] + last_span) return {};
  }
  return {force_x_n_[row], 0.0, 0.0};
}

}  // namespace hsc::device
