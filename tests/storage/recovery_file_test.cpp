#include "hsc/storage/recovery_file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>

#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "recovery_test_data.hpp"
#include "storage_fixture.hpp"
#include "test_util.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(RecoveryFile, RoundTripsEverySampleTheOutcomeAndTheCounts) {
  RecoveryData data = MakeData(7, 40, 300);
  TrialOutcome outcome = MakeOutcome(7);
  outcome.status = core::TrialStatus::kAborted;
  outcome.reason = "participant asked to stop";
  outcome.ended_at = UtcTime(std::chrono::milliseconds(1'780'000'000'250));
  data.outcome = outcome;
  data.samples_dropped = 3;
  data.device_samples_dropped = 11;
  const auto bytes = EncodeRecoveryFile(data);
  // The layout of storage/README.md: header, metadata, 89 bytes a sample, 32 a device sample.
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "HSCREC\r\n");
  const RecoveryData back = DecodeRecoveryFile(bytes, "test");
  EXPECT_EQ(back.trial_id, 7);
  EXPECT_EQ(back.session_id, 3);
  EXPECT_EQ(back.set_number, 2);
  EXPECT_EQ(back.trial_number, 5);
  EXPECT_EQ(back.attempt, 2);
  EXPECT_EQ(back.first_seq, 120);
  EXPECT_EQ(back.first_device_index, 2000);
  EXPECT_EQ(back.device_encoding, DeviceEncoding::kZlibFloat32);
  EXPECT_EQ(back.reason, data.reason);
  ASSERT_EQ(back.samples.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    const SampleRecord want = MakeSample(7, 120 + i);
    const SampleRecord& got = back.samples[i];
    EXPECT_EQ(got.t_s, want.t_s);
    EXPECT_EQ(got.theta_dot_rad_s, want.theta_dot_rad_s);
    EXPECT_EQ(got.u_applied_m_s2, want.u_applied_m_s2);
    EXPECT_EQ(got.accepted, want.accepted);
    EXPECT_EQ(got.criterion_value, want.criterion_value) << i;
    EXPECT_EQ(got.shadow_accepted, want.shadow_accepted) << i;
    EXPECT_EQ(got.shadow_value, want.shadow_value) << i;
    EXPECT_EQ(got.handle_force_n, want.handle_force_n);
  }
  ASSERT_EQ(back.device_samples.size(), 300u);
  EXPECT_EQ(back.device_samples[299].time_s, MakeDeviceSample(7, 2299).time_s);
  EXPECT_EQ(back.device_samples[299].force_n[0], MakeDeviceSample(7, 2299).force_n[0]);
  EXPECT_EQ(back.device_samples[299].mode, MakeDeviceSample(7, 2299).mode);
  EXPECT_EQ(back.device_samples[299].faults, MakeDeviceSample(7, 2299).faults);
  ASSERT_TRUE(back.outcome);
  EXPECT_EQ(back.outcome->status, core::TrialStatus::kAborted);
  EXPECT_EQ(back.outcome->reason, outcome.reason);
  EXPECT_EQ(back.outcome->ended_at, outcome.ended_at);
  ASSERT_TRUE(back.outcome->metrics);
  EXPECT_EQ(back.outcome->metrics->ergodic_metric, outcome.metrics->ergodic_metric);
  EXPECT_EQ(back.outcome->metrics->pra, outcome.metrics->pra);
  EXPECT_EQ(back.outcome->timing.tick_jitter_p99_s, outcome.timing.tick_jitter_p99_s);
  EXPECT_EQ(back.outcome->actor.who, "operator:test");
  EXPECT_EQ(back.samples_dropped, 3);
  EXPECT_EQ(back.device_samples_dropped, 11);
}

TEST(RecoveryFile, TornDamagedOrUnknownFilesAreRefusedNamingWhy) {
  const auto good = EncodeRecoveryFile(MakeData(7, 10, 10));
  auto expect_refused = [](const std::vector<std::uint8_t>& bytes, const std::string& part) {
    try {
      DecodeRecoveryFile(bytes, "7-1.hscrec");
      ADD_FAILURE() << "accepted; expected a refusal with \"" << part << "\"";
    } catch (const RecoveryFileError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_refused(std::vector<std::uint8_t>(good.begin(), good.end() - 100), "torn");
  expect_refused(std::vector<std::uint8_t>(good.begin(), good.begin() + 20), "torn");
  auto flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  expect_refused(flipped, "checksum");
  auto version = good;
  version[8] = 9;  // a version this program does not know, with a checksum that matches
  const uLong crc = crc32(0L, version.data(), static_cast<uInt>(version.size() - 4));
  for (int i = 0; i < 4; ++i)
    version[version.size() - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  expect_refused(version, "version 9");
  auto other = good;
  other[0] = 'X';
  expect_refused(other, "signature");
}

TEST(RecoveryFile, WritesCompleteFilesNamedByTrialAndNeverOverwrites) {
  TempDir dir("hsc-storage");
  const fs::path recovery = RecoveryDirectory(dir / "hsc.db");
  EXPECT_EQ(recovery, dir / "hsc.db.recovery");
  const fs::path first = WriteRecoveryFile(recovery, MakeData(7, 5, 0));
  const fs::path second = WriteRecoveryFile(recovery, MakeData(7, 6, 0));
  EXPECT_EQ(first, recovery / "7-1.hscrec");
  EXPECT_EQ(second, recovery / "7-2.hscrec");
  EXPECT_EQ(std::distance(fs::directory_iterator(recovery), fs::directory_iterator()), 2);
  EXPECT_EQ(ReadRecoveryFile(first).samples.size(), 5u);
  EXPECT_EQ(ReadRecoveryFile(second).samples.size(), 6u);
  const auto bytes = EncodeRecoveryFile(MakeData(7, 6, 0));
  // Same content but the write time inside the metadata: only the size is compared.
  EXPECT_EQ(ReadBytes(second).size(), bytes.size());
}

TEST(RecoveryFile, DirectoryThatCannotBeMadeIsAClearError) {
  TempDir dir("hsc-storage");
  std::ofstream(dir / "hsc.db.recovery") << "in the way";
  try {
    WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), MakeData(7, 5, 0));
    ADD_FAILURE() << "expected a StorageError";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("hsc.db.recovery"), std::string::npos) << e.what();
  }
}

// One that names no trial and carries no row cannot be placed: refused as malformed.
TEST(RecoveryFile, FileWithoutTrialIdOrRowIsRefused) {
  const RecoveryData data = MakeData(0, 3, 0);
  EXPECT_THROW(DecodeRecoveryFile(EncodeRecoveryFile(data), "test"), RecoveryFileError);
}

// Files an earlier program left on disk: format 1 without the shadow's rejected actions.
TEST(RecoveryFile, AFileOfTheProgramBeforeSchemaThreeReadsWithItsRowItsEndAndItsCounts) {
  const RecoveryData back = DecodeRecoveryFile(FormatOneFileWithRow(3), "0-1.hscrec");
  EXPECT_EQ(back.trial_id, 0);
  EXPECT_EQ(back.session_id, 3);
  EXPECT_EQ(back.set_number, 2);
  EXPECT_EQ(back.trial_number, 3);
  EXPECT_EQ(back.attempt, 4);
  EXPECT_EQ(back.reason, "database hsc.db: disk full");
  ASSERT_TRUE(back.row);
  EXPECT_EQ(back.row->session_id, 3);
  EXPECT_EQ(back.row->set_number, 2);
  EXPECT_EQ(back.row->trial_number, 3);
  EXPECT_EQ(back.row->attempt, 4);
  EXPECT_EQ(back.row->assistance, "mig");
  EXPECT_EQ(back.row->shadow_criterion, "mig");
  EXPECT_EQ(back.row->parameters_json, R"({"t_s": 0.0166667})");
  EXPECT_EQ(back.row->started_at, base::ParseUtc("2026-05-28T20:26:40.125Z"));
  ASSERT_EQ(back.samples.size(), 2u);
  EXPECT_EQ(back.samples[1].theta_rad, MakeSample(9, 1).theta_rad);
  for (const SampleRecord& sample : back.samples) {
    EXPECT_TRUE(sample.u_c_m_s2) << "a format-1 file has every u_c";
  }
  ASSERT_TRUE(back.outcome);
  EXPECT_EQ(back.outcome->status, core::TrialStatus::kComplete);
  ASSERT_TRUE(back.outcome->metrics);
  EXPECT_EQ(back.outcome->metrics->rejected_actions, 225);
  EXPECT_EQ(back.outcome->metrics->shadow_pra, 0.125);
  EXPECT_FALSE(back.outcome->metrics->shadow_rejected_actions);
  EXPECT_EQ(back.samples_dropped, 5);
  EXPECT_EQ(back.device_samples_dropped, 6);
}

}  // namespace
}  // namespace hsc::storage
