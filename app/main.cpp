// hsc: the operator application of HSC Trainer. Every sub-command has --help; exit code 0 on
// success, 1 with a message naming what was wrong, 3 when a session ended early, 4 when trials
// ran that could not be stored (a full disk).

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <iostream>
#include <vector>

#include "hsc/app/cli/command_line.hpp"
#include "hsc/app/station/station_command.hpp"

namespace {

std::atomic<bool> g_interrupted{false};

void OnSignal(int /*signal*/) {
  g_interrupted.store(true);
}

void InstallSignalHandlers() {
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hsc::app;
  CLI::App app{"HSC Trainer: robot-mediated motor training with hybrid shared control"};
  app.require_subcommand(1);
  app.set_version_flag("--version", HSC_SOFTWARE_VERSION);

  std::vector<SubCommand> commands = AddSubCommands(app, &g_interrupted);
  commands.push_back(hsc::app::station::AddStationCommand(app, &g_interrupted));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a bad command line exits 1 like every other error
    // (CLI11's own codes, 104, 105 …, are not ours).
    return app.exit(e) == 0 ? 0 : 1;
  }

  int code = 0;
  try {
    InstallSignalHandlers();
    std::ostream& out = std::cout;
    for (const SubCommand& command : commands) {
      if (!command.parsed->parsed()) continue;
      code = command.run(out);
      break;
    }
  } catch (const std::exception& e) {
    std::cerr << "hsc: error: " << e.what() << "\n";
    return 1;
  }
  return code;
}
