#pragma once

// `hsc station --db FILE`: the operator station's window (station_window.hpp).

#include "hsc/app/cli/command_line.hpp"
#include "hsc/app/station/station_window.hpp"

namespace hsc::app::station {

/// Opens the window on the station database and runs until it is closed. @throws CommandError
/// when the database is not a station's or no display can be reached (before any window).
int RunStation(const StationOptions& options);

SubCommand AddStationCommand(CLI::App& app);

}  // namespace hsc::app::station
