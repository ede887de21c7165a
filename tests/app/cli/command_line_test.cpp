#include "hsc/app/cli/command_line.hpp"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <string>
#include <utility>
#include <vector>

namespace hsc::app {
namespace {

// Every sub-command of hsc, as main() adds them; nothing runs.
struct CommandLine {
  CLI::App app{"hsc"};
  std::atomic<bool> interrupted{false};
  std::vector<SubCommand> commands = AddSubCommands(app, &interrupted);

  // The name of the one command whose parse selects it after parsing `args`.
  std::string Selected(std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse
    app.parse(args);
    std::string selected;
    for (const SubCommand& c : commands) {
      if (c.parsed->parsed()) selected += (selected.empty() ? "" : ",") + c.parsed->get_name();
    }
    return selected;
  }
};

TEST(CommandLine, TheSubCommandsAreListedInTheOrderOfHelp) {
  CommandLine line;
  std::vector<std::string> names;
  for (const CLI::App* sub :
       std::as_const(line.app).get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  EXPECT_EQ(names, (std::vector<std::string>{"init", "allocation", "study", "enroll", "withdraw",
                                             "schedule", "note", "session", "export", "report",
                                             "task-demo", "play", "demo", "check-timing",
                                             "dds-echo", "simulate", "site"}));
  EXPECT_EQ(line.app.get_subcommand("dds-echo")->get_group(), "") << "not listed in --help";
}

TEST(CommandLine, EachCommandLineSelectsExactlyItsCommand) {
  EXPECT_EQ(CommandLine().Selected({"note", "--db", "a.db", "--code", "P1", "a note"}), "note");
  EXPECT_EQ(CommandLine().Selected({"withdraw", "--db", "a.db", "--code", "P1", "--reason", "r"}),
            "withdraw");
  EXPECT_EQ(CommandLine().Selected({"allocation", "generate", "--protocol", "p.json", "--seed", "1",
                                    "--size", "4", "--out", "t.csv"}),
            "generate");
  EXPECT_EQ(CommandLine().Selected({"session", "resume", "--db", "a.db", "--code", "P1"}),
            "session");
  EXPECT_EQ(CommandLine().Selected({"report", "--db", "a.db", "--out", "r", "--science"}),
            "report");
}

TEST(CommandLine, RequiredOptionsAndCheckedValuesAreRefusedByTheParser) {
  EXPECT_THROW(CommandLine().Selected({"withdraw", "--db", "a.db", "--code", "P1"}),
               CLI::RequiredError);
  EXPECT_THROW(
      CommandLine().Selected({"session", "run", "--db", "a.db", "--code", "P1", "--device", "usb"}),
      CLI::ValidationError);
  EXPECT_THROW(CommandLine().Selected({"enroll", "--db", "a.db", "--code", "P1", "--sex", "F",
                                       "--age", "30", "--handedness", "right", "--consent-version",
                                       "v1", "--cognitive-impairment", "maybe"}),
               CLI::ValidationError);
}

}  // namespace
}  // namespace hsc::app
