#pragma once

// A station database with the demo study, built through the same command functions `hsc`
// runs, for the app's command tests.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "hsc/app/cli/station_commands.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::test {

inline std::string DemoProtocol() {
  return std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json";
}

/// A short copy of the demo protocol in `dir` (short.json): one trial of `trial_s` a set, a
/// second's countdown and rests; returns its path.
inline std::string ShortDemoProtocol(const std::filesystem::path& dir, double trial_s) {
  const std::string protocol = (dir / "short.json").string();
  std::ifstream in(DemoProtocol());
  nlohmann::json json = nlohmann::json::parse(in);
  json["timing"]["trial_duration_s"] = trial_s;
  json["timing"]["countdown_s"] = 1.0;
  json["timing"]["rest_between_trials_s"] = 1.0;
  json["timing"]["rest_between_sets_s"] = 1.0;
  for (auto& set : json["sessions"][0]["sets"]) set["trials"] = 1;
  std::ofstream(protocol) << json.dump(2);
  return protocol;
}

/// The statistician's blocks-of-two table for the demo protocol, written to `out_path`.
inline AllocationOptions DemoAllocation(std::uint64_t seed, const std::string& out_path,
                                        int rows = 2) {
  AllocationOptions allocation;
  allocation.protocol_path = DemoProtocol();
  allocation.seed = seed;
  allocation.size = rows;
  allocation.block_sizes = {2};
  allocation.out_path = out_path;
  return allocation;
}

struct Station {
  hsc::test::TempDir dir{"hsc-app-station"};
  std::string db = (dir / "hsc.db").string();
  std::string table = (dir / "table.csv").string();
  std::ostringstream out;

  /// init, a blocks-of-two table of `rows` rows, and the demo study (or the study of
  /// `protocol`).
  explicit Station(int rows = 2, const std::string& protocol = DemoProtocol()) {
    RunInit(db, out);
    AllocationOptions allocation = DemoAllocation(7, table, rows);
    allocation.protocol_path = protocol;
    RunAllocationGenerate(allocation, out);
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = protocol;
    study.allocation_path = table;
    RunStudyCreate(study, out);
  }

  EnrollOptions Candidate(const std::string& code) const {
    EnrollOptions e;
    e.db_path = db;
    e.code = code;
    e.sex = "F";
    e.age = 30;
    e.handedness = "right";
    e.consent_version = "demo-consent-1.0";
    return e;
  }
};

}  // namespace hsc::app::test
