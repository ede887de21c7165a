#include "hsc/storage/bids_exporter.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/record_fields.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::ChildProcess;
using hsc::test::TempDir;

std::string Read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::vector<std::string>> ReadTsv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(Read(file));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::size_t at = 0;
    for (std::size_t tab; (tab = line.find('\t', at)) != std::string::npos; at = tab + 1) {
      cells.push_back(line.substr(at, tab - at));
    }
    cells.push_back(line.substr(at));
    rows.push_back(cells);
  }
  return rows;
}

// One trial with `samples` filter samples (and 1250 device samples), ended with `status`.
std::int64_t AddTrial(Database& db, std::int64_t session, int set, int number, int attempt,
                      core::TrialStatus status, const std::vector<SampleRecord>& samples,
                      const std::string& reason = "") {
  TrialRecord t = MakeTrial(session, set, number, attempt);
  t.parameters_json = R"({"metrics": {"sample_period_s": 0.016666666666666666}, "criterion":)"
                      R"( {"kind": "mig"}})";
  const std::int64_t id = db.BeginTrial(t);
  std::vector<core::DeviceSample> device;
  for (int i = 0; i < 1250; ++i) device.push_back(MakeDeviceSample(id, i));
  const DeviceSampleChunk first =
      EncodeDeviceChunk(std::span(device).first(1000), DeviceEncoding::kRawFloat32);
  const DeviceSampleChunk second =
      EncodeDeviceChunk(std::span(device).subspan(1000), DeviceEncoding::kZlibFloat32);
  if (!samples.empty()) {
    const std::size_t half = samples.size() / 2;
    db.AppendSamples(id, 0, std::span(samples).first(half), &first, 0);
    db.AppendSamples(id, static_cast<std::int64_t>(half), std::span(samples).subspan(half), &second,
                     1);
  }
  TrialOutcome outcome = MakeOutcome(id);
  outcome.status = status;
  outcome.reason = reason;
  if (status == core::TrialStatus::kAborted) outcome.metrics.reset();
  db.EndTrial(id, outcome);
  return id;
}

std::vector<SampleRecord> Samples(std::int64_t key, int n) {
  std::vector<SampleRecord> samples;
  for (int i = 0; i < n; ++i) samples.push_back(MakeSample(key, i));
  return samples;
}

// Two participants (one code with '-'), a session number run twice, complete, aborted and
// repeated attempts, a reason with a tab and a line end, and an attempt with no sample.
StudyRecord FillStudy(Database& db) {
  const StudyRecord study = MakeStudy(db, "bids-test");
  const ParticipantRecord a = MakeParticipant(db, study.id, "P001");
  const ParticipantRecord b = MakeParticipant(db, study.id, "SIM-02", "sex=F");
  const SessionRecord a1 = MakeSession(db, a.id, 1);
  AddTrial(db, a1.id, 1, 1, 1, core::TrialStatus::kComplete, Samples(1, 90));
  AddTrial(db, a1.id, 1, 2, 1, core::TrialStatus::kAborted, Samples(2, 40),
           "paused\tby the operator\nthen repeated");
  AddTrial(db, a1.id, 1, 2, 2, core::TrialStatus::kComplete, Samples(3, 75));
  db.EndSession(a1.id, SessionStatus::kComplete, "", {"op", ""});
  const SessionRecord b1 = MakeSession(db, b.id, 1);
  AddTrial(db, b1.id, 1, 1, 1, core::TrialStatus::kIncomplete, Samples(4, 61), "robot fault");
  AddTrial(db, b1.id, 1, 2, 1, core::TrialStatus::kAborted, {}, "e-stop at once");
  db.EndSession(b1.id, SessionStatus::kIncomplete, "robot fault", {"op", ""});
  const SessionRecord b1again = MakeSession(db, b.id, 1);
  AddTrial(db, b1again.id, 1, 1, 1, core::TrialStatus::kComplete, Samples(5, 66));
  AddTrial(db, b1again.id, 2, 1, 1, core::TrialStatus::kComplete, Samples(6, 70));
  db.EndSession(b1again.id, SessionStatus::kComplete, "", {"op", ""});
  return study;
}

std::string RunChecker(const fs::path& db, const fs::path& out, const std::string& study,
                       bool device) {
  auto checker = ChildProcess::Start({"python3", HSC_BIDS_CHECKER, db.string(), out.string(), study,
                                      device ? "1" : "0", "--every", "1"});
  const auto status = checker->WaitForExit(std::chrono::seconds(60));
  EXPECT_TRUE(status && status->Succeeded()) << checker->Output();
  return checker->Output();
}

TEST(BidsExporter, PythonReadersFindTheDatabaseValuesInEveryRun) {
  TempDir dir("hsc-bids");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  const BidsExportSummary summary =
      ExportBids(db, study.id, dir / "bids", {.device_samples = true});
  EXPECT_EQ(summary.subjects, 2);
  EXPECT_EQ(summary.sessions, 2);  // session 1 of each; the second try of SIM-02's is in it
  EXPECT_EQ(summary.runs, 6);
  EXPECT_EQ(summary.trials_without_samples, 1);
  EXPECT_EQ(summary.samples, 90 + 40 + 75 + 61 + 66 + 70);
  EXPECT_EQ(summary.device_samples, 6 * 1250);
  const std::string output = RunChecker(dir / "hsc.db", dir / "bids", study.code, true);
  EXPECT_NE(output.find("BIDS ROUNDTRIP OK participants=2 files=12 checked=12 runs=6"),
            std::string::npos)
      << output;
  EXPECT_EQ(db.ListEvents({.study_id = study.id, .what = "export"}).size(), 1u);
}

TEST(BidsExporter, ATrySessionNumberRunAgainIsOneSessionWithTheRunsOfEveryTry) {
  TempDir dir("hsc-bids");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  ExportBids(db, study.id, dir / "bids");
  const fs::path ses = dir / "bids" / "sub-SIM02" / "ses-1";
  // The incomplete try's attempt, then the second try's two (the empty attempt has no run).
  const auto scans = ReadTsv(ses / "sub-SIM02_ses-1_scans.tsv");
  ASSERT_EQ(scans.size(), 4u);
  EXPECT_EQ(scans[1][0],
            "motion/sub-SIM02_ses-1_task-cartpendulum_tracksys-filter_run-1_motion.tsv");
  EXPECT_EQ(scans[3][0],
            "motion/sub-SIM02_ses-1_task-cartpendulum_tracksys-filter_run-3_motion.tsv");
  const auto sessions = ReadTsv(dir / "bids" / "sub-SIM02" / "sub-SIM02_sessions.tsv");
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[1][0], "ses-1");
  EXPECT_EQ(sessions[1][2], "2");  // tries
  EXPECT_EQ(sessions[1][3], "complete");
  // Without --device-samples there is no device tracking system.
  for (const auto& entry : fs::recursive_directory_iterator(dir / "bids")) {
    EXPECT_EQ(entry.path().string().find("tracksys-device"), std::string::npos) << entry.path();
  }
}

TEST(BidsExporter, EachRunOfRejectedTicksIsOneEventWithItsOnsetAndDuration) {
  TempDir dir("hsc-bids");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db, "events");
  const ParticipantRecord p = MakeParticipant(db, study.id, "P1");
  const SessionRecord s = MakeSession(db, p.id, 1);
  // 12 ticks at 60 Hz from t = 1/60 s (the first tick ends the first period), rejected at
  // ticks 2-4 and 9; the shadow rejects tick 6 only. Onsets count from the first tick.
  std::vector<SampleRecord> samples(12);
  for (int i = 0; i < 12; ++i) {
    samples[i].t_s = (i + 1) / 60.0;
    samples[i].accepted = !(i >= 2 && i <= 4) && i != 9;
    samples[i].shadow_accepted = i != 6;
  }
  AddTrial(db, s.id, 1, 1, 1, core::TrialStatus::kComplete, samples);
  ExportBids(db, study.id, dir / "bids");
  const auto events = ReadTsv(dir / "bids" / "sub-P1" / "ses-1" / "motion" /
                              "sub-P1_ses-1_task-cartpendulum_run-1_events.tsv");
  // MakeOutcome(key) of trial 1: success is false (odd key), so no swing-up.
  const double tick = 1.0 / 60.0;
  const std::vector<std::tuple<double, double, std::string>> expected = {
      {0.0, 12 * tick, "trial"},
      {2 * tick, 3 * tick, "rejection"},
      {6 * tick, tick, "shadow_rejection"},
      {9 * tick, tick, "rejection"},
  };
  ASSERT_EQ(events.size(), expected.size() + 1);
  EXPECT_EQ(events[0], (std::vector<std::string>{"onset", "duration", "trial_type"}));
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(i);
    ASSERT_EQ(events[i + 1].size(), 3u);
    EXPECT_NEAR(std::stod(events[i + 1][0]), std::get<0>(expected[i]), 1e-12);
    EXPECT_NEAR(std::stod(events[i + 1][1]), std::get<1>(expected[i]), 1e-12);
    EXPECT_EQ(events[i + 1][2], std::get<2>(expected[i]));
  }
}

TEST(BidsExporter, ChannelsAreTheFieldTablesColumnsWithTheirUnitsAndDescriptions) {
  ASSERT_EQ(BidsFilterChannels().size(), kSampleFields.size());
  ASSERT_EQ(BidsDeviceChannels().size(), kDeviceSampleFields.size());
  const std::set<std::string> motion_types = {"ACCEL", "ANGACCEL", "GYRO", "JNTANG", "LATENCY",
                                              "MAGN",  "MISC",     "ORNT", "POS",    "VEL"};
  auto check = [&](const auto& fields, const std::vector<BidsChannel>& channels) {
    for (std::size_t i = 0; i < channels.size(); ++i) {
      SCOPED_TRACE(channels[i].name);
      EXPECT_EQ(channels[i].name, fields[i].csv_name());
      EXPECT_EQ(channels[i].description, fields[i].description);
      const std::string unit(fields[i].unit);
      EXPECT_EQ(channels[i].units, unit.empty() || unit == "1" ? "n/a" : unit);
      EXPECT_TRUE(motion_types.contains(channels[i].type));
      EXPECT_TRUE(channels[i].component == "x" || channels[i].component == "n/a");
    }
  };
  check(kSampleFields, BidsFilterChannels());
  check(kDeviceSampleFields, BidsDeviceChannels());
  EXPECT_EQ(BidsFilterChannels().front().type, "LATENCY");
  EXPECT_EQ(BidsDeviceChannels()[1].type, "POS");
  EXPECT_EQ(BidsDeviceChannels()[1].tracked_point, "handle");
}

TEST(BidsExporter, TheSidecarCarriesTheSamplingTheTaskAndTheTrialsParameters) {
  TempDir dir("hsc-bids");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  ExportBids(db, study.id, dir / "bids", {.device_samples = true});
  const fs::path motion = dir / "bids" / "sub-P001" / "ses-1" / "motion";
  const nlohmann::json filter = nlohmann::json::parse(
      Read(motion / "sub-P001_ses-1_task-cartpendulum_tracksys-filter_run-2_motion.json"));
  EXPECT_EQ(filter["TaskName"], "cartpendulum");
  EXPECT_DOUBLE_EQ(filter["SamplingFrequency"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(filter["RecordingDuration"].get<double>(), 40 / 60.0);
  EXPECT_EQ(filter["MotionChannelCount"], 13);
  EXPECT_EQ(filter["ACCELChannelCount"], 3);
  EXPECT_EQ(filter["SoftwareFilters"]["HybridSharedControl"]["Parameters"]["criterion"]["kind"],
            "mig");
  EXPECT_NE(filter["TaskDescription"].get<std::string>().find("Set 1, trial 2, attempt 1"),
            std::string::npos);
  const nlohmann::json device = nlohmann::json::parse(
      Read(motion / "sub-P001_ses-1_task-cartpendulum_tracksys-device_run-2_motion.json"));
  EXPECT_DOUBLE_EQ(device["SamplingFrequency"].get<double>(), 1000.0);
  EXPECT_EQ(device["MotionChannelCount"], 7);
  // The motion files have no header row: their first row is the first sample.
  const auto rows =
      ReadTsv(motion / "sub-P001_ses-1_task-cartpendulum_tracksys-filter_run-2_motion.tsv");
  ASSERT_EQ(rows.size(), 40u);
  EXPECT_EQ(rows[0][0], "0");
}

TEST(BidsExporter, RefusesANonEmptyDirectoryAnUnknownStudyAndCodesThatGiveOneLabel) {
  TempDir dir("hsc-bids");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = FillStudy(db);
  fs::create_directory(dir / "out");
  std::ofstream(dir / "out" / "keep.txt") << "x";
  EXPECT_THROW(ExportBids(db, study.id, dir / "out"), std::invalid_argument);
  EXPECT_THROW(ExportBids(db, study.id + 7, dir / "other"), std::invalid_argument);
  MakeParticipant(db, study.id, "SIM_02");
  try {
    ExportBids(db, study.id, dir / "clash");
    FAIL() << "expected SIM-02 and SIM_02 to be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'SIM02'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "clash"));
  EXPECT_EQ(BidsLabel("SIM-02_b"), "SIM02b");
}

}  // namespace
}  // namespace hsc::storage
