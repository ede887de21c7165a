#include "hsc/app/cli/session_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "hsc/app/cli/device_process.hpp"
#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/cli/set_outcomes.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/parameter_mapping.hpp"
#include "hsc/app/session/session_runner.hpp"
#include "hsc/app/session/storage_sink.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/dds/site_profile.hpp"
#include "hsc/device/device_command_line.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/protocols/schedule.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_writer.hpp"
#include "hsc/ui/window_sink.hpp"

namespace hsc::app {
namespace {

constexpr const char* kSoftwareVersion = HSC_SOFTWARE_VERSION;

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "station";
  return name;
}

// Where the session starts: set and trial numbers (1-based) and the attempt.
struct Cursor {
  int set_number = 1;
  int trial = 1;
  int attempt = 1;
  bool finished = false;
};

Cursor ResumeCursor(const protocols::ScheduledSession& session,
                    const std::vector<storage::TrialRecord>& trials) {
  for (const protocols::ScheduledSet& set : session.sets) {
    for (int t = 1; t <= set.trials; ++t) {
      int max_attempt = 0;
      bool complete = false;
      for (const storage::TrialRecord& r : trials) {
        if (r.set_number != set.number || r.trial_number != t) continue;
        max_attempt = std::max(max_attempt, r.attempt);
        complete = complete || r.status == core::TrialStatus::kComplete;
      }
      if (!complete) return {set.number, t, max_attempt + 1, false};
    }
  }
  return {1, 1, 1, true};
}

void PrintSummary(storage::Database& db, const std::vector<std::int64_t>& session_ids,
                  const std::string& code, std::ostream& out) {
  std::map<int, SetOutcomes> sets;
  for (std::int64_t id : session_ids) {
    for (const storage::TrialRecord& t : db.ListTrialsOfSession(id)) sets[t.set_number].Add(t);
  }
  char line[200];
  out << "  participant  set  assistance  trials  success rate  balance time (s)  PRA (%)\n";
  for (const auto& [number, s] : sets) {
    if (s.trials() == 0) continue;
    std::snprintf(line, sizeof line, "  %-11s  %3d  %-10s  %6d  %12.2f  %16.2f  %7s\n",
                  code.c_str(), number, s.assistance().c_str(), s.trials(), s.success_rate(),
                  s.balance_time_s(), s.PraText(0).c_str());
    out << line;
  }
  out << "  (PRA: percent of rejected actions of the applied criterion, or of the shadow "
         "criterion in unassisted sets)\n";
}

// The operator's set-up values from the options. @throws CommandError naming a bad value.
DeviceSetup DeviceSetupFrom(const SessionRunOptions& options) {
  DeviceSetup device_setup;
  try {
    device_setup.arm_mass_kg = options.arm_mass_kg;
    device_setup.inertia_kg = options.inertia_kg;
    if (!options.shoulder.empty()) device_setup.shoulder_m = ParseShoulder(options.shoulder);
    if (!options.limits.empty()) {
      const auto [left, right] = ParseLimits(options.limits);
      device_setup.limits.x_min_m = left;
      device_setup.limits.x_max_m = right;
    }
    ValidateDeviceSetup(device_setup);
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  device_setup.participant_spec = options.participant_model;
  if (const auto human = ParseArm(options.arm)) {
    device_setup.participant_spec = device::HumanInputSpec(*human);
  }
  return device_setup;
}

// Every option checked before the database is opened; returns the display mode.
DisplayMode CheckRunOptions(const SessionRunOptions& options) {
  // A view (the station's window) is given by the program, never by name on a command line.
  const DisplayMode display_mode =
      options.view != nullptr ? DisplayMode::kView : ParseDisplayMode(options.display);
  ParseWindowPosition(options.participant_window);
  if (options.device != "dds" && options.device != "inprocess") {
    throw CommandError("--device '" + options.device + "': expected dds or inprocess");
  }
  if (options.clock != "realtime" && options.clock != "lockstep") {
    throw CommandError("--clock '" + options.clock + "': expected realtime or lockstep");
  }
  if (!(options.lockstep_speed >= 0.0) ||
      (options.lockstep_speed > 0.0 && options.clock != "lockstep")) {
    throw CommandError("--lockstep-speed " + std::to_string(options.lockstep_speed) +
                       ": expected 0 (as fast as it runs) or a speed-up over real time with "
                       "--clock lockstep");
  }
  if (options.force && options.force_reason.empty()) {
    throw CommandError("--force needs --reason TEXT (a forced schedule override is audited)");
  }
  if (ParseArm(options.arm)) {
    if (!options.participant_model.empty()) {
      throw CommandError("--arm " + options.arm + " and --participant-model " +
                         options.participant_model +
                         ": both say who is at the handle; give one of them");
    }
    // The station's window (a view) has a participant window too.
    if (display_mode != DisplayMode::kWindow && display_mode != DisplayMode::kView) {
      throw CommandError("--arm " + options.arm + ": needs --display window (the participant " +
                         "sees the task in the participant window and moves the arm there)");
    }
  }
  DeviceSetupFrom(options);
  if (display_mode == DisplayMode::kWindow) {
    if (const auto problem = ui::XDisplayProblem()) {
      throw CommandError("--display window: " + *problem +
                         " (use --display offscreen on a machine without a screen)");
    }
  }
  return display_mode;
}

// The participant's next session: which one, the attempts at it already stored, where it
// resumes.
struct DueSession {
  StudyContext context;
  storage::ParticipantRecord participant;
  protocols::ParticipantSchedule schedule;
  int number = 1;
  std::vector<std::int64_t> earlier_sessions;  ///< interrupted attempts at this session
  std::optional<base::Date> first_date;        ///< of the first session
  Cursor cursor;
};

// @throws CommandError when the participant has withdrawn, has no session left, or the session
// needs `run` rather than `resume` (or the reverse).
DueSession FindDueSession(storage::Database& db, const SessionRunOptions& options) {
  DueSession due;
  std::tie(due.context, due.participant) = LoadParticipant(db, options.code, options.study);
  const storage::ParticipantRecord& participant = due.participant;
  if (participant.withdrawn_at) {
    throw CommandError("'" + participant.code + "' has withdrawn (" +
                       participant.withdrawal_reason + "): no further sessions run");
  }
  due.schedule = protocols::BuildSchedule(due.context.protocol, participant.group_code);
  const std::vector<int> done = db.CompletedSessionNumbers(participant.id);
  int& number = due.number;
  while (std::find(done.begin(), done.end(), number) != done.end()) ++number;
  if (number > static_cast<int>(due.schedule.sessions.size())) {
    throw CommandError("'" + participant.code + "' has completed every session of the protocol");
  }
  const protocols::ScheduledSession& scheduled =
      due.schedule.sessions[static_cast<std::size_t>(number - 1)];

  // Earlier attempts at this session (interrupted ones) and the first session's date.
  std::vector<storage::TrialRecord> earlier_trials;
  std::optional<base::Date>& first_date = due.first_date;
  for (const storage::SessionRecord& s : db.ListSessions(participant.id)) {
    if (s.session_number == 1 && (!first_date || DateOf(s.started_at) < *first_date)) {
      first_date = DateOf(s.started_at);
    }
    if (s.session_number != number) continue;
    due.earlier_sessions.push_back(s.id);
    for (const storage::TrialRecord& t : db.ListTrialsOfSession(s.id)) earlier_trials.push_back(t);
  }
  if (!due.earlier_sessions.empty() && !options.resume) {
    throw CommandError("session " + std::to_string(number) + " of '" + participant.code +
                       "' was interrupted; continue it with `hsc session resume`");
  }
  if (due.earlier_sessions.empty() && options.resume) {
    throw CommandError("'" + participant.code + "' has no interrupted session to resume (session " +
                       std::to_string(number) + " has not started; use `hsc session run`)");
  }
  due.cursor = ResumeCursor(scheduled, earlier_trials);
  return due;
}

// Every trial is stored: the program ended between the last trial and the session's end. The
// session is closed as complete; nothing runs again, no device is needed.
SessionRunOutcome CloseStoredSession(storage::Database& db, const SessionRunOptions& options,
                                     const DueSession& due, std::ostream& out) {
  const std::int64_t last = due.earlier_sessions.back();
  db.CompleteInterruptedSession(
      last, "every trial was stored before the interruption; closed by `hsc session resume`",
      {"operator:" + options.operator_name, "session complete"});
  out << "session " << due.number << " of '" << due.participant.code
      << "' complete: every trial was stored before the interruption; nothing was run again\n";
  if (options.summary) PrintSummary(db, due.earlier_sessions, due.participant.code, out);
  return SessionRunOutcome{};
}

// The session's window and whether today is in it.
struct WindowCheck {
  std::optional<protocols::DueWindow> window;
  bool in_window = false;
};

// @throws CommandError when today is outside the window and the run is not forced.
WindowCheck CheckWindow(const SessionRunOptions& options, const DueSession& due) {
  const int number = due.number;
  const storage::ParticipantRecord& participant = due.participant;
  const base::Date today = options.now ? DateOf(*options.now) : Today();
  const auto window = protocols::SessionWindow(due.schedule, number,
                                               DateOf(participant.enrolled_at), due.first_date);
  const bool in_window =
      window && today >= window->earliest && (!window->latest || today <= *window->latest);
  if (!in_window && !options.force) {
    std::string when = "its window is not known yet";
    if (window) {
      when = "its window is " + base::FormatDate(window->earliest) + " .. " +
             (window->latest ? base::FormatDate(*window->latest) : std::string("open"));
    }
    throw CommandError("session " + std::to_string(number) + " of '" + participant.code +
                       "' is not due today (" + base::FormatDate(today) + "): " + when +
                       "; run it anyway with --force --reason TEXT");
  }
  return {window, in_window};
}

RunnerOptions RunnerOptionsFrom(const SessionRunOptions& options) {
  RunnerOptions runner_options;
  runner_options.setup = DeviceSetupFrom(options);
  runner_options.scripted = options.auto_start;
  runner_options.confirm_enable = options.confirm_enable;
  runner_options.lockstep_speed = options.lockstep_speed;
  if (options.auto_start) runner_options.lost_device_give_up = std::chrono::milliseconds(20000);
  return runner_options;
}

// The device link, and the local nact3d-device when the session starts one (--spawn-device).
struct DeviceConnection {
  std::unique_ptr<DeviceProcess> spawned;
  std::unique_ptr<device::DeviceLink> link;
};

// nact3d-device's arguments for a session's own device (--spawn-device).
std::vector<std::string> SpawnedDeviceArgs(const SessionRunOptions& options) {
  const device::DeviceCommandLine line{.domain = options.domain,
                                       .mode = options.clock,
                                       .participant = "none",
                                       .profile = options.profile,
                                       .participant_profile = options.participant_profile,
                                       .liveliness_lease_ms = options.liveliness_lease_ms,
                                       .command_deadline_ms = options.liveliness_lease_ms};
  return device::DeviceArguments(line);
}

DeviceConnection ConnectDevice(const SessionRunOptions& options,
                               const protocols::Protocol& protocol, std::ostream& out) {
  DeviceConnection device;
  std::unique_ptr<DeviceProcess>& spawned = device.spawned;
  std::unique_ptr<device::DeviceLink>& link = device.link;
  if (options.device == "inprocess") {
    device::DeviceHostOptions host;
    host.config.clock_mode =
        options.clock == "lockstep" ? device::ClockMode::kLockstep : device::ClockMode::kRealTime;
    host.config.task = protocol.controller.model;
    host.config.k_cart = protocol.task.cart_per_arm;
    host.arm_seed = options.arm_seed;
    link = std::make_unique<device::InProcessDeviceLink>(host);
  } else {
    device::DdsDeviceLinkOptions dds;
    dds.domain_id = options.domain;
    if (!options.site.empty()) {
      const device::SiteProfile site = device::LoadSiteProfile(options.site);
      if (site.config.role != device::SiteRole::kStation) {
        throw CommandError("--site '" + options.site + "': a " +
                           device::ToString(site.config.role) +
                           "'s folder; a session runs with the station's");
      }
      dds.domain_id = site.config.domain_id;
      dds.profile = site.profile;
      out << "site '" << site.config.site << "': DDS Security as '" << site.config.host << "' on "
          << site.config.address << ", domain " << site.config.domain_id << "\n";
    } else if (!options.profile.empty()) {
      dds.profile = {options.profile, options.participant_profile};
    }
    dds.timing.liveliness_lease_s = options.liveliness_lease_ms / 1000.0;
    dds.timing.filter_command_deadline_s = options.liveliness_lease_ms / 1000.0;
    dds.lockstep = options.clock == "lockstep";
    if (options.spawn_device) {
      spawned = std::make_unique<DeviceProcess>(FindDeviceBinary(), SpawnedDeviceArgs(options));
      out << "started nact3d-device (pid " << spawned->pid() << ", DDS domain " << options.domain
          << ", " << options.clock << ")\n";
    }
    link = std::make_unique<device::DdsDeviceLink>(dds);
  }
  return device;
}

// The participant's mouse or gamepad (`--arm`), or null for the robot.
std::unique_ptr<ParticipantInput> OpenParticipantInput(const SessionRunOptions& options,
                                                       const protocols::Protocol& protocol) {
  const auto human = ParseArm(options.arm);
  if (!human) return nullptr;
  return std::make_unique<ParticipantInput>(*human, protocol.task.cart_per_arm);
}

// The session's row as it is started once the device acknowledged the set-up.
storage::SessionRecord SessionRow(const SessionRunOptions& options, const DueSession& due,
                                  const WindowCheck& check, const protocols::Protocol& protocol) {
  const std::optional<protocols::DueWindow>& window = check.window;
  storage::SessionRecord session;
  session.participant_id = due.participant.id;
  session.session_number = due.number;
  if (window) {
    session.window_start = std::chrono::time_point_cast<std::chrono::milliseconds>(
        std::chrono::sys_time<std::chrono::milliseconds>(window->earliest));
    if (window->latest) {
      session.window_end = std::chrono::time_point_cast<std::chrono::milliseconds>(
          std::chrono::sys_time<std::chrono::milliseconds>(*window->latest));
    }
  }
  session.operator_name = options.operator_name;
  session.station = options.station.empty() ? HostName() : options.station;
  session.software_version = kSoftwareVersion;
  session.setup.k_cart = protocol.task.cart_per_arm;
  return session;
}

// What the writer's thread reports (a trial row waiting for room, a refused row, lost data)
// reaches the operator through the runner's snapshot, by `problems`.
storage::TrialWriterOptions WriterOptionsFor(const SessionRunOptions& options, bool lockstep,
                                             StorageProblems& problems) {
  storage::TrialWriterOptions writer_options;
  if (lockstep) writer_options.filter_queue_capacity = 8192;
  if (options.chunk_filter_samples > 0) {
    writer_options.chunk_filter_samples = options.chunk_filter_samples;
    writer_options.filter_queue_capacity =
        std::max(writer_options.filter_queue_capacity, 2 * options.chunk_filter_samples);
  }
  writer_options.on_problem = [&problems](const std::string& message) {
    problems.Publish(message);
  };
  return writer_options;
}

// The session's row and its audit events, written from the runner's thread (the set-up) and
// the console's (notes), each under the database lock.
class SessionRecords {
 public:
  SessionRecords(storage::Database& db, std::mutex& db_mutex, const SessionRunOptions& options,
                 const DueSession& due, bool in_window, storage::SessionRecord session,
                 StorageTrialSink& sink)
      : db_(db),
        db_mutex_(db_mutex),
        options_(options),
        study_id_(due.context.study.id),
        participant_id_(due.participant.id),
        in_window_(in_window),
        session_(std::move(session)),
        sink_(sink) {}

  // The walk-through acknowledged: the session row, one event per step, and a forced
  // schedule override.
  void OnSetup(const SetupReport& report) {
    const std::unique_lock<std::mutex> setup_lock(db_mutex_);
    const SessionRunOptions& options = options_;
    storage::SessionRecord& session = session_;
    std::optional<storage::SessionRecord>& started_row = started_row_;
    const std::string who = "operator:" + options.operator_name;
    if (options.force && !in_window_) {
      storage::AuditEvent event;
      event.who = who;
      event.what = "forced schedule override";
      event.why = options.force_reason;
      event.study_id = study_id_;
      event.participant_id = participant_id_;
      db_.AppendEvent(event);
    }
    session.started_at = options.now ? *options.now : base::NowUtc();
    const DeviceSetup& acked = report.acknowledged;
    session.setup.arm_mass_kg = acked.arm_mass_kg;
    session.setup.shoulder_x_m = acked.shoulder_m[0];
    session.setup.shoulder_y_m = acked.shoulder_m[1];
    session.setup.shoulder_z_m = acked.shoulder_m[2];
    session.setup.limit_left_m = acked.limits.x_min_m;
    session.setup.limit_right_m = acked.limits.x_max_m;
    session.setup.extra_json =
        SetupJson(report, {{"display", options.display}, {"device", options.device}});
    started_row =
        db_.StartSession(session, {who, options.resume ? "session resumed" : "session start"});
    for (const SetupStepRecord& step : report.steps) {
      storage::AuditEvent event;
      event.who = step.scripted ? who + " (scripted: --auto-start)" : who;
      event.what = std::string("session setup: ") + SetupStepName(step.step);
      event.why = (step.scripted ? "run from options: " : "confirmed on the console: ") +
                  SetupStepPrompt(step.step, report.requested) + "; device reported " +
                  step.values_json;
      event.study_id = study_id_;
      event.participant_id = participant_id_;
      event.session_id = started_row->id;
      event.details_json = StepJson(step);
      db_.AppendEvent(event);
    }
    sink_.SetSession(started_row->id, acked);
    if (options.view != nullptr) options.view->SetupAcknowledged(report);
  }

  void OnSetupReapplied(const SetupReport& report, std::uint64_t previous_incarnation) {
    const std::unique_lock<std::mutex> setup_lock(db_mutex_);
    const SessionRunOptions& options = options_;
    storage::AuditEvent event;
    event.who = "operator:" + options.operator_name +
                (options.confirm_enable ? " (scripted: --confirm-enable)" : "");
    event.what = "session setup re-applied to a restarted device";
    event.why = "device incarnation " + std::to_string(previous_incarnation) + " was lost; " +
                std::to_string(report.incarnation_id) +
                " was disabled until re-enabling was confirmed; the session's setup was sent " +
                "again without a walk-through" +
                (report.sensor_zeroed ? " (force sensor zeroed again)" : "");
    event.study_id = study_id_;
    event.participant_id = participant_id_;
    if (started_row_) event.session_id = started_row_->id;
    event.details_json =
        SetupJson(report, {{"display", options.display}, {"device", options.device}});
    db_.AppendEvent(event);
    // The trials from here on record what the new incarnation acknowledged.
    if (started_row_) sink_.SetSession(started_row_->id, report.acknowledged);
    if (options.view != nullptr) options.view->SetupAcknowledged(report);
  }

  void OnNote(const std::string& text) {
    const std::unique_lock<std::mutex> note_lock(db_mutex_);
    storage::AuditEvent event;
    event.who = "operator:" + options_.operator_name;
    event.what = "note";
    event.why = text;
    event.participant_id = participant_id_;
    if (started_row_) event.session_id = started_row_->id;
    db_.AppendEvent(event);
  }

  /// Empty until the set-up was acknowledged.
  const std::optional<storage::SessionRecord>& started_row() const { return started_row_; }

 private:
  storage::Database& db_;
  std::mutex& db_mutex_;
  const SessionRunOptions& options_;
  std::int64_t study_id_;
  std::int64_t participant_id_;
  bool in_window_;
  storage::SessionRecord session_;
  std::optional<storage::SessionRecord> started_row_;
  StorageTrialSink& sink_;
};

DisplayLoopOptions DisplayOptionsFor(const SessionRunOptions& options,
                                     const protocols::Protocol& protocol, const DueSession& due,
                                     DisplayMode display_mode, std::ostream& out) {
  DisplayLoopOptions display;
  display.mode = display_mode;
  display.frames_dir = options.frames_dir.empty() ? std::filesystem::path("frames")
                                                  : std::filesystem::path(options.frames_dir);
  display.participant_window_at = ParseWindowPosition(options.participant_window);
  display.display.params = protocol.controller.model;
  display.display.track_half_length_m = protocol.task.track_half_length_m;
  display.display.trial_duration_s = protocol.timing.trial_duration_s;
  display.participant_code = due.participant.code;
  display.progress = options.progress ? &out : nullptr;
  display.session_number = due.number;
  display.plan_index = options.plan_index;
  display.view = options.view;
  return display;
}

// What the runner's thread and the display loop on this one ended with.
struct RunResult {
  std::optional<SessionResult> result;
  std::string runner_error;
  std::string display_error;
  DisplayLoopResult shown;
};

// The runner on its own thread, the display loop on this one, until both are done.
RunResult RunWithDisplay(SessionRunner& runner, const DisplayLoopOptions& display,
                         const SessionRunOptions& options) {
  RunResult run;
  std::atomic<bool> runner_done{false};
  std::thread loop([&] {
    try {
      run.result = runner.Run();
    } catch (const std::exception& e) {
      run.runner_error = e.what();
    }
    runner_done = true;
  });
  static const std::atomic<bool> never{false};
  try {
    run.shown = RunDisplayLoop(runner, display, runner_done,
                               options.interrupted ? *options.interrupted : never);
  } catch (const std::exception& e) {
    run.display_error = e.what();
    runner.Post(OperatorIntent::kQuit);
  }
  loop.join();
  return run;
}

// Trials the runner ended (complete or aborted) whose end is not in the database.
int TrialsNotStored(storage::Database& db, const RunResult& run,
                    const std::optional<storage::SessionRecord>& started_row) {
  const std::optional<SessionResult>& result = run.result;
  int trials_not_stored = 0;
  if (result && started_row) {
    int stored = 0;
    for (const storage::TrialRecord& t : db.ListTrialsOfSession(started_row->id)) {
      stored += t.status == core::TrialStatus::kComplete || t.status == core::TrialStatus::kAborted
                    ? 1
                    : 0;
    }
    trials_not_stored = std::max(0, result->trials_completed + result->trials_aborted - stored);
  }
  return trials_not_stored;
}

// Why the session ended as it did (empty when complete).
std::string EndReason(const RunResult& run, bool complete, int trials_not_stored,
                      const storage::TrialWriterStats& final_stats) {
  const std::optional<SessionResult>& result = run.result;
  std::string reason;
  if (!run.runner_error.empty()) reason = run.runner_error;
  if (!run.display_error.empty()) reason = run.display_error;
  if (reason.empty() && trials_not_stored > 0) {
    reason = std::to_string(trials_not_stored) + " trial(s) ran but are not in the database (" +
             (final_stats.last_error.empty() ? std::string("see the storage messages")
                                             : final_stats.last_error) +
             ")";
  }
  if (reason.empty() && !complete) {
    reason = result && !result->faults.empty() ? "ended early after: " + result->faults.back()
                                               : "ended early by the operator";
  }
  return reason;
}

// Ends the session's row; returns why it could not be written (a full disk), or "".
std::string EndSessionRow(storage::Database& db, const SessionRunOptions& options,
                          const std::optional<storage::SessionRecord>& started_row, bool complete,
                          const std::string& reason) {
  std::string end_not_written;
  if (started_row) {
    try {
      db.EndSession(
          started_row->id,
          complete ? storage::SessionStatus::kComplete : storage::SessionStatus::kIncomplete,
          reason, {"operator:" + options.operator_name, complete ? "session complete" : reason});
    } catch (const storage::DiskFullError& e) {
      // The row stays `running`; the next open marks it incomplete, and resume goes on.
      end_not_written = e.what();
    }
  }
  return end_not_written;
}

void PrintStorageWarnings(bool flushed, const storage::TrialWriterStats& final_stats,
                          std::ostream& out) {
  if (!flushed) {
    out << "warning: the writer could not commit every sample within 30 s: "
        << final_stats.last_error << "\n";
  }
  if (final_stats.recovery_files > 0) {
    out << "warning: " << final_stats.samples_to_recovery_file << " samples, "
        << final_stats.device_samples_to_recovery_file << " device samples and "
        << final_stats.outcomes_to_recovery_file << " trial ends are kept in "
        << final_stats.recovery_files
        << " recovery file(s) beside the database; the next hsc command that opens it imports "
           "them (free disk space first)\n";
  }
  if (final_stats.rows_refused > 0) {
    out << "warning: the database refused " << final_stats.rows_refused
        << " trial row(s); those trials are kept, row and all, in the recovery files above (the "
           "latest reason: "
        << final_stats.last_error << ")\n";
  }
  if (final_stats.samples_lost + final_stats.device_samples_lost + final_stats.outcomes_lost > 0) {
    out << "ERROR: data lost: " << final_stats.samples_lost << " samples, "
        << final_stats.device_samples_lost << " device samples, " << final_stats.outcomes_lost
        << " trial ends could be neither committed nor kept: " << final_stats.last_error << "\n";
  }
}

void PrintSessionEnd(const DueSession& due, const RunResult& run, bool complete,
                     int trials_not_stored, const std::string& end_not_written,
                     DisplayMode display_mode, const DisplayLoopOptions& display,
                     std::ostream& out) {
  const std::optional<SessionResult>& result = run.result;
  if (!end_not_written.empty()) {
    out << "ERROR: the session's end could not be written (" << end_not_written
        << "); the next hsc command that opens the database marks it interrupted, and `hsc "
           "session resume` goes on from the trials that are stored\n";
  }
  if (trials_not_stored > 0) {
    out << "ERROR: " << trials_not_stored
        << " trial(s) of this session ran but are not stored in the database; the session stays "
           "due: free disk space, then `hsc session resume` (it imports what the recovery files "
           "kept and runs the rest again)\n";
  }
  out << "session " << due.number << " of '" << due.participant.code << "' "
      << (complete ? "complete" : "ended early (it stays due: `hsc session resume`)") << ": "
      << result->trials_completed << " trials run to the end, " << result->trials_aborted
      << " aborted, " << result->missed_ticks << " missed ticks";
  if (result->decisions_timed > 0) {
    char figures[96];
    std::snprintf(figures, sizeof figures, "%.0f ms median, %.0f ms p99, %.0f ms max",
                  1e3 * result->decision_latency_p50_s, 1e3 * result->decision_latency_p99_s,
                  1e3 * result->decision_latency_max_s);
    out << ", decisions at the handle " << figures << " after the samples they judged";
  }
  if (display_mode == DisplayMode::kOffscreen) {
    out << ", " << run.shown.pngs_written << " screen PNGs in " << display.frames_dir.string();
  }
  out << "\n";
  for (const std::string& fault : result->faults) out << "  fault: " << fault << "\n";
}

void PrintSessionStart(const protocols::Protocol& protocol, const DueSession& due,
                       const SessionPlan& plan, std::ostream& out) {
  const Cursor& cursor = due.cursor;
  out << "session " << due.number << " of '" << due.participant.code << "' ("
      << (protocol.unblind_operator ? "group " + due.participant.group_code
                                    : std::string("blinded"))
      << "): " << plan.trials.size() - static_cast<std::size_t>(plan.first_index)
      << " trials to run, from set " << cursor.set_number << " trial " << cursor.trial
      << " attempt " << cursor.attempt << "\n";
}

SessionRunOutcome OutcomeOf(const RunResult& run, bool complete, int trials_not_stored,
                            const std::string& end_not_written) {
  SessionRunOutcome outcome;
  outcome.exit_code = trials_not_stored > 0 || !end_not_written.empty() ? kExitNotStored
                      : complete                                        ? 0
                                                                        : kExitEndedEarly;
  outcome.trials_completed = run.result->trials_completed;
  outcome.trials_aborted = run.result->trials_aborted;
  return outcome;
}

}  // namespace

int RunSession(const SessionRunOptions& options, std::ostream& out) {
  CheckRunOptions(options);
  storage::Database db = OpenStation(options.db_path, "hsc session run");
  return RunSessionOn(db, options, out).exit_code;
}

SessionRunOutcome RunSessionOn(storage::Database& db, const SessionRunOptions& options,
                               std::ostream& out) {
  // The database is used by this thread, the runner's (the session row after the set-up) and
  // the console's (notes), and by simulate's parallel sessions (options.db_mutex): one lock.
  std::mutex own_db_mutex;
  std::mutex& db_mutex = options.db_mutex != nullptr ? *options.db_mutex : own_db_mutex;
  const auto db_lock = [&db_mutex] { return std::unique_lock<std::mutex>(db_mutex); };
  const DisplayMode display_mode = CheckRunOptions(options);
  std::unique_lock<std::mutex> locked = db_lock();
  DueSession due = FindDueSession(db, options);
  if (due.cursor.finished) return CloseStoredSession(db, options, due, out);
  const WindowCheck window = CheckWindow(options, due);
  const protocols::Protocol& protocol = due.context.protocol;
  const Cursor& cursor = due.cursor;

  // The plan and the device setup.
  SessionPlan plan = BuildSessionPlan(protocol, due.schedule, due.number, cursor.set_number,
                                      cursor.trial, cursor.attempt);
  plan.participant_code = due.participant.code;
  RunnerOptions runner_options = RunnerOptionsFrom(options);
  DeviceConnection device = ConnectDevice(options, protocol, out);

  // The writer and the runner; the session row once the device acknowledged the set-up
  // walk-through (on the runner's thread, before the first trial): a refused or abandoned
  // set-up leaves the database as it was.
  const bool lockstep = options.clock == "lockstep";
  StorageProblems storage_problems;
  storage::TrialWriter writer(db, WriterOptionsFor(options, lockstep, storage_problems));
  // From here the runner's thread (the session row) and the console thread (notes) take the
  // lock in turn; simulate's parallel sessions share it (options.db_mutex).
  locked.unlock();
  StorageTrialSink sink(writer, 0, plan.timings, runner_options.setup,
                        "operator:" + options.operator_name, options.device_samples, lockstep,
                        &storage_problems);
  sink.PrepareParameters(plan.set_controls, plan.metrics);
  SessionRecords records(db, db_mutex, options, due, window.in_window,
                         SessionRow(options, due, window, protocol), sink);
  runner_options.on_setup = [&records](const SetupReport& report) { records.OnSetup(report); };
  runner_options.on_setup_reapplied = [&records](const SetupReport& report,
                                                 std::uint64_t previous_incarnation) {
    records.OnSetupReapplied(report, previous_incarnation);
  };
  PrintSessionStart(protocol, due, plan, out);

  SessionRunner runner(plan, *device.link, sink, runner_options);
  DisplayLoopOptions display = DisplayOptionsFor(options, protocol, due, display_mode, out);
  std::unique_ptr<ParticipantInput> input = OpenParticipantInput(options, protocol);
  display.input = input.get();
  if (input) out << "input device: " << input->DescribeInFull() << "\n";
  display.input_link = device.link.get();
  display.on_note = [&records](const std::string& text) { records.OnNote(text); };
  const RunResult run = RunWithDisplay(runner, display, options);
  const bool flushed = writer.Flush(std::chrono::milliseconds(30000));
  // What could still not be committed (a full disk) goes to recovery files beside the
  // database, which the next open imports.
  const storage::TrialWriterStats final_stats = writer.Stop();
  locked = db_lock();
  // Complete only when the runner ran every trial and every trial it ended is in the database
  // with its end (a trial kept in a recovery file, or lost to a full disk, is not: the session
  // then stays incomplete and resumable, and the exit status says so).
  const std::optional<storage::SessionRecord>& started_row = records.started_row();
  const bool ran_all = run.result && run.result->final_state == RunnerState::kDone;
  const int trials_not_stored = TrialsNotStored(db, run, started_row);
  const bool complete = ran_all && trials_not_stored == 0;
  const std::string reason = EndReason(run, complete, trials_not_stored, final_stats);
  const std::string end_not_written = EndSessionRow(db, options, started_row, complete, reason);
  if (device.spawned) out << "nact3d-device stopped: " << device.spawned->Stop() << "\n";
  if (!started_row && !run.runner_error.empty()) {
    throw CommandError("session not started (nothing stored): " + run.runner_error);
  }
  if (!run.runner_error.empty()) throw CommandError("session stopped: " + run.runner_error);
  if (!run.display_error.empty()) throw CommandError(run.display_error);
  PrintStorageWarnings(flushed, final_stats, out);
  if (started_row) due.earlier_sessions.push_back(started_row->id);
  PrintSessionEnd(due, run, complete, trials_not_stored, end_not_written, display_mode, display,
                  out);
  if (options.summary) PrintSummary(db, due.earlier_sessions, due.participant.code, out);
  return OutcomeOf(run, complete, trials_not_stored, end_not_written);
}

}  // namespace hsc::app
