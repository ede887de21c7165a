#include "hsc/app/cli/demo_command.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <thread>

#include "hsc/app/cli/device_process.hpp"
#include "hsc/app/cli/report_command.hpp"
#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/device/device_command_line.hpp"
#include "hsc/storage/database.hpp"

namespace hsc::app {

std::filesystem::path AssetsDir() {
  if (const char* env = std::getenv("HSC_ASSETS_DIR"); env != nullptr && *env != '\0') return env;
  return HSC_ASSETS_DIR;
}

int RunDemo(const DemoOptions& options, std::ostream& out) {
  namespace fs = std::filesystem;
  const auto started = std::chrono::steady_clock::now();
  const fs::path out_dir = options.out_dir;
  const fs::path marker = out_dir / ".hsc-demo";
  if (fs::exists(out_dir) && !fs::is_empty(out_dir)) {
    if (!fs::exists(marker)) {
      throw CommandError("--out '" + out_dir.string() +
                         "' exists and is not an earlier demo folder; choose another");
    }
    fs::remove_all(out_dir);
  }
  fs::create_directories(out_dir);
  std::ofstream(marker) << "made by hsc demo\n";
  const fs::path protocol =
      options.protocol.empty() ? AssetsDir() / "protocols" / "demo.json" : options.protocol;
  const std::string db = (out_dir / "hsc.db").string();
  const std::string table = (out_dir / "allocation-table.csv").string();

  out << "== station database\n";
  RunInit(db, out);
  out << "== allocation table (the statistician's; blocks of two)\n";
  AllocationOptions allocation;
  allocation.protocol_path = protocol.string();
  allocation.seed = 20261214;
  allocation.size = 2;
  allocation.block_sizes = {2};
  allocation.out_path = table;
  RunAllocationGenerate(allocation, out);
  out << "== study\n";
  StudyCreateOptions study;
  study.db_path = db;
  study.protocol_path = protocol.string();
  study.allocation_path = table;
  study.operator_name = "demo";
  RunStudyCreate(study, out);
  out << "== enrolment of two synthetic participants\n";
  struct Person {
    const char* code;
    const char* sex;
    int age;
    double skill;
    int seed;
  };
  const Person people[] = {{"D01", "F", 27, 0.55, 101}, {"D02", "M", 34, 0.55, 202}};
  std::string consent_version;
  {
    storage::Database station = OpenStation(db, "hsc demo");
    consent_version = LoadStudy(station, "").protocol.consent_form_version;
  }
  for (const Person& p : people) {
    EnrollOptions enroll;
    enroll.db_path = db;
    enroll.code = p.code;
    enroll.sex = p.sex;
    enroll.age = p.age;
    enroll.handedness = "right";
    enroll.consent_version = consent_version;
    enroll.operator_name = "demo";
    enroll.synthetic_skill = p.skill;
    RunEnroll(enroll, out);
  }

  out << "== sessions over DDS (loopback only) with the real nact3d-device, lockstep\n";
  const int lease_ms = 1000;  // generous: the demo may share a busy machine
  const device::DeviceCommandLine line{.domain = options.domain,
                                       .mode = "lockstep",
                                       .participant = "none",
                                       .liveliness_lease_ms = lease_ms,
                                       .command_deadline_ms = lease_ms};
  DeviceProcess device(FindDeviceBinary(), device::DeviceArguments(line));
  out << "started nact3d-device (pid " << device.pid() << ", DDS domain " << options.domain
      << ")\n";
  int status = 0;
  for (const Person& p : people) {
    SessionRunOptions session;
    session.db_path = db;
    session.code = p.code;
    session.device = "dds";
    session.domain = options.domain;
    session.participant_model =
        "person:skill=" + std::to_string(p.skill) + ",seed=" + std::to_string(p.seed);
    session.display = "offscreen";
    session.clock = "lockstep";
    session.operator_name = "demo";
    session.station = "demo";
    session.auto_start = true;
    session.frames_dir = (out_dir / "frames" / p.code).string();
    session.liveliness_lease_ms = lease_ms;
    session.interrupted = options.interrupted;
    status = RunSession(session, out);
    if (status != 0 || (options.interrupted && options.interrupted->load())) break;
  }
  out << "nact3d-device stopped: " << device.Stop() << "\n";
  if (status != 0) {
    out << "the demo ended early; what ran is stored in " << db << "\n";
    return status;
  }

  out << "== export\n";
  RunExport(db, "", (out_dir / "export").string(), false, "demo", out);
  out << "== report figures\n";
  RunReport(db, "", "", out_dir / "report", out);
  out << "== videos\n";
  std::int64_t replay_trial = 0;
  fs::path replay_video;
  {
    storage::Database station = OpenStation(db, "hsc demo");
    const StudyContext context = LoadStudy(station, "");
    std::string replay_name;
    for (const storage::ParticipantRecord& p : station.ListParticipants(context.study.id)) {
      for (const storage::SessionRecord& s : station.ListSessions(p.id)) {
        for (const storage::TrialRecord& t : station.ListTrialsOfSession(s.id)) {
          if (replay_trial == 0 && t.assistance != "none" &&
              t.status == core::TrialStatus::kComplete) {
            replay_trial = t.id;
            replay_name = "replay-" + p.code + "-set" + std::to_string(t.set_number) + "-trial" +
                          std::to_string(t.trial_number) + ".avi";
          }
        }
      }
    }
    if (replay_trial != 0) replay_video = out_dir / "videos" / replay_name;
  }
  // The two videos are independent (one draws the stored trial, the other the controller alone)
  // and each is one thread's drawing and encoding, so they are written side by side.
  fs::create_directories(out_dir / "videos");
  int replay_frames = 0;
  std::exception_ptr replay_error;
  std::ostringstream task_demo_out;
  {
    std::jthread replay;
    if (replay_trial != 0) {
      replay = std::jthread([&] {
        try {
          replay_frames = WriteTrialReplay(db, replay_trial, replay_video);
        } catch (...) {
          replay_error = std::current_exception();
        }
      });
    }
    RunTaskDemo(protocol.string(), out_dir / "videos", task_demo_out);
  }
  if (replay_error) std::rethrow_exception(replay_error);
  if (replay_trial != 0) {
    out << "replay of an assisted trial: " << replay_video.string() << " (" << replay_frames
        << " frames)\n";
  }
  out << task_demo_out.str();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out << "== done in " << static_cast<int>(seconds) << " s. Everything is in " << out_dir.string()
      << ":\n"
      << "  hsc.db                  the station database (SQLite)\n"
      << "  allocation-table.csv    the statistician's table (its hash is in the study)\n"
      << "  export/                 trials.csv, participants.csv, sessions.csv, sub-*/ses-*/ "
         "sample CSVs, data_dictionary.json\n"
      << "  report/                 learning curves, PRA per trial, (theta, theta-dot) densities\n"
      << "  videos/                 replay of an assisted trial, the task demonstration\n"
      << "  frames/                 the participant and operator screens as shown\n";
  return 0;
}

}  // namespace hsc::app
