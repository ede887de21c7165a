#include "hsc/app/station/station_command.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <vector>

#include <atomic>
#include <fstream>
#include <optional>
#include <string>

#include "hsc/app/cli/command_line.hpp"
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

// What parsing `args` on a command line of `add`'s command says; empty when it parses.
std::string ParseError(SubCommand (*add)(CLI::App&, const std::atomic<bool>*),
                       std::vector<std::string> args) {
  CLI::App app("hsc");
  // Kept while parsing: it holds the options the parse writes to.
  const SubCommand command = add(app, nullptr);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return {};
}

TEST(StationCommand, TheDeviceOptionsAreSessionRunsOwnWithItsChecksAndMessages) {
  const std::vector<std::string> session = {"session", "run", "--db", "x.db", "--code", "P01"};
  const std::vector<std::string> station = {"station", "--db", "x.db"};
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"--domain", "233"},
                                             {"--device", "usb"},
                                             {"--clock", "fast"},
                                             {"--liveliness-lease-ms", "5"},
                                             {"--site", "s", "--spawn-device"}}) {
    std::vector<std::string> a = session;
    std::vector<std::string> b = station;
    a.insert(a.end(), bad.begin(), bad.end());
    b.insert(b.end(), bad.begin(), bad.end());
    const std::string expected = ParseError(&AddSessionCommand, a);
    ASSERT_FALSE(expected.empty()) << bad[0];
    EXPECT_EQ(ParseError(&AddStationCommand, b), expected);
  }
  std::vector<std::string> good = station;
  for (const char* arg : {"--device", "dds", "--spawn-device", "--domain", "7", "--profile",
                          "p.xml", "--clock", "lockstep", "--arm", "mouse"}) {
    good.emplace_back(arg);
  }
  EXPECT_EQ(ParseError(&AddStationCommand, good), "");
}

// `--arm` is written once (AddDeviceOptions) and true for both: `session run` shows the
// participant in its --display window, the station in its own participant window.
TEST(StationCommand, TheArmOptionSaysWhereThePersonWatchesForBothCommands) {
  CLI::App app("hsc");
  // Kept while asked: they hold the options.
  const SubCommand station = AddStationCommand(app, nullptr);
  const SubCommand session = AddSessionCommand(app, nullptr);
  const std::string at_station =
      app.get_subcommand("station")->get_option("--arm")->get_description();
  const std::string at_session =
      app.get_subcommand("session")->get_subcommand("run")->get_option("--arm")->get_description();
  EXPECT_EQ(at_station, at_session);
  EXPECT_NE(at_station.find("session run needs --display window"), std::string::npos) << at_station;
  EXPECT_NE(at_station.find("hsc station opens its own"), std::string::npos) << at_station;
}

}  // namespace
}  // namespace hsc::app::station
