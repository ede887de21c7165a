// A program that uses the database as the operator app would, for the storage tests:
//   storage_probe hold <db>              open it for a session and wait (prints "holding")
//   storage_probe write <db> <complete>  write <complete> whole trials, then one more at real-time
//                                        pace, printing "handed <filter> <device>" as it goes,
//                                        until it is killed
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "hsc/storage/database.hpp"
#include "hsc/storage/trial_writer.hpp"
#include "storage_fixture.hpp"

namespace {

using namespace hsc::storage;
using namespace hsc::storage::testing;

int Hold(const std::string& path) {
  Database db = Database::Open(path, {.program = "storage_probe"});
  std::printf("holding\n");
  std::fflush(stdout);
  for (int i = 0; i < 600; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}

// The trial's database id (the samples' values depend on it): waits for its row.
std::int64_t RowId(const TrialWriter& writer, TrialHandle trial) {
  for (int i = 0; i < 10000; ++i) {
    const TrialRow row = writer.row(trial);
    if (row.state == TrialRow::State::kWritten) return row.id;
    if (row.state == TrialRow::State::kRefused) throw std::runtime_error(row.error);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  throw std::runtime_error("the trial row was not written within 10 s");
}

int Write(const std::string& path, int complete) {
  Database db = Database::Open(path, {.program = "storage_probe"});
  const StudyRecord study = MakeStudy(db);
  const ParticipantRecord participant = MakeParticipant(db, study.id, "P001");
  const SessionRecord session = MakeSession(db, participant.id);
  TrialWriter writer(db);
  for (int t = 1; t <= complete; ++t) {
    const TrialHandle trial = writer.BeginTrial(MakeTrial(session.id, 1, t));
    const std::int64_t id = RowId(writer, trial);
    for (int i = 0; i < 120; ++i) {
      writer.PushSample(trial, MakeSample(id, i));
      for (int d = 0; d < 17; ++d) {
        writer.PushDeviceSample(trial, MakeDeviceSample(id, i * 17 + d));
      }
      if (i % 32 == 31) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    writer.EndTrial(trial, MakeOutcome(id));
  }
  if (!writer.Flush(std::chrono::seconds(10))) {
    std::printf("flush failed: %s\n", writer.stats().last_error.c_str());
    return 1;
  }
  std::printf("completed %d\n", complete);
  const TrialHandle trial = writer.BeginTrial(MakeTrial(session.id, 1, complete + 1));
  const std::int64_t id = RowId(writer, trial);
  std::printf("running %lld\n", static_cast<long long>(id));
  std::fflush(stdout);
  // 60 Hz filter ticks, each with its 1 kHz device batch, paced in real time.
  std::int64_t filter = 0;
  std::int64_t device = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 60 * 120; ++i) {
    if (writer.PushSample(trial, MakeSample(id, i))) ++filter;
    for (int d = 0; d < 17; ++d) {
      if (writer.PushDeviceSample(trial, MakeDeviceSample(id, i * 17 + d))) ++device;
    }
    std::printf("handed %lld %lld\n", static_cast<long long>(filter),
                static_cast<long long>(device));
    std::fflush(stdout);
    next += std::chrono::microseconds(16667);
    std::this_thread::sleep_until(next);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "hold") return Hold(argv[2]);
    if (argc == 4 && std::string(argv[1]) == "write") return Write(argv[2], std::atoi(argv[3]));
    std::fprintf(stderr, "usage: storage_probe hold <db> | write <db> <complete trials>\n");
    return 2;
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 1;
  }
}
