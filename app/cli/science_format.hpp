#pragma once

// The science report written out: Markdown (readable as plain text too) and JSON, and the number
// format both the report and its skill-bin labels use.

#include <string>

namespace hsc::app::science {

struct ScienceReport;

/// The report as Markdown (readable as plain text too).
std::string FormatMarkdown(const ScienceReport& report);
/// The report's numbers as JSON.
std::string FormatJson(const ScienceReport& report);

/// A number as the report prints it: fixed decimals; with the default three, small values
/// (|v| < 0.1) get three significant digits instead; "–" when not finite.
std::string Num(double v, int decimals = 3);

}  // namespace hsc::app::science
