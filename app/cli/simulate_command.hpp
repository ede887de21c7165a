#pragma once

// `hsc simulate`: a whole study with synthetic participants, on this machine, faster than real
// time. Initialises the station database if it is new, generates the allocation table from the
// seed, creates the study, enrols the participants (each with a synthetic skill drawn from the
// default population, stored with them) and runs every session and trial through the real
// session runner and an in-process device in lockstep (no display, started without an
// operator). Sessions are dated by their schedule windows from a simulated start date.
//
// Deterministic for a seed: participant i's skill and randomness derive from (seed, i) only,
// so the stored trial outcomes and samples are the same whatever --jobs and run; row ids and
// wall-clock timestamps are not.

#include <atomic>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace hsc::app {

struct SimulateOptions {
  std::string protocol_path;
  std::string db_path;
  std::uint64_t seed = 1;
  int participants = 0;         ///< 0: the protocol's planned sample size (sum of group targets).
  int jobs = 2;                 ///< Participants simulated in parallel.
  std::string start_date;       ///< YYYY-MM-DD the study starts (enrolment); empty: today.
  bool device_samples = false;  ///< Also store the 1 kHz device samples (slow, large).
  /// The participant model: person (default), person-no-intent, synthetic (the model of
  /// studies simulated before person existed), none, or replay:FILE.
  std::string participant_model = "person";
  std::optional<double> skill_mean;  ///< Overrides the protocol's cohort (CohortFor).
  std::optional<double> skill_sd;
  /// A progress bar with an ETA (a terminal) or plain progress lines (otherwise).
  enum class Progress { kAuto, kBar, kLines, kNone } progress = Progress::kAuto;
  const std::atomic<bool>* interrupted = nullptr;
};

/// @returns 0 when every session completed, 3 when the simulation ended early.
/// @throws CommandError (or the library's exceptions) for bad input, naming what was wrong.
int RunSimulate(const SimulateOptions& options, std::ostream& out);

}  // namespace hsc::app
