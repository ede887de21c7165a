#include "hsc/storage/exporter.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::ChildProcess;
using hsc::test::TempDir;

// Two participants, three sessions (one number repeated after an interrupted try), complete,
// aborted and repeated trials, text that needs quoting, empty metrics, both device encodings.
StudyRecord FillStudy(Database& db) {
  const StudyRecord study = MakeStudy(db, "export-test");
  ParticipantRecord a = MakeParticipant(db, study.id, "P001");
  ParticipantRecord b = MakeParticipant(db, study.id, "SIM-02", "sex=F");
  int key = 0;
  auto trial = [&](std::int64_t session, int set, int number, int attempt, core::TrialStatus status,
                   DeviceEncoding encoding) {
    const std::int64_t id = db.BeginTrial(MakeTrial(session, set, number, attempt));
    std::vector<SampleRecord> samples;
    for (int i = 0; i < 75 + key; ++i) samples.push_back(MakeSample(id, i));
    std::vector<core::DeviceSample> device;
    for (int i = 0; i < 1250; ++i) device.push_back(MakeDeviceSample(id, i));
    const DeviceSampleChunk first = EncodeDeviceChunk(std::span(device).first(1000), encoding);
    const DeviceSampleChunk second = EncodeDeviceChunk(std::span(device).subspan(1000), encoding);
    db.AppendSamples(id, 0, std::span(samples).first(60), &first, 0);
    db.AppendSamples(id, 60, std::span(samples).subspan(60), &second, 1);
    TrialOutcome outcome = MakeOutcome(id);
    outcome.status = status;
    if (status != core::TrialStatus::kComplete) outcome.reason = "stopped, by \"operator\"";
    if (status == core::TrialStatus::kAborted) outcome.metrics.reset();
    db.EndTrial(id, outcome);
    ++key;
  };
  const SessionRecord s1 = MakeSession(db, a.id, 1);
  trial(s1.id, 1, 1, 1, core::TrialStatus::kComplete, DeviceEncoding::kRawFloat32);
  trial(s1.id, 1, 2, 1, core::TrialStatus::kAborted, DeviceEncoding::kZlibFloat32);
  trial(s1.id, 1, 2, 2, core::TrialStatus::kComplete, DeviceEncoding::kZlibFloat32);
  db.EndSession(s1.id, SessionStatus::kComplete, "", {"op", ""});
  const SessionRecord b1 = MakeSession(db, b.id, 1);
  trial(b1.id, 1, 1, 1, core::TrialStatus::kIncomplete, DeviceEncoding::kRawFloat32);
  db.EndSession(b1.id, SessionStatus::kIncomplete, "robot fault", {"op", ""});
  const SessionRecord b1again = MakeSession(db, b.id, 1);
  trial(b1again.id, 1, 1, 1, core::TrialStatus::kComplete, DeviceEncoding::kRawFloat32);
  trial(b1again.id, 2, 1, 1, core::TrialStatus::kComplete, DeviceEncoding::kZlibFloat32);
  db.EndSession(b1again.id, SessionStatus::kComplete, "", {"op", ""});
  db.WithdrawParticipant(b.id, {}, "moved away, \"far\"\nno follow-up", {"op", ""});
  return study;
}

std::string RunChecker(const fs::path& db, const fs::path& out, const std::string& study,
                       bool device) {
  auto checker = ChildProcess::Start(
      {"python3", HSC_EXPORT_CHECKER, db.string(), out.string(), study, device ? "1" : "0"});
  const auto status = checker->WaitForExit(std::chrono::seconds(60));
  EXPECT_TRUE(status && status->Succeeded()) << checker->Output();
  return checker->Output();
}

TEST(Exporter, PythonCsvReaderSeesExactlyWhatTheDatabaseHolds) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  const ExportSummary summary = ExportStudy(db, study.id, dir / "out", {.device_samples = true});
  EXPECT_EQ(summary.participants, 2);
  EXPECT_EQ(summary.sessions, 3);
  EXPECT_EQ(summary.trials, 6);
  EXPECT_EQ(summary.device_samples, 6 * 1250);
  EXPECT_EQ(summary.files, 4 + 2 * 6);
  const std::string output = RunChecker(dir / "hsc.db", dir / "out", study.code, true);
  EXPECT_NE(output.find("ROUNDTRIP OK participants=2 sessions=3 trials=6"), std::string::npos)
      << output;
  EXPECT_TRUE(fs::exists(dir / "out" / "sub-SIM-02" / "ses-1" /
                         "sub-SIM-02_ses-1_run-2_set-2_trial-1_att-1_samples.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "sub-P001" / "ses-1" /
                         "sub-P001_ses-1_set-1_trial-2_att-2_device.csv"));
  EXPECT_EQ(db.ListEvents({.study_id = study.id, .what = "export"}).size(), 1u);
}

TEST(Exporter, WithoutDeviceSamplesWritesNoDeviceFiles) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  const ExportSummary summary = ExportStudy(db, study.id, dir / "out");
  EXPECT_EQ(summary.device_samples, 0);
  EXPECT_EQ(summary.files, 4 + 6);
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "out")) {
    if (entry.is_regular_file()) {
      bytes += entry.file_size();
      EXPECT_EQ(entry.path().string().find("_device"), std::string::npos) << entry.path();
    }
  }
  EXPECT_EQ(bytes, summary.bytes);
  RunChecker(dir / "hsc.db", dir / "out", study.code, false);
}

TEST(Exporter, RefusesANonEmptyDirectoryAndAnUnknownStudy) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  fs::create_directory(dir / "out");
  std::ofstream(dir / "out" / "keep.txt") << "x";
  EXPECT_THROW(ExportStudy(db, study.id, dir / "out"), std::invalid_argument);
  EXPECT_THROW(ExportStudy(db, study.id + 7, dir / "other"), std::invalid_argument);
  EXPECT_EQ(std::set<fs::path>(fs::directory_iterator(dir / "out"), {}).size(), 1u);
}

// trials.csv as the program before schema 3 wrote it, then the columns added since: an
// analysis script that reads columns by position still finds every earlier one.
TEST(Exporter, TrialsColumnsOfEarlierVersionsKeepTheirPlacesAndLaterOnesComeLast) {
  const std::vector<std::string> before = {"trial_id",
                                           "participant",
                                           "group",
                                           "session",
                                           "session_id",
                                           "set",
                                           "trial",
                                           "attempt",
                                           "assistance",
                                           "shadow_criterion",
                                           "status",
                                           "status_reason",
                                           "started_at",
                                           "ended_at",
                                           "success",
                                           "time_to_success_s",
                                           "balance_time_s",
                                           "rms_error",
                                           "ergodic_metric",
                                           "pra",
                                           "shadow_pra",
                                           "actions",
                                           "rejected_actions",
                                           "ticks",
                                           "tick_period_mean_s",
                                           "tick_jitter_p99_s",
                                           "tick_jitter_max_s",
                                           "overruns",
                                           "device_round_trip_p99_s",
                                           "samples_dropped",
                                           "device_samples_dropped",
                                           "n_samples",
                                           "samples_file",
                                           "device_file",
                                           "parameters_json"};
  std::vector<std::string> names;
  for (const ColumnSpec& c : TrialsColumns()) names.push_back(c.name);
  std::vector<std::string> want = before;
  want.push_back("shadow_rejected_actions");
  EXPECT_EQ(names, want);
}

TEST(Exporter, DictionaryNamesEveryColumnOnceWithAUnit) {
  for (const auto* columns : {&TrialsColumns(), &ParticipantsColumns(), &SessionsColumns(),
                              &SampleColumns(), &DeviceSampleColumns()}) {
    std::set<std::string> names;
    for (const ColumnSpec& c : *columns) {
      EXPECT_TRUE(names.insert(c.name).second) << c.name;
      EXPECT_FALSE(c.type.empty()) << c.name;
      EXPECT_FALSE(c.description.empty()) << c.name;
      if (c.type == "number") {
        EXPECT_FALSE(c.unit.empty()) << c.name;
      }
    }
  }
}

}  // namespace
}  // namespace hsc::storage
