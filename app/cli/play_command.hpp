#pragma once

// `hsc play`: a newcomer tries the task. One practice trial of a protocol (the demo's by
// default) with a person's mouse or gamepad on the simulated arm in this process, in a real
// window, exactly as a session's first trial runs (re-home, countdown, the trial), with nothing
// stored: no database is opened or written.

#include <atomic>
#include <ostream>
#include <string>

#include "hsc/app/session/session_plan.hpp"
#include "hsc/protocols/protocol.hpp"

namespace hsc::app {

struct PlayOptions {
  std::string protocol_path;       ///< Empty: assets/protocols/demo.json.
  std::string arm = "mouse";       ///< ParseArm: mouse or gamepad, with optional parameters.
  std::string participant_window;  ///< "X,Y" (ParseWindowPosition); empty: the default place.
  const std::atomic<bool>* interrupted = nullptr;
};

/// The practice trial's plan: the first trial of the first session as the protocol's first group
/// has it, with no criterion applied or shadowed (a practice trial is the person's own try).
SessionPlan PracticePlan(const protocols::Protocol& protocol);

/// Runs the practice trial; prints its outcome. Returns 0 when it ran to its end, 3 when it was
/// stopped early. @throws CommandError for a bad option, no display or no gamepad.
int RunPlay(const PlayOptions& options, std::ostream& out);

}  // namespace hsc::app
