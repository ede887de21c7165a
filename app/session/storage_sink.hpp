#pragma once

// TrialSink onto the storage writer: trial rows, per-tick samples (and optionally the 1 kHz
// device samples) and the trial's outcome with metrics and timing QC. Nothing here waits for the
// disk: the writer's thread writes the row and computes the metrics (see storage::TrialWriter).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hsc/app/session/session_runner.hpp"
#include "hsc/app/session/trial_sink.hpp"
#include "hsc/base/triple_buffer.hpp"
#include "hsc/storage/trial_writer.hpp"

namespace hsc::app {

/// The storage writer's messages for the operator (TrialWriterOptions::on_problem), carried to
/// the runner's thread without a lock: Publish from the writer's thread only, Take from the
/// runner's only.
class StorageProblems {
 public:
  /// Writer thread. Keeps the first 159 bytes of the message.
  void Publish(const std::string& message);
  /// Runner thread; real-time safe. True, with the newest message, when one came since the last.
  bool Take(std::array<char, 160>* out);

 private:
  struct Problem {
    std::uint64_t count = 0;
    std::array<char, 160> text{};
  };
  base::TripleBuffer<Problem> latest_;
  std::uint64_t published_ = 0;  // writer thread
  std::uint64_t taken_ = 0;      // runner thread
};

/// A trial does not start while the database's file system has less than this free (64 MiB):
/// a 30-s trial with its 1 kHz device samples takes about 2 MB in the database and its WAL, and
/// as much again in a recovery file if the commit fails, so the margin keeps many trials' room
/// for what is running and for the file system's other users. See app/README.md, "Full disk".
inline constexpr std::int64_t kMinFreeBytesForATrial = std::int64_t{64} << 20;

class StorageTrialSink final : public TrialSink {
 public:
  StorageTrialSink(storage::TrialWriter& writer, std::int64_t session_id,
                   const RunnerTimings& timings, const DeviceSetup& setup, std::string actor,
                   bool device_samples, bool wait_when_full = false,
                   StorageProblems* problems = nullptr);

  void BeginTrial(const TrialBegin& begin) override;
  bool Push(const TickRecord& record) override;
  bool PushDeviceBatch(const device::DeviceSampleBatch& batch) override;
  void EndTrial(const TrialEnd& end) override;
  bool TakeProblem(std::array<char, 160>* out) override;
  /// False while the writer's commits find the disk full, and below kMinFreeBytesForATrial free
  /// on the database's file system (as the writer last measured it), naming the free space and
  /// the margin.
  bool ReadyForTrial(std::array<char, 160>* out) override;
  /// The writer's queues have room for one filter sample and, when stored, the device samples.
  bool HasRoom(std::uint32_t device_samples) override;

  /// The plan's set controls and metric parameters, so that SetSession can build each set's
  /// parameter JSON before the first trial instead of BeginTrial on the filter thread.
  void PrepareParameters(std::vector<core::SharedControlParams> set_controls,
                         const core::MetricParams& metrics);

  /// The session the trials belong to and the setup the device acknowledged for it, once the
  /// session row exists (after the set-up walk-through; before the first trial). Builds the
  /// parameter JSON of every prepared set control.
  void SetSession(std::int64_t session_id, const DeviceSetup& setup);

  /// The writer's handle of the open (or last) trial; value 0 before the first.
  storage::TrialHandle trial() const { return trial_; }
  int trials_begun() const { return trials_begun_; }

 private:
  storage::TrialWriter& writer_;
  std::int64_t session_id_;
  RunnerTimings timings_;
  DeviceSetup setup_;
  std::string actor_;
  bool device_samples_;
  /// Lockstep runs go faster than real time and may outrun the disk; there, and only there,
  /// a full queue is waited on (bounded) instead of dropping the sample.
  bool wait_when_full_;
  StorageProblems* problems_;
  storage::TrialHandle trial_;
  int trials_begun_ = 0;
  std::vector<core::SharedControlParams> set_controls_;
  core::MetricParams metrics_;
  std::vector<std::string> parameters_json_;  // by control index, built by SetSession
  /// Device time of the trial's first device sample (−1 before it): the trial's start, from
  /// which the stored device samples count their time.
  double device_t0_s_ = -1.0;
  bool shadow_ = false;
  bool criterion_ = false;
};

}  // namespace hsc::app
