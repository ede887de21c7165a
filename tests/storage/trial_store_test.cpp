#include "hsc/storage/trial_store.hpp"

#include <gtest/gtest.h>

#include "hsc/storage/database.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(TrialStore, ChunkIsAllOrNothing) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const SessionRecord s = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  TrialStore store(db.connection());
  const std::int64_t id = store.Begin(MakeTrial(s.id, 1, 1));
  std::vector<SampleRecord> samples;
  for (int i = 0; i < 60; ++i) samples.push_back(MakeSample(id, i));
  std::vector<core::DeviceSample> device;
  for (int i = 0; i < 1000; ++i) device.push_back(MakeDeviceSample(id, i));
  const DeviceSampleChunk chunk = EncodeDeviceChunk(device, DeviceEncoding::kZlibFloat32);
  store.AppendChunk(id, 0, samples, &chunk, 0);
  // Overlapping sequence numbers: the whole second chunk is refused, device part included.
  EXPECT_THROW(store.AppendChunk(id, 30, samples, &chunk, 1), StorageError);
  EXPECT_EQ(db.LoadSamples(id).size(), 60u);
  EXPECT_EQ(db.LoadDeviceSamples(id).size(), 1000u);
  EXPECT_EQ(ReadDeviceChunks(db.connection(), id).size(), 1u);
  store.Finish(id, MakeOutcome(id), 2, 3);
  const TrialRecord t = db.GetTrial(id);
  EXPECT_EQ(t.samples_dropped, 2);
  EXPECT_EQ(t.device_samples_dropped, 3);
  EXPECT_TRUE(t.ended_at);
}

TEST(TrialStore, TrialRowExistsAsRunningFromTheStart) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const SessionRecord s = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  TrialStore store(db.connection());
  const std::int64_t id = store.Begin(MakeTrial(s.id, 2, 7, 3));
  const TrialRecord t = ReadTrials(db.connection(), "trial_id = ?1", id).at(0);
  EXPECT_EQ(t.status, core::TrialStatus::kRunning);
  EXPECT_EQ(t.set_number, 2);
  EXPECT_EQ(t.trial_number, 7);
  EXPECT_EQ(t.attempt, 3);
  EXPECT_EQ(t.assistance, "mig");
  EXPECT_FALSE(t.ended_at);
  EXPECT_THROW(store.Begin(MakeTrial(s.id, 2, 7, 3)), StorageError);  // same attempt twice
}

}  // namespace
}  // namespace hsc::storage
