#include "hsc/app/station/station_command.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <fstream>
#include <optional>
#include <string>

#include "hsc/app/cli/station.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"

namespace hsc::app::station {
namespace {

// Sets an environment variable (or removes it) for the scope, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = getenv(name)) old_ = old;
    if (value == nullptr) {
      unsetenv(name);
    } else {
      setenv(name, value, 1);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string ErrorOf(const StationOptions& options) {
  try {
    RunStation(options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(StationCommand, AFileThatIsNotAStationsDatabaseIsRefusedWithTheCommandLinesWords) {
  hsc::test::TempDir dir("hsc-station-command");
  const std::string notes = (dir / "notes.txt").string();
  std::ofstream(notes) << "not a database\n";
  std::string expected;
  try {
    OpenStation(notes, "hsc station");
  } catch (const std::exception& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(ErrorOf({notes, "operator", "", {}}), expected);
}

TEST(StationCommand, NoScreenToOpenTheWindowOnIsSaidInWordsBeforeAnyWindow) {
  app::test::Station station;
  const ScopedEnv platform("QT_QPA_PLATFORM", nullptr);
  const ScopedEnv display("DISPLAY", nullptr);
  const ScopedEnv wayland("WAYLAND_DISPLAY", nullptr);
  const std::string error = ErrorOf({station.db, "operator", "", {}});
  EXPECT_NE(error.find("needs a screen: DISPLAY is not set"), std::string::npos) << error;
}

TEST(StationCommand, ASignalClosesTheWindowAndTheCommandEnds) {
  app::test::Station station;
  const std::atomic<bool> interrupted{true};
  EXPECT_EQ(RunStation({station.db, "operator", "", {}}, &interrupted), 0);
}

}  // namespace
}  // namespace hsc::app::station
