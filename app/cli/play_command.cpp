#include "hsc/app/cli/play_command.hpp"

#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "hsc/app/cli/demo_command.hpp"
#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/parameter_mapping.hpp"
#include "hsc/app/session/session_runner.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/protocols/schedule.hpp"
#include "hsc/ui/window_sink.hpp"

namespace hsc::app {

namespace {

// Keeps nothing: the practice trial's outcome is computed for the newcomer and forgotten.
class PracticeSink final : public TrialSink {
 public:
  void BeginTrial(const TrialBegin&) override {}
  bool Push(const TickRecord&) override { return true; }
  void EndTrial(const TrialEnd& end) override {
    status = end.status;
    reason = end.reason;
    samples = end.samples;  // the metrics are computed off the filter thread, at the end
  }
  core::TrialStatus status = core::TrialStatus::kAborted;
  std::string reason = "not run";
  std::shared_ptr<TrialSamples> samples;
};

}  // namespace

SessionPlan PracticePlan(const protocols::Protocol& protocol) {
  const protocols::ParticipantSchedule schedule =
      protocols::BuildSchedule(protocol, protocol.groups.front().id);
  SessionPlan plan = BuildSessionPlan(protocol, schedule, 1);
  plan.trials.resize(1);
  plan.trials.front().assistance = "none";
  for (core::SharedControlParams& control : plan.set_controls) {
    control.criterion.kind = core::CriterionKind::kNone;
    control.shadow.kind = core::CriterionKind::kNone;
  }
  plan.participant_code = "practice";
  return plan;
}

int RunPlay(const PlayOptions& options, std::ostream& out) {
  const std::optional<device::HumanInputParams> human = ParseArm(options.arm);
  if (!human) throw CommandError("hsc play: --arm must be mouse or gamepad (a person plays)");
  if (const auto problem = ui::XDisplayProblem()) {
    throw CommandError("hsc play: " + *problem + " (it needs a screen: run it at the station)");
  }
  const std::string path = options.protocol_path.empty()
                               ? (AssetsDir() / "protocols" / "demo.json").string()
                               : options.protocol_path;
  const std::optional<ui::PixelPoint> window_at = ParseWindowPosition(options.participant_window);
  const protocols::Protocol protocol = protocols::LoadProtocolFile(path);
  const SessionPlan plan = PracticePlan(protocol);
  ParticipantInput input(*human, protocol.task.cart_per_arm);

  device::DeviceHostOptions host;
  host.config.task = protocol.controller.model;
  host.config.k_cart = protocol.task.cart_per_arm;
  host.participant_spec = device::HumanInputSpec(*human);
  device::InProcessDeviceLink link(host);
  PracticeSink sink;
  RunnerOptions runner_options;
  runner_options.scripted = true;
  runner_options.setup.participant_spec = host.participant_spec;
  SessionRunner runner(plan, link, sink, runner_options);

  DisplayLoopOptions display;
  display.mode = DisplayMode::kWindow;
  display.display.params = protocol.controller.model;
  display.display.track_half_length_m = protocol.task.track_half_length_m;
  display.display.trial_duration_s = protocol.timing.trial_duration_s;
  display.participant_code = "practice";
  display.participant_window_at = window_at;
  display.input = &input;
  display.input_link = &link;
  out << "practice trial (" << protocol.timing.trial_duration_s << " s, nothing stored) with "
      << input.DescribeInFull() << ": swing the pendulum up and balance it\n"
      << std::flush;

  std::atomic<bool> runner_done{false};
  std::optional<SessionResult> result;
  std::string runner_error;
  std::thread loop([&] {
    try {
      result = runner.Run();
    } catch (const std::exception& e) {
      runner_error = e.what();
    }
    runner_done = true;
  });
  static const std::atomic<bool> kNever{false};
  std::string display_error;
  try {
    RunDisplayLoop(runner, display, runner_done,
                   options.interrupted != nullptr ? *options.interrupted : kNever);
  } catch (const std::exception& e) {
    display_error = e.what();
    runner.Post(OperatorIntent::kQuit);
  }
  loop.join();
  if (!runner_error.empty()) throw CommandError("hsc play: " + runner_error);
  if (!display_error.empty()) throw CommandError("hsc play: " + display_error);
  if (sink.status != core::TrialStatus::kComplete) {
    out << "practice trial stopped: " << sink.reason << "\n";
    return 3;
  }
  const std::optional<core::TrialMetrics> metrics =
      sink.samples ? sink.samples->ComputeMetrics() : std::nullopt;
  char line[160];
  if (metrics) {
    std::snprintf(line, sizeof line,
                  "practice trial done: %s, balanced for %.1f s (nothing stored)",
                  metrics->success ? "you reached the top" : "not up yet", metrics->balance_time_s);
  } else {
    std::snprintf(line, sizeof line, "practice trial done (nothing stored)");
  }
  out << line << "\n";
  return 0;
}

}  // namespace hsc::app
