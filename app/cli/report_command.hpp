#pragma once

// `hsc report`, `hsc task-demo` and the replay video of a stored trial: the figures and videos
// a session report holds, drawn by ui/ from what the database stored.

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>

namespace hsc::app {

/// Learning curves (blocks of five trials) per group for balance time, time to success, RMS
/// error and ergodic metric; PRA per trial; (θ, θ̇) density of every complete trial and the
/// difference between the first two groups. `code` limits it to one participant.
int RunReport(const std::string& db_path, const std::string& study, const std::string& code,
              const std::filesystem::path& out_dir, std::ostream& out);

/// The demonstration shown before the first session: the nominal controller alone swinging up
/// and balancing the protocol's pendulum for one trial, as a video and a sample CSV.
int RunTaskDemo(const std::string& protocol_path, const std::filesystem::path& out_dir,
                std::ostream& out);

/// A stored trial as a video: the participant view with a strip chart of u_user, u_applied and
/// accepted. Returns the number of frames.
int WriteTrialReplay(const std::string& db_path, std::int64_t trial_id,
                     const std::filesystem::path& video_path);

}  // namespace hsc::app
