#pragma once

// A station database with the demo study, built through the same command functions `hsc`
// runs, for the app's command tests.

#include <sstream>
#include <string>

#include "hsc/app/cli/station_commands.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app::test {

inline std::string DemoProtocol() {
  return std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json";
}

struct Station {
  hsc::test::TempDir dir{"hsc-app-station"};
  std::string db = (dir / "hsc.db").string();
  std::string table = (dir / "table.csv").string();
  std::ostringstream out;

  /// init, a blocks-of-two table of `rows` rows, and the demo study.
  explicit Station(int rows = 2) {
    RunInit(db, out);
    AllocationOptions allocation;
    allocation.protocol_path = DemoProtocol();
    allocation.seed = 7;
    allocation.size = rows;
    allocation.block_sizes = {2};
    allocation.out_path = table;
    RunAllocationGenerate(allocation, out);
    StudyCreateOptions study;
    study.db_path = db;
    study.protocol_path = DemoProtocol();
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
