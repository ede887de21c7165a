#pragma once

// `hsc demo`: what `make demo` runs. A fresh output folder with a station database, the demo
// protocol's allocation table, two synthetic participants (blocks of two put them in different
// groups), the real nact3d-device process over loopback DDS in lockstep, both sessions with the
// offscreen participant display, the export, the report figures, a replay video of an assisted
// trial and the task demonstration video.

#include <atomic>
#include <filesystem>
#include <ostream>

namespace hsc::app {

struct DemoOptions {
  std::filesystem::path out_dir = "out/demo";
  std::filesystem::path protocol;  ///< Empty: assets/protocols/demo.json.
  int domain = 17;
  const std::atomic<bool>* interrupted = nullptr;
};

int RunDemo(const DemoOptions& options, std::ostream& out);

/// The shipped assets folder (protocols, DDS profiles).
std::filesystem::path AssetsDir();

}  // namespace hsc::app
