#include "hsc/device/unassisted_trials.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "hsc/core/filter/filter_tick.hpp"
#include "hsc/device/clock.hpp"
#include "hsc/device/device_loop.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {

namespace {

DeviceConfig LockstepConfig(const UnassistedTrialsOptions& options) {
  DeviceConfig config = options.config;
  config.clock_mode = ClockMode::kLockstep;
  ValidateDeviceConfig(config);
  return config;
}

SimulatedArmParams ArmParams(const DeviceConfig& config, std::uint64_t seed) {
  SimulatedArmParams params;
  params.period_s = config.period_s;
  params.start_position_m = config.start_position_m;
  params.seed = seed;
  return params;
}

void CheckTimes(const UnassistedTrialsOptions& options) {
  if (!(options.filter_period_s > 0.0) || !(options.trial_s > 0.0) ||
      !(options.countdown_s >= 0.0) || !(options.rest_s >= 0.0)) {
    throw std::invalid_argument(
        "unassisted trials: the filter period and trial must be > 0 s, countdown and rest "
        ">= 0 s");
  }
}

}  // namespace

struct UnassistedTrials::Impl {
  Impl(const UnassistedTrialsOptions& opts, std::unique_ptr<Participant> participant)
      : options(opts),
        config(LockstepConfig(opts)),
        arm(ArmParams(config, opts.arm_seed), std::move(participant)),
        loop(config, 1, arm, device_clock, wall_clock, &arm),
        tick([&] {
          CheckTimes(opts);
          core::FilterTickParams params;
          params.model = config.task;
          params.device_tick_s = config.period_s;
          params.metrics.sample_period_s = opts.filter_period_s;
          return params;
        }()) {
    if (options.assistance) control.emplace(*options.assistance);
    samples.reserve(static_cast<std::size_t>(options.trial_s / options.filter_period_s) + 4);
    decisions.reserve(samples.capacity());
    Control(ControlKind::kDisable);
    DeviceControl control;
    control.kind = ControlKind::kSetLimits;
    control.limits = config.limits;
    Control(control);
    control = {};
    control.kind = ControlKind::kSetInertia;
    control.inertia_kg = config.inertia_kg;
    Control(control);
    Control(ControlKind::kZeroSensor);
    Control(ControlKind::kEnable);
  }

  void Control(ControlKind kind) {
    DeviceControl control;
    control.kind = kind;
    Control(control);
  }
  void Control(DeviceControl control) {
    control.command_id = ++control_id;
    loop.PostControl(control);
    loop.Service();
    const DeviceStatus status = loop.Status();
    if (status.last_acked_command_id != control.command_id || !status.last_command_ok) {
      throw std::runtime_error(std::string("unassisted trials: the device refused a set-up "
                                           "control: ") +
                               status.last_command_reason.data());
    }
  }

  // One filter period: the command (with the state on display), then the device's batch. In a
  // trial the periods count from its start (`trial_period`), as the session runner counts them.
  void Exchange(FilterMode mode, std::int64_t trial_period = -1) {
    FilterCommand command;
    command.seq = ++seq;
    command.mode = mode;
    command.trial_id = mode == FilterMode::kTrial ? trial_id : 0;
    command.action = mode == FilterMode::kTrial ? next_action : core::FilterAction::kAccept;
    command.u_applied_mps2 = mode == FilterMode::kTrial ? next_u_applied : 0.0;
    command.ticks_to_advance = core::DeviceTicksInPeriod(trial_period >= 0 ? trial_period : period,
                                                         options.filter_period_s, config.period_s);
    ++period;
    command.task_state = displayed;
    loop.Lockstep(command, &batch);
    // Momentary faults (a track end, a clamped force) are part of a trial; a latched one
    // (safe hold) ends the harness.
    if (batch.count > 0 && batch.samples[batch.count - 1].mode == DeviceMode::kSafeHold) {
      throw std::runtime_error("unassisted trials: the device latched a safe hold (fault bits " +
                               std::to_string(batch.samples[batch.count - 1].faults) + ")");
    }
  }

  std::span<const DeviceSample> Batch() const { return {batch.samples.data(), batch.count}; }

  // Between trials the pendulum rests hanging down over the (re-homing) cart.
  void ShowResting() {
    if (batch.count == 0) return;
    displayed.x =
        core::FilterTick::Rest(core::State(options.initial_theta_rad, 0.0, 0.0, 0.0), Batch());
    displayed.trial_time_s = 0.0;
  }

  const std::vector<core::MetricSample>& RunTrial() {
    // Rest: re-home for at least rest_s and until the arm is back.
    const auto periods = [this](double seconds) {
      return static_cast<std::int64_t>(std::ceil(seconds / options.filter_period_s - 1e-9));
    };
    const std::int64_t rest_periods = periods(options.rest_s);
    const std::int64_t max_rest_periods = rest_periods + periods(60.0);
    for (std::int64_t k = 0;; ++k) {
      Exchange(FilterMode::kRehome);
      ShowResting();
      const bool home = batch.count > 0 && batch.samples[batch.count - 1].rehome_done;
      if (k + 1 >= rest_periods && home) break;
      if (k >= max_rest_periods) {
        throw std::runtime_error("unassisted trials: re-homing did not finish within 60 s");
      }
    }
    for (std::int64_t k = 0; k < periods(options.countdown_s); ++k) {
      Exchange(FilterMode::kIdle);
      ShowResting();
    }
    // The trial, from rest hanging down over the cart where it is, through the same filter
    // tick as a session's, without a controller or criterion.
    ++trial_id;
    tick.BeginTrial(control ? &*control : nullptr, displayed.x);
    next_action = core::FilterAction::kAccept;
    next_u_applied = 0.0;
    displayed.x = tick.state();
    samples.clear();
    decisions.clear();
    const std::int64_t trial_periods = periods(options.trial_s);
    for (std::int64_t k = 0; k < trial_periods; ++k) {
      Exchange(FilterMode::kTrial, k);
      const core::PeriodResult* result = tick.Step(Batch());
      if (result == nullptr) {
        throw std::runtime_error("unassisted trials: the device ran no tick in a trial period");
      }
      samples.push_back(core::ToMetricSample(*result));
      decisions.push_back(result->decision);
      next_action = result->decision.action;
      next_u_applied = result->decision.u_applied;
      displayed.x = result->x;
      displayed.trial_time_s = result->t_s;
    }
    return samples;
  }

  UnassistedTrialsOptions options;
  DeviceConfig config;
  SimulatedClock device_clock;
  SimulatedClock wall_clock;  // never advances: no wall-clock lease in a harness
  SimulatedArm arm;
  DeviceLoop loop;
  std::uint64_t control_id = 0;
  std::uint64_t seq = 0;
  std::uint64_t trial_id = 0;
  std::int64_t period = 0;
  DeviceSampleBatch batch;
  core::TaskState displayed;
  core::FilterTick tick;
  std::optional<core::SharedControl> control;
  core::FilterAction next_action = core::FilterAction::kAccept;
  double next_u_applied = 0.0;
  std::vector<core::MetricSample> samples;
  std::vector<core::Decision> decisions;
};

UnassistedTrials::UnassistedTrials(const UnassistedTrialsOptions& options,
                                   std::unique_ptr<Participant> participant)
    : impl_(std::make_unique<Impl>(options, std::move(participant))) {}

UnassistedTrials::~UnassistedTrials() = default;

const std::vector<core::MetricSample>& UnassistedTrials::RunTrial() {
  return impl_->RunTrial();
}

const std::vector<core::Decision>& UnassistedTrials::decisions() const {
  return impl_->decisions;
}

}  // namespace hsc::device
