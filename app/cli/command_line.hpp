#pragma once

// The sub-commands of `hsc` on its CLI11 command line, each added by a function of its own that
// binds its options and returns what runs it once parsed (ARCHITECTURE §8).

#include <atomic>
#include <functional>
#include <ostream>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace hsc::app {

struct SessionRunOptions;

/// A sub-command on the command line: `parsed` is the (sub-)command whose parse selects it,
/// `run` runs it with the parsed options and returns the exit code.
struct SubCommand {
  CLI::App* parsed = nullptr;
  std::function<int(std::ostream& out)> run;
};

SubCommand AddInitCommand(CLI::App& app);
SubCommand AddAllocationCommand(CLI::App& app);
SubCommand AddStudyCommand(CLI::App& app);
SubCommand AddEnrollCommand(CLI::App& app);
SubCommand AddWithdrawCommand(CLI::App& app);
SubCommand AddScheduleCommand(CLI::App& app);
SubCommand AddNoteCommand(CLI::App& app);
/// `session run` and `session resume`; a signal sets `interrupted`.
SubCommand AddSessionCommand(CLI::App& app, const std::atomic<bool>* interrupted);
/// The options of `session run` that say which device a session runs on and who is at its
/// handle (--device, --spawn-device, --domain, --profile, --participant-profile, --site,
/// --clock, --participant-model, --arm, --liveliness-lease-ms), bound to `session`; `hsc
/// station` takes the same ones as its Session form's starting values.
void AddDeviceOptions(CLI::App* command, SessionRunOptions& session);
SubCommand AddExportCommand(CLI::App& app);
/// `report`, and `report --science`.
SubCommand AddReportCommand(CLI::App& app);
SubCommand AddTaskDemoCommand(CLI::App& app);
SubCommand AddPlayCommand(CLI::App& app, const std::atomic<bool>* interrupted);
SubCommand AddDemoCommand(CLI::App& app, const std::atomic<bool>* interrupted);
SubCommand AddCheckTimingCommand(CLI::App& app, const std::atomic<bool>* interrupted);
/// `dds-echo`, not listed in --help: check-timing starts it.
SubCommand AddDdsEchoCommand(CLI::App& app, const std::atomic<bool>* interrupted);
SubCommand AddSimulateCommand(CLI::App& app, const std::atomic<bool>* interrupted);

/// Every sub-command of `hsc`, added in the order `hsc --help` lists them.
std::vector<SubCommand> AddSubCommands(CLI::App& app, const std::atomic<bool>* interrupted);

}  // namespace hsc::app
