#pragma once

// `hsc session run` and `hsc session resume`: the participant's next due session at the robot,
// with the participant display and the operator console, every trial stored as it runs.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>

#include "hsc/storage/database.hpp"

namespace hsc::app {

class SessionView;

struct SessionRunOptions {
  std::string db_path;
  std::string code;
  std::string study;
  std::string device = "dds";  ///< dds | inprocess
  bool spawn_device = false;   ///< dds: start and stop a local nact3d-device
  int domain = 0;
  std::string profile;              ///< DDS XML profile; empty: the loopback-only default
  std::string participant_profile;  ///< participant profile in it; empty: the file's default
  std::string site;  ///< the station's site folder (DDS Security, the site's domain); or empty
  std::string participant_model;  ///< synthetic:skill=S,seed=N | replay:FILE (simulated devices)
  /// Who is at the handle: "robot" (the NACT-3D, or --participant-model on a simulated arm), or
  /// a person through "mouse[:spring=K,damping=C]" / "gamepad[:force=F,deadzone=Z]" on the
  /// simulated arm (device/human_input.hpp; needs --display window).
  std::string arm = "robot";
  std::string display = "window";  ///< window | offscreen | none (with `view`: stored as given)
  /// The operator station's window (session_display.hpp): the screens go there and the
  /// operator's intents and notes come from it instead of a console window's keys.
  SessionView* view = nullptr;
  std::string participant_window;  ///< window: "X,Y" of the participant window; empty: default
  std::string clock = "realtime";  ///< realtime | lockstep
  double lockstep_speed = 0.0;     ///< lockstep: at most this many times real time; 0: unpaced
  std::string operator_name = "operator";
  std::string station;
  bool force = false;  ///< run a session outside its window (needs force_reason; audited)
  std::string force_reason;
  bool confirm_enable = false;  ///< re-enable a restarted device without the console key
  bool auto_start = false;      ///< start and continue without the operator's keys (scripts)
  std::string frames_dir;       ///< offscreen: where the screen PNGs go
  bool device_samples = false;  ///< store the 1 kHz device samples
  int liveliness_lease_ms = 100;
  // The set-up walk-through's values (validated here, then by the device).
  double arm_mass_kg = 2.0;  ///< the participant's arm + end effector in the admittance model
  double inertia_kg = 3.0;   ///< the operator-set virtual inertia
  std::string shoulder;      ///< "X,Y,Z" m in the arm frame; empty: 0,-0.3,0
  std::string limits;        ///< "LEFT,RIGHT" m on the cart axis; empty: -0.5,0.5
  bool resume = false;       ///< continue an interrupted session at its next trial
  bool progress = true;      ///< a line per trial started and per fault on the output
  /// Set (e.g. by SIGINT) to end the session early; the runner then stops the trial cleanly.
  const std::atomic<bool>* interrupted = nullptr;
  /// Simulated studies: the date and time the session is taken to start at (the schedule
  /// window is checked against its date, and the session row carries it) instead of the wall
  /// clock's. Trial rows keep the wall-clock times at which they were written.
  std::optional<storage::UtcTime> now;
  /// inprocess: the simulated arm's sensor-noise seed.
  std::uint64_t arm_seed = 1;
  /// Storage tuning: filter samples per committed chunk (0: the writer's default, about 1 s).
  std::size_t chunk_filter_samples = 0;
  /// Held around every use of the station database, when several sessions share it.
  std::mutex* db_mutex = nullptr;
  bool summary = true;  ///< The per-set summary table at the end.
  /// When set, the session's plan position as it runs (display none only).
  std::atomic<int>* plan_index = nullptr;
};

/// What a session did (RunSessionOn).
/// Exit statuses of a session (0: complete; 1: an error, nothing run).
inline constexpr int kExitEndedEarly = 3;  ///< ended early; it stays due (`session resume`)
/// Trials ran that are not in the database (a full disk): it stays due once space is back.
inline constexpr int kExitNotStored = 4;

struct SessionRunOutcome {
  int exit_code = 0;  ///< 0 complete, kExitEndedEarly, kExitNotStored.
  int trials_completed = 0;
  int trials_aborted = 0;
};

/// Opens the station database and runs the participant's next due session.
/// @returns 0 when the session completed (every trial stored), kExitEndedEarly when it ended
/// early, kExitNotStored when trials ran that could not be stored; in both it stays due.
int RunSession(const SessionRunOptions& options, std::ostream& out);

/// The same on an open station database (`options.db_path` is not used): the code path of
/// `hsc session run`, shared by `hsc simulate`.
SessionRunOutcome RunSessionOn(storage::Database& db, const SessionRunOptions& options,
                               std::ostream& out);

}  // namespace hsc::app
