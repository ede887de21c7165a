#pragma once

// A fast, storage-free harness for calibrating participant models: one simulated device (the
// same DeviceLoop, SimulatedArm and participant model nact3d-device runs) driven in lockstep
// through unassisted trials, the way the session runner drives it: re-home and rest, a
// countdown, then the trial with every input accepted. Each trial period runs through
// core::FilterTick, the filter period the session runner runs (the same device ticks per period,
// the same pendulum integration), without a controller or criterion; the participant sees only
// the displayed task state, one filter period late. No nominal controller and no disk, so a
// trial costs only its device ticks. With `assistance` set, the same harness runs assisted
// trials: every period's decision of that shared control (controller, applied and shadow
// criterion) reaches the handle on the next period's ticks, as in a session, so the participant
// models' sanity checks can compare criteria without storage.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/device/device_config.hpp"
#include "hsc/device/participant.hpp"

namespace hsc::device {

struct UnassistedTrialsOptions {
  DeviceConfig config;  ///< config.task is the task; the clock mode is forced to lockstep.
  double filter_period_s = 1.0 / 60.0;
  double trial_s = 30.0;
  double countdown_s = 3.0;
  double rest_s = 5.0;  ///< Between trials (re-homing runs at least this long, until done).
  double initial_theta_rad = 3.141592653589793;         ///< Every trial starts at rest here.
  std::uint64_t arm_seed = 1;                           ///< Sensor noise of the simulated arm.
  std::optional<core::SharedControlParams> assistance;  ///< Empty: every input accepted.
};

class UnassistedTrials {
 public:
  /// Sets the device up (limits, inertia, zeroed sensor) and enables it.
  /// @throws std::invalid_argument for a bad configuration, std::runtime_error when the
  ///         device refuses the set-up.
  UnassistedTrials(const UnassistedTrialsOptions& options,
                   std::unique_ptr<Participant> participant);
  ~UnassistedTrials();
  UnassistedTrials(const UnassistedTrials&) = delete;
  UnassistedTrials& operator=(const UnassistedTrials&) = delete;

  /// Rest (re-home), countdown and one trial; returns its samples, one per filter period
  /// (valid until the next call). @throws std::runtime_error when the device faults.
  const std::vector<core::MetricSample>& RunTrial();
  /// The decisions of the last trial's periods, one per sample (without assistance everything
  /// accepted and the controller not run).
  const std::vector<core::Decision>& decisions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hsc::device
