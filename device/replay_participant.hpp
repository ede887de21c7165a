#pragma once

// Replays a recorded handle-force trace exactly: the lateral force column of an exported
// trial (its 1 kHz `_device.csv`, or any CSV with such a column). The trace is aligned to each
// trial's start: its first row is the force of the trial's first device tick; before the
// first trial, between trials and past its end nobody pushes. With a time column the force is
// held from each row's time until the next (times relative to the first row); without one,
// one row per device tick. The forces are replayed as recorded sensor readings: the
// simulated arm adds no sensor noise to them.

#include <filesystem>
#include <string>
#include <vector>

#include "hsc/device/participant.hpp"

namespace hsc::device {

class ReplayParticipant final : public Participant {
 public:
  /// One force per device tick (N, cart axis).
  explicit ReplayParticipant(std::vector<double> force_x_n);
  /// Sample-and-hold: force_x_n[i] from time_s[i] − time_s[0] on.
  /// @throws std::invalid_argument if the sizes differ or times are not increasing.
  ReplayParticipant(std::vector<double> time_s, std::vector<double> force_x_n);

  /// Loads a CSV with a header row. Force column: `column` if given, else the first of
  /// handle_force_n (the exported 60 Hz samples' column), force_x_n, handle_force_x_n,
  /// f_user_x_n, force_n (the exported 1 kHz device samples' column). Time column (optional):
  /// time_s or t_s.
  /// @throws std::runtime_error naming the file, and the line/column where it is wrong.
  static ReplayParticipant FromCsv(const std::filesystem::path& path,
                                   const std::string& column = "");

  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState& handle) override;
  /// Rewinds the trace: its first row is pushed at the next tick.
  void ObserveTrialStart() override;
  bool IsSensorRecording() const override { return true; }

  std::size_t size() const { return force_x_n_.size(); }

 private:
  std::vector<double> time_s_;  // empty: one row per tick
  std::vector<double> force_x_n_;
  std::size_t next_ = 0;
  double start_time_s_ = 0.0;
  bool in_trial_ = false;  // a trial has started since the model was installed
  bool started_ = false;   // the trial's first tick has been pushed (its time noted)
};

}  // namespace hsc::device
