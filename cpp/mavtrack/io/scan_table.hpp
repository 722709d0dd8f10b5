// Livox scan tables (the `scan_mode/<model>.csv` files of Livox's simulation plugin): one row per
// shot in firing order, read into the unit beam directions that drive a ScanPattern.
//
// Format: a header line `Time/s,Azimuth/deg,Zenith/deg`, then one row per shot: a running shot
// index (the first column; not used, shots are taken in row order), the azimuth in degrees
// counter-clockwise from the sensor's +x axis (0..360) and the zenith angle in degrees from its +z
// axis (0..180; elevation = 90 - zenith). Blank lines are skipped. Errors throw InputError naming
// the file and the line.
#pragma once

#include <filesystem>
#include <istream>
#include <memory>
#include <string>

#include "mavtrack/sim/scan_pattern.hpp"

namespace mavtrack {

/// The header line of a Livox scan table.
inline constexpr const char* kScanTableHeader = "Time/s,Azimuth/deg,Zenith/deg";

/// Reads a scan table; `source_name` names the input in error messages.
ScanPattern::Table parse_scan_table(std::istream& in, const std::string& source_name);
/// Reads a scan table file.
std::shared_ptr<const ScanPattern::Table> load_scan_table(const std::filesystem::path& path);

}  // namespace mavtrack
