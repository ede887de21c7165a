#pragma once

// `hsc station --db FILE`: the operator station's window (station_window.hpp).

#include <atomic>

#include "hsc/app/cli/command_line.hpp"
#include "hsc/app/station/station_window.hpp"

namespace hsc::app::station {

/// Opens the window on the station database and runs until it is closed, or until `interrupted`
/// (SIGINT, SIGTERM) is set: then a running session is stopped as `hsc session run` stops on a
/// signal, without a question, and the window closes. @throws CommandError when the database is
/// not a station's or no display can be reached (before any window).
int RunStation(const StationOptions& options, const std::atomic<bool>* interrupted = nullptr);

SubCommand AddStationCommand(CLI::App& app, const std::atomic<bool>* interrupted);

}  // namespace hsc::app::station
