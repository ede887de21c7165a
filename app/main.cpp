// hsc: the operator application of HSC Trainer. Every sub-command has --help; exit code 0 on
// success, 1 with a message naming what was wrong, 3 when a session ended early, 4 when trials
// ran that could not be stored (a full disk).

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <iostream>
#include <map>
#include <sstream>

#include "hsc/app/cli/check_timing_command.hpp"
#include "hsc/app/cli/demo_command.hpp"
#include "hsc/app/cli/report_command.hpp"
#include "hsc/app/cli/science_report.hpp"
#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/simulate_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"

namespace {

std::atomic<bool> g_interrupted{false};

void OnSignal(int /*signal*/) {
  g_interrupted.store(true);
}

void InstallSignalHandlers() {
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::vector<int> ParseBlockSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const int value = std::stoi(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      sizes.push_back(value);
    } catch (const std::exception&) {
      throw hsc::app::CommandError("--block-sizes '" + text +
                                   "': expected whole numbers separated by commas, e.g. 2,4,6");
    }
  }
  return sizes;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hsc::app;
  CLI::App app{"HSC Trainer: robot-mediated motor training with hybrid shared control"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hsc-trainer 0.1.0");
  int code = 0;

  std::string db;
  std::string study;
  std::string participant;
  std::string operator_name = "operator";

  auto* init = app.add_subcommand("init", "create (or check) a station database");
  init->add_option("--db", db, "database file")->required();

  auto* allocation = app.add_subcommand("allocation", "the statistician's allocation table");
  allocation->require_subcommand(1);
  AllocationOptions alloc;
  std::string block_sizes = "2,4,6";
  auto* generate =
      allocation->add_subcommand("generate", "stratified permuted blocks with random block sizes");
  generate->add_option("--protocol", alloc.protocol_path, "protocol JSON file")->required();
  generate->add_option("--seed", alloc.seed, "random seed (stays with the statistician)")
      ->required();
  generate->add_option("--size", alloc.size, "rows per stratum (whole blocks)")->required();
  generate->add_option("--block-sizes", block_sizes,
                       "block sizes, multiples of the ratio sum (default 2,4,6)");
  generate->add_option("--out", alloc.out_path, "CSV file to write")->required();

  auto* study_cmd = app.add_subcommand("study", "studies");
  study_cmd->require_subcommand(1);
  StudyCreateOptions create;
  auto* study_create = study_cmd->add_subcommand("create", "a study from a protocol and a table");
  study_create->add_option("--db", create.db_path, "station database")->required();
  study_create->add_option("--protocol", create.protocol_path, "protocol JSON file")->required();
  study_create->add_option("--allocation", create.allocation_path, "allocation table CSV")
      ->required();
  study_create->add_option("--code", create.code, "study code (default: the protocol id)");
  study_create->add_option("--operator", create.operator_name, "who creates it");

  EnrollOptions enroll;
  std::vector<std::string> strata;
  std::string upper_limb = "no";
  std::string cognitive = "no";
  auto* enroll_cmd =
      app.add_subcommand("enroll", "eligibility, consent and the allocation of one participant");
  enroll_cmd->add_option("--db", enroll.db_path, "station database")->required();
  enroll_cmd->add_option("--study", enroll.study, "study code (default: the only study)");
  enroll_cmd->add_option("--code", enroll.code, "pseudonymous participant code")->required();
  enroll_cmd->add_option("--sex", enroll.sex, "F, M or X")->required();
  enroll_cmd->add_option("--age", enroll.age, "age in years (stored as a band)")->required();
  enroll_cmd->add_option("--handedness", enroll.handedness, "dominant hand: right or left")
      ->required();
  enroll_cmd->add_option("--consent-version", enroll.consent_version, "consent form version")
      ->required();
  enroll_cmd->add_option("--consent-date", enroll.consent_date, "YYYY-MM-DD (default today)");
  enroll_cmd->add_option("--upper-limb-impairment", upper_limb, "yes or no (default no)")
      ->check(CLI::IsMember({"yes", "no"}));
  enroll_cmd->add_option("--cognitive-impairment", cognitive, "yes or no (default no)")
      ->check(CLI::IsMember({"yes", "no"}));
  enroll_cmd->add_option("--stratum", strata, "stratification level, factor=level (repeat)");
  enroll_cmd->add_option("--operator", enroll.operator_name, "who enrols");
  enroll_cmd->add_option("--synthetic-skill", enroll.synthetic_skill,
                         "simulated participants only: their skill in [0, 1]");

  std::string reason;
  auto* withdraw = app.add_subcommand("withdraw", "record a participant's withdrawal");
  withdraw->add_option("--db", db, "station database")->required();
  withdraw->add_option("--study", study, "study code");
  withdraw->add_option("--code", participant, "participant code")->required();
  withdraw->add_option("--reason", reason, "why")->required();
  withdraw->add_option("--operator", operator_name, "who records it");

  std::string date;
  auto* schedule = app.add_subcommand("schedule", "who is due, for which session, when");
  schedule->add_option("--db", db, "station database")->required();
  schedule->add_option("--date", date, "YYYY-MM-DD (default today)");

  std::string note_text;
  auto* note = app.add_subcommand("note", "add a note to a participant's current session");
  note->add_option("--db", db, "station database")->required();
  note->add_option("--study", study, "study code");
  note->add_option("--code", participant, "participant code")->required();
  note->add_option("text", note_text, "the note")->required();
  note->add_option("--operator", operator_name, "who writes it");

  SessionRunOptions session;
  auto* session_cmd = app.add_subcommand("session", "run a participant's session at the robot");
  session_cmd->require_subcommand(1);
  for (const char* name : {"run", "resume"}) {
    auto* sub = session_cmd->add_subcommand(
        name, std::string(name) == "run" ? "the participant's next due session"
                                         : "continue an interrupted session at its next trial");
    sub->add_option("--db", session.db_path, "station database")->required();
    sub->add_option("--code", session.code, "participant code")->required();
    sub->add_option("--study", session.study, "study code");
    sub->add_option("--device", session.device, "dds (the robot PC's nact3d-device) or inprocess")
        ->check(CLI::IsMember({"dds", "inprocess"}));
    sub->add_flag("--spawn-device", session.spawn_device, "start and stop a local nact3d-device");
    sub->add_option("--domain", session.domain, "DDS domain id")->check(CLI::Range(0, 232));
    sub->add_option("--profile", session.profile, "DDS XML profile (default: loopback only)");
    sub->add_option("--participant-profile", session.participant_profile,
                    "participant profile in --profile (default: the file's default)");
    sub->add_option("--participant-model", session.participant_model,
                    "simulated device: synthetic:skill=S,seed=N or replay:FILE (an exported "
                    "trial's _device.csv, replayed from each trial's start)");
    sub->add_option("--display", session.display, "window, offscreen or none")
        ->check(CLI::IsMember({"window", "offscreen", "none"}));
    sub->add_option("--participant-window", session.participant_window,
                    "window: X,Y of the participant window on the desktop (its monitor)");
    sub->add_option("--clock", session.clock, "realtime or lockstep")
        ->check(CLI::IsMember({"realtime", "lockstep"}));
    sub->add_option("--operator", session.operator_name, "who runs it");
    sub->add_option("--station", session.station, "station name (default: host name)");
    sub->add_flag("--force", session.force, "run outside the session's window (audited)");
    sub->add_option("--reason", session.force_reason, "why --force");
    sub->add_flag("--confirm-enable", session.confirm_enable,
                  "re-enable a restarted device without the console key");
    sub->add_flag("--auto-start", session.auto_start,
                  "start and continue without operator keys (scripted sessions)");
    sub->add_option("--frames", session.frames_dir, "offscreen: folder for the screen PNGs");
    sub->add_flag("--device-samples", session.device_samples, "store the 1 kHz device samples");
    sub->add_option("--liveliness-lease-ms", session.liveliness_lease_ms,
                    "DDS liveliness lease, 10..60000 ms (must match the device's)")
        ->check(CLI::Range(10, 60000));
    sub->add_option("--arm-mass-kg", session.arm_mass_kg,
                    "set-up: the participant's arm + end effector in the admittance model (kg)")
        ->capture_default_str();
    sub->add_option("--inertia-kg", session.inertia_kg,
                    "set-up: the virtual inertia added on the cart axis (kg)")
        ->capture_default_str();
    sub->add_option("--shoulder", session.shoulder,
                    "set-up: shoulder centre X,Y,Z (m, arm frame; default 0,-0.3,0)");
    sub->add_option("--limits", session.limits,
                    "set-up: the investigators' workspace limits LEFT,RIGHT (m; default -0.5,0.5)");
    sub->callback([&session, name] { session.resume = std::string(name) == "resume"; });
  }

  std::string out_dir;
  bool device_samples = false;
  auto* export_cmd = app.add_subcommand("export", "CSV files for analysis");
  export_cmd->add_option("--db", db, "station database")->required();
  export_cmd->add_option("--study", study, "study code (default: every study)");
  export_cmd->add_option("--out", out_dir, "an empty or new folder")->required();
  export_cmd->add_flag("--device-samples", device_samples, "also the 1 kHz device samples");
  export_cmd->add_option("--operator", operator_name, "who exports");

  auto* report = app.add_subcommand(
      "report", "session report figures (PNG), or with --science the science report");
  report->add_option("--db", db, "station database")->required();
  report->add_option("--study", study, "study code");
  report->add_option("--out", out_dir, "folder for the figures")->required();
  report->add_option("--code", participant, "only this participant");
  bool science = false;
  hsc::app::science::ScienceOptions science_options;
  bool skip_criteria = false;
  report->add_flag("--science", science,
                   "the paper's comparisons and the criteria on identical inputs (Markdown on "
                   "stdout, science-report.md and .json in --out) instead of the figures");
  report->add_flag("--skip-criteria", skip_criteria,
                   "--science without the offline re-evaluation of every trial (slow)");
  report->add_option("--jobs", science_options.jobs, "--science: re-evaluation threads")
      ->check(CLI::Range(1, 64));

  std::string protocol_path;
  auto* task_demo =
      app.add_subcommand("task-demo", "the demonstration video shown before the first session");
  task_demo->add_option("--out", out_dir, "folder for the video and CSV")->required();
  task_demo->add_option("--protocol", protocol_path, "protocol (default: the demo protocol)");

  DemoOptions demo;
  std::string demo_out = "out/demo";
  auto* demo_cmd = app.add_subcommand("demo", "the whole day end to end (what make demo runs)");
  demo_cmd->add_option("--out", demo_out, "output folder (made fresh)");
  demo_cmd->add_option("--domain", demo.domain, "DDS domain id")->check(CLI::Range(0, 232));

  CheckTimingOptions timing;
  auto* check_timing = app.add_subcommand(
      "check-timing",
      "the station's timing self-test against the budgets of docs/ARCHITECTURE.md (exit 1: over)");
  check_timing->add_option("--json", timing.json_path, "also write the figures to this JSON file");
  check_timing->add_option("--budget", timing.budgets,
                           "NAME=VALUE: another limit for a figure (repeat)");
  check_timing->add_option("--decisions", timing.decisions,
                           "filter decisions per criterion (default 10000)");
  check_timing->add_option("--loop-seconds", timing.loop_seconds,
                           "seconds of the device loop and of the bare loop, each (default 10)");
  check_timing->add_option("--dds-steps", timing.dds_steps,
                           "lockstep steps and bare round trips, each (default 10000)");
  check_timing->add_option("--frames", timing.frames, "participant frames drawn (default 600)");
  check_timing->add_option("--chunks", timing.chunks, "1-s chunks committed (default 60)");
  check_timing->add_option("--trial-closes", timing.trial_closes, "trials closed (default 30)");
  check_timing->add_option("--domain", timing.domain,
                           "DDS domain of the device (default 40); the bare echo uses the next");
  check_timing->add_option("--profile", timing.profile, "DDS XML profile (default: loopback only)");

  int echo_domain = 0;
  int echo_samples = 17;
  std::string echo_profile;
  auto* dds_echo = app.add_subcommand("dds-echo", "the echo side of check-timing's ping-pong");
  dds_echo->group("");  // not listed: check-timing starts it
  dds_echo->add_option("--domain", echo_domain, "DDS domain id")->check(CLI::Range(0, 232));
  dds_echo->add_option("--samples", echo_samples, "samples per reply")->check(CLI::Range(1, 64));
  dds_echo->add_option("--profile", echo_profile, "DDS XML profile (default: loopback only)");
  SimulateOptions simulate;
  std::string simulate_progress = "auto";
  auto* simulate_cmd = app.add_subcommand(
      "simulate", "a whole study with synthetic participants, in-process and in lockstep");
  simulate_cmd->add_option("--protocol", simulate.protocol_path, "protocol JSON file")->required();
  simulate_cmd->add_option("--db", simulate.db_path, "station database (created if new)")
      ->required();
  simulate_cmd->add_option("--seed", simulate.seed, "seed of the whole simulation (default 1)");
  simulate_cmd->add_option("--participants", simulate.participants,
                           "participants to enrol (default: the protocol's planned sample size)");
  simulate_cmd->add_option("--jobs", simulate.jobs,
                           "participants simulated in parallel (default 2)");
  simulate_cmd->add_option("--start-date", simulate.start_date,
                           "YYYY-MM-DD the simulated study starts (default today)");
  simulate_cmd->add_flag("--device-samples", simulate.device_samples,
                         "also store the 1 kHz device samples (slow, large)");
  simulate_cmd->add_option("--progress", simulate_progress, "auto, bar, lines or none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line exits 1 like every other error
    // (CLI11's own codes, 104, 105 …, are not ours).
    return app.exit(e) == 0 ? 0 : 1;
  }

  try {
    InstallSignalHandlers();
    std::ostream& out = std::cout;
    if (init->parsed()) {
      code = RunInit(db, out);
    } else if (generate->parsed()) {
      alloc.block_sizes = ParseBlockSizes(block_sizes);
      code = RunAllocationGenerate(alloc, out);
    } else if (study_create->parsed()) {
      code = RunStudyCreate(create, out);
    } else if (enroll_cmd->parsed()) {
      enroll.upper_limb_impairment = upper_limb == "yes";
      enroll.cognitive_impairment = cognitive == "yes";
      for (const std::string& s : strata) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == s.size()) {
          throw CommandError("--stratum '" + s + "': expected factor=level");
        }
        enroll.strata[s.substr(0, eq)] = s.substr(eq + 1);
      }
      code = RunEnroll(enroll, out);
    } else if (withdraw->parsed()) {
      code = RunWithdraw(db, study, participant, reason, operator_name, out);
    } else if (schedule->parsed()) {
      code = RunSchedule(db, date, out);
    } else if (note->parsed()) {
      code = RunNote(db, study, participant, note_text, operator_name, out);
    } else if (session_cmd->parsed()) {
      session.interrupted = &g_interrupted;
      code = RunSession(session, out);
    } else if (export_cmd->parsed()) {
      code = RunExport(db, study, out_dir, device_samples, operator_name, out);
    } else if (report->parsed() && science) {
      if (!participant.empty())
        throw CommandError("--science reports the whole study; drop --code");
      science_options.db_path = db;
      science_options.study = study;
      science_options.out_dir = out_dir;
      science_options.criteria = !skip_criteria;
      science_options.progress = &std::cerr;
      code = hsc::app::science::RunScienceReport(science_options, out);
    } else if (report->parsed()) {
      code = RunReport(db, study, participant, out_dir, out);
    } else if (task_demo->parsed()) {
      code = RunTaskDemo(protocol_path.empty() ? (AssetsDir() / "protocols" / "demo.json").string()
                                               : protocol_path,
                         out_dir, out);
    } else if (check_timing->parsed()) {
      timing.interrupted = &g_interrupted;
      code = RunCheckTiming(timing, out);
    } else if (dds_echo->parsed()) {
      code = RunDdsEcho(echo_domain, echo_profile, echo_samples, &g_interrupted);
    } else if (simulate_cmd->parsed()) {
      simulate.progress = simulate_progress == "bar"     ? SimulateOptions::Progress::kBar
                          : simulate_progress == "lines" ? SimulateOptions::Progress::kLines
                          : simulate_progress == "none"  ? SimulateOptions::Progress::kNone
                                                         : SimulateOptions::Progress::kAuto;
      simulate.interrupted = &g_interrupted;
      code = RunSimulate(simulate, out);
    } else if (demo_cmd->parsed()) {
      demo.out_dir = demo_out;
      demo.interrupted = &g_interrupted;
      code = RunDemo(demo, out);
    }
  } catch (const std::exception& e) {
    std::cerr << "hsc: error: " << e.what() << "\n";
    return 1;
  }
  return code;
}
