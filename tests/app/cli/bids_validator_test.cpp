// `hsc export --bids` (RunBidsExport) of a short simulated study, checked by the official BIDS
// validator (npm bids-validator, installed under the build tree by
// tools/install-bids-validator.sh) and read back by Python's csv and json modules.

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "hsc/app/cli/command_line.hpp"
#include "hsc/app/cli/simulate_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::app {
namespace {

namespace fs = std::filesystem;
using hsc::test::ChildProcess;

// The warnings the validator gives this dataset, each explained in storage/README.md ("BIDS
// export", "What the validator says"). Any other warning fails the test.
// CUSTOM_COLUMN_WITHOUT_DESCRIPTION: the validator reads the first sample of each headerless
// _motion.tsv as a header row of custom columns.
const std::set<std::string> kExplainedWarnings = {"CUSTOM_COLUMN_WITHOUT_DESCRIPTION"};

// The demo protocol with 4-s trials and 1-s countdowns and rests: two participants, one session
// of three sets of three trials, MIG in set 2 for the assisted group and as a shadow otherwise.
std::string ShortDemoProtocol(const fs::path& dir) {
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json");
  nlohmann::json protocol = nlohmann::json::parse(in);
  protocol["timing"]["trial_duration_s"] = 4.0;
  protocol["timing"]["countdown_s"] = 1.0;
  protocol["timing"]["rest_between_trials_s"] = 1.0;
  protocol["timing"]["rest_between_sets_s"] = 1.0;
  const fs::path path = dir / "protocol.json";
  std::ofstream(path) << protocol.dump(2);
  return path.string();
}

std::string RunChild(const std::vector<std::string>& argv, std::chrono::seconds timeout,
                     bool must_succeed = true) {
  auto child = ChildProcess::Start(argv);
  const auto status = child->WaitForExit(timeout);
  EXPECT_TRUE(status.has_value()) << argv[0] << " did not end in " << timeout.count() << " s";
  if (must_succeed) {
    EXPECT_TRUE(status && status->Succeeded()) << child->Output();
  }
  return child->Output();
}

TEST(BidsValidator, TheExportOfASimulatedStudyHasNoErrorAndOnlyExplainedWarnings) {
  // The validator, installed once per build tree (the script does nothing when it is there).
  RunChild({HSC_SOURCE_DIR "/tools/install-bids-validator.sh", HSC_BIDS_VALIDATOR_DIR},
           std::chrono::seconds(240));
  const std::string validator =
      std::string(HSC_BIDS_VALIDATOR_DIR) + "/node_modules/bids-validator/bin/bids-validator";
  ASSERT_TRUE(fs::exists(validator)) << validator;

  hsc::test::TempDir dir("hsc-bids");
  SimulateOptions simulate;
  simulate.protocol_path = ShortDemoProtocol(dir.path());
  simulate.db_path = (dir / "sim.db").string();
  simulate.seed = 7;
  simulate.participants = 2;
  simulate.jobs = 2;
  simulate.start_date = "2026-03-02";
  simulate.device_samples = true;
  simulate.progress = SimulateOptions::Progress::kNone;
  std::ostringstream out;
  ASSERT_EQ(RunSimulate(simulate, out), 0) << out.str();
  const fs::path bids = dir / "bids";
  // `hsc export --bids` as the command line gives it.
  CLI::App app;
  const SubCommand export_command = AddExportCommand(app);
  app.parse(std::vector<std::string>{"B. Therapist", "--author", "A. Investigator", "--author",
                                     "--device-samples", bids.string(), "--bids", simulate.db_path,
                                     "--db", "export"});
  ASSERT_TRUE(export_command.parsed->parsed());
  ASSERT_EQ(export_command.run(out), 0) << out.str();
  EXPECT_NE(out.str().find("2 subjects, 2 sessions, 18 runs"), std::string::npos) << out.str();

  const std::string report =
      RunChild({"node", validator, bids.string(), "--json"}, std::chrono::seconds(120), false);
  const std::size_t start = report.find('{');
  ASSERT_NE(start, std::string::npos) << report;
  const nlohmann::json result = nlohmann::json::parse(report.substr(start));
  std::ostringstream summary;
  for (const auto& issue : result["issues"]["errors"]) {
    summary << "ERROR " << issue["key"] << ": " << issue["reason"] << "\n";
  }
  for (const auto& issue : result["issues"]["warnings"]) {
    summary << "WARNING " << issue["key"] << ": " << issue["reason"] << "\n";
  }
  const std::string version = RunChild({"node", validator, "--version"}, std::chrono::seconds(30));
  EXPECT_EQ(version, "1.15.0\n") << "the version tools/install-bids-validator.sh pins";
  std::cout << "bids-validator " << version << result["issues"]["errors"].size() << " errors, "
            << result["issues"]["warnings"].size() << " warnings\n"
            << summary.str();
  EXPECT_TRUE(result["issues"]["errors"].empty()) << summary.str();
  for (const auto& issue : result["issues"]["warnings"]) {
    EXPECT_TRUE(kExplainedWarnings.contains(issue["key"].get<std::string>()))
        << "a warning not explained in storage/README.md: " << issue.dump(2);
  }
  EXPECT_EQ(result["summary"]["subjects"].size(), 2u) << result["summary"].dump();

  // The same dataset read back by Python, every third trial attempt.
  const std::string roundtrip = RunChild(
      {"python3", HSC_BIDS_CHECKER, simulate.db_path, bids.string(), "demo", "1", "--every", "3"},
      std::chrono::seconds(120));
  EXPECT_NE(roundtrip.find("BIDS ROUNDTRIP OK participants=2"), std::string::npos) << roundtrip;
}

TEST(BidsValidator, ExportNeedsEitherOutOrBidsAndRefusesBoth) {
  CLI::App app;
  const SubCommand export_command = AddExportCommand(app);
  app.parse(std::vector<std::string>{"st.db", "--db", "export"});
  std::ostringstream out;
  try {
    export_command.run(out);
    FAIL() << "expected a refusal naming --out and --bids";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("--bids DIR"), std::string::npos) << e.what();
  }
  CLI::App both;
  // The sub-command owns the option values CLI11 writes into: it must outlive the parse.
  const SubCommand both_command = AddExportCommand(both);
  EXPECT_THROW(
      both.parse(std::vector<std::string>{"b", "--bids", "o", "--out", "st.db", "--db", "export"}),
      CLI::ExcludesError);
}

}  // namespace
}  // namespace hsc::app
