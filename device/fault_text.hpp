#pragma once

// The words for the device's fault bits (messages.hpp FaultBit): what the operator console,
// the device process's own report and the data dictionary say. Not for the loop itself (these
// allocate); the loop reports bits and, for latched faults, a reason of its own.

#include <cstdint>
#include <string>

namespace hsc::device {

/// The text of one fault bit ("force clamped to the force limit (momentary)", …); "unknown
/// fault bit" for a bit no FaultBit names.
const char* FaultName(std::uint32_t bit);

/// Every bit set in `bits`, lowest first, joined by "; " ("" for kFaultNone).
std::string DescribeFaults(std::uint32_t bits);

}  // namespace hsc::device
