#include "hsc/app/station/station_command.hpp"

#include <CLI/CLI.hpp>
#include <QApplication>
#include <QTimer>
#include <cstdlib>
#include <memory>
#include <optional>

#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/station.hpp"

namespace hsc::app::station {

int RunStation(const StationOptions& options, const std::atomic<bool>* interrupted) {
  // What would make the window useless is said in words before it opens: a file that is not a
  // station's database (OpenStation's own message), no display to open it on.
  { OpenStation(options.db_path, "hsc station"); }
  const char* platform = std::getenv("QT_QPA_PLATFORM");
  if ((platform == nullptr || *platform == '\0') && std::getenv("DISPLAY") == nullptr &&
      std::getenv("WAYLAND_DISPLAY") == nullptr) {
    throw CommandError(
        "hsc station needs a screen: DISPLAY is not set (run it on the station's desktop, or "
        "under xvfb-run)");
  }
  static int argc = 1;
  static char name[] = "hsc";
  static char* argv[] = {name, nullptr};
  // One application per process (a test's own, when it has one).
  std::optional<QApplication> application;
  if (QApplication::instance() == nullptr) application.emplace(argc, argv);
  StationWindow window(options);
  window.show();
  QTimer signals_seen;
  QObject::connect(&signals_seen, &QTimer::timeout, &window, [&window, interrupted] {
    if (interrupted == nullptr || !interrupted->load()) return;
    window.session_page().StopAndWait();
    window.close();
  });
  signals_seen.start(100);
  return QApplication::exec();
}

SubCommand AddStationCommand(CLI::App& app, const std::atomic<bool>* interrupted) {
  auto options = std::make_shared<StationOptions>();
  CLI::App* command =
      app.add_subcommand("station", "the operator station: the clinic's day in one window");
  command->add_option("--db", options->db_path, "station database")->required();
  command->add_option("--operator", options->operator_name, "who operates the station");
  command->add_option("--station", options->station,
                      "the station's name stored with each session (default: the host name)");
  AddDeviceOptions(command, options->device);
  return {command, [options, interrupted](std::ostream& /*out*/) {
            return RunStation(*options, interrupted);
          }};
}

}  // namespace hsc::app::station
