#pragma once

// `hsc session run` and `hsc session resume`: the participant's next due session at the robot,
// with the participant display and the operator console, every trial stored as it runs.

#include <atomic>
#include <ostream>
#include <string>

namespace hsc::app {

struct SessionRunOptions {
  std::string db_path;
  std::string code;
  std::string study;
  std::string device = "dds";  ///< dds | inprocess
  bool spawn_device = false;   ///< dds: start and stop a local nact3d-device
  int domain = 0;
  std::string profile;              ///< DDS XML profile; empty: the loopback-only default
  std::string participant_profile;  ///< participant profile in it; empty: the file's default
  std::string participant_model;    ///< synthetic:skill=S,seed=N | replay:FILE (simulated devices)
  std::string display = "window";   ///< window | offscreen | none
  std::string clock = "realtime";   ///< realtime | lockstep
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
};

/// @returns 0 when the session completed, 3 when it ended early (it stays due).
int RunSession(const SessionRunOptions& options, std::ostream& out);

}  // namespace hsc::app
