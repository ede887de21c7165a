#pragma once

// What the trial writer's tests share: a database with a running session, the row id of a
// trial once written, the messages the writer reports, and a database filled to its page limit.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_writer.hpp"
#include "hsc/tests/support/wait.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage::testing {

// The trial's database id once its row is written (the samples' values depend on it).
inline std::int64_t RowId(const TrialWriter& writer, TrialHandle trial) {
  EXPECT_TRUE(
      hsc::test::WaitUntil([&] { return writer.row(trial).state != TrialRow::State::kWaiting; },
                           std::chrono::seconds(10)));
  const TrialRow row = writer.row(trial);
  EXPECT_EQ(row.state, TrialRow::State::kWritten) << row.error;
  return row.id;
}

struct WriterSetup {
  explicit WriterSetup(const std::filesystem::path& path) : db(Database::Open(path)) {
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  }
  Database db;
  SessionRecord session;
};

// Messages the writer reports to the operator, collected from its thread.
struct Problems {
  std::function<void(const std::string&)> Sink() {
    return [this](const std::string& message) {
      std::lock_guard lock(mutex);
      messages.push_back(message);
    };
  }
  bool Contains(const std::string& text) {
    std::lock_guard lock(mutex);
    return std::any_of(messages.begin(), messages.end(),
                       [&](const std::string& m) { return m.find(text) != std::string::npos; });
  }
  std::mutex mutex;
  std::vector<std::string> messages;
};

// Fills the database to a page limit for both connections, down to the last trial row that fits,
// so that the writer's next trial row finds the disk full. The filler trials stay `running`.
inline void FillTheDisk(WriterSetup& setup, TrialWriter& writer) {
  const std::int64_t pages = setup.db.connection().QueryInt("PRAGMA page_count");
  setup.db.SetMaxPageCount(pages);
  writer.SetMaxPageCount(pages);
  int number = 100;
  for (const std::size_t padding : {2000u, 200u, 0u}) {
    for (int i = 0; i < 10000; ++i) {
      TrialRecord filler = MakeTrial(setup.session.id, 9, ++number);
      filler.assistance += std::string(padding, 'x');
      try {
        setup.db.BeginTrial(filler);
      } catch (const DiskFullError&) {
        break;
      }
    }
  }
}

}  // namespace hsc::storage::testing
