// Budgets of ARCHITECTURE §9 for storage, measured on the real file system:
//   chunk commit of one second of samples (60 filter + 1,000 device samples) ≤ 20 ms,
//   trial close (last partial chunk + status and metrics) ≤ 50 ms,
// and the export of a whole simulated study (28 participants × 90 trials × 1,800 samples).
// Run: build/release/tests/storage/hsc_storage_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "hsc/storage/database.hpp"
#include "hsc/storage/exporter.hpp"
#include "hsc/storage/trial_store.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace {

using namespace hsc::storage;
using namespace hsc::storage::testing;

struct Bench {
  Bench() : dir("hsc-storage-bench"), db(Database::Open(dir / "hsc.db")) {
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id).id;
    store = std::make_unique<TrialStore>(db.connection());
  }
  hsc::test::TempDir dir;
  Database db;
  std::int64_t session = 0;
  std::unique_ptr<TrialStore> store;
};

std::vector<SampleRecord> FilterSecond(std::int64_t key, std::int64_t first) {
  std::vector<SampleRecord> samples;
  for (std::int64_t i = first; i < first + 60; ++i) samples.push_back(MakeSample(key, i));
  return samples;
}

std::vector<hsc::core::DeviceSample> DeviceSecond(std::int64_t key, std::int64_t first,
                                                  std::int64_t n = 1000) {
  std::vector<hsc::core::DeviceSample> samples;
  for (std::int64_t i = first; i < first + n; ++i) samples.push_back(MakeDeviceSample(key, i));
  return samples;
}

// What the writer thread does once a second: encode the device batch, one transaction, fsync.
void BM_ChunkCommitOneSecond(benchmark::State& state) {
  const auto encoding =
      state.range(0) == 0 ? DeviceEncoding::kRawFloat32 : DeviceEncoding::kZlibFloat32;
  Bench bench;
  const std::int64_t trial = bench.store->Begin(MakeTrial(bench.session, 1, 1));
  const auto filter = FilterSecond(trial, 0);
  const auto device = DeviceSecond(trial, 0);
  std::int64_t chunk = 0;
  double worst_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const DeviceSampleChunk encoded = EncodeDeviceChunk(device, encoding);
    bench.store->AppendChunk(trial, chunk * 60, filter, &encoded, chunk);
    worst_s = std::max(
        worst_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ++chunk;
  }
  state.counters["max_ms"] = worst_s * 1e3;
  state.SetLabel(encoding == DeviceEncoding::kRawFloat32 ? "raw float32" : "zlib float32");
}
BENCHMARK(BM_ChunkCommitOneSecond)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(300);

// Trial close: the last half second of samples, then status, metrics and timing QC.
void BM_TrialClose(benchmark::State& state) {
  Bench bench;
  int number = 0;
  double worst_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    const std::int64_t trial = bench.store->Begin(MakeTrial(bench.session, 1, ++number));
    const auto filter = FilterSecond(trial, 0);
    const auto device = DeviceSecond(trial, 0, 500);
    state.ResumeTiming();
    const auto start = std::chrono::steady_clock::now();
    const DeviceSampleChunk encoded = EncodeDeviceChunk(device, DeviceEncoding::kRawFloat32);
    bench.store->AppendChunk(trial, 0, std::span(filter).first(30), &encoded, 0);
    bench.store->Finish(trial, MakeOutcome(trial), 0, 0);
    worst_s = std::max(
        worst_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.counters["max_ms"] = worst_s * 1e3;
}
BENCHMARK(BM_TrialClose)->Unit(benchmark::kMillisecond)->Iterations(200);

// A whole MIG-sized study: 28 participants × 3 sets × 30 trials × 1,800 filter samples
// (30 s at 60 Hz), no device samples (the `simulate` default). Built once, exported per iteration.
void BM_ExportWholeStudy(benchmark::State& state) {
  Bench bench;
  const StudyRecord study = MakeStudy(bench.db, "mig-sim");
  const auto build_start = std::chrono::steady_clock::now();
  for (int p = 0; p < 28; ++p) {
    const ParticipantRecord participant =
        MakeParticipant(bench.db, study.id, "P" + std::to_string(100 + p));
    const SessionRecord session = MakeSession(bench.db, participant.id);
    for (int set = 1; set <= 3; ++set) {
      for (int t = 1; t <= 30; ++t) {
        const std::int64_t trial = bench.store->Begin(MakeTrial(session.id, set, t));
        std::vector<SampleRecord> samples;
        samples.reserve(1800);
        for (int i = 0; i < 1800; ++i) samples.push_back(MakeSample(trial, i));
        bench.store->AppendChunk(trial, 0, samples, nullptr, 0);
        bench.store->Finish(trial, MakeOutcome(trial), 0, 0);
      }
    }
    bench.db.EndSession(session.id, SessionStatus::kComplete, "", {"bench", ""});
  }
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
  int run = 0;
  ExportSummary summary;
  for (auto _ : state) {
    summary = ExportStudy(bench.db, study.id, bench.dir / ("export-" + std::to_string(run++)));
  }
  state.counters["trials"] = static_cast<double>(summary.trials);
  state.counters["samples"] = static_cast<double>(summary.samples);
  state.counters["files"] = static_cast<double>(summary.files);
  state.counters["export_MB"] = static_cast<double>(summary.bytes) / 1e6;
  state.counters["db_MB"] =
      static_cast<double>(std::filesystem::file_size(bench.dir / "hsc.db")) / 1e6;
  state.counters["build_s"] = build_s;
}
BENCHMARK(BM_ExportWholeStudy)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
