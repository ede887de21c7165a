#pragma once

// Conversions between the plain messages (hsc/device/messages.hpp) and the fastddsgen types.
// Internal to device/dds: this header includes generated code, so only device/dds sources and
// their tests include it. Every function is allocation-free except where a generated type owns
// a std::vector (DeviceSamples::samples), which reuses its capacity once reserved.

#include <string_view>

#include "device_topics.h"
#include "hsc/device/human_input.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::device {

/// Why a message from the wire was refused (kOk when it was not).
enum class WireError {
  kOk = 0,
  kBadEnum,         ///< An enumeration octet outside the plain enum's values.
  kTooManySamples,  ///< A DeviceSamples batch longer than kMaxSamplesPerBatch.
};

/// Text for a WireError ("ok", "unknown enumeration value", …).
std::string_view Describe(WireError error);

void ToIdl(const core::TaskState& in, idl::TaskState& out);
void ToIdl(const DeviceSample& in, idl::DeviceSample& out);
/// Fills `out` with the first `in.count` samples (reusing its vector's capacity).
void ToIdl(const DeviceSampleBatch& in, idl::DeviceSamples& out);
void ToIdl(const FilterCommand& in, idl::FilterCommand& out);
void ToIdl(const DeviceControl& in, idl::DeviceControl& out);
void ToIdl(const DeviceStatus& in, idl::DeviceStatus& out);
void ToIdl(const HandleInput& in, idl::HandleInput& out);

void FromIdl(const idl::TaskState& in, core::TaskState& out);
WireError FromIdl(const idl::DeviceSample& in, DeviceSample& out);
WireError FromIdl(const idl::DeviceSamples& in, DeviceSampleBatch& out);
WireError FromIdl(const idl::FilterCommand& in, FilterCommand& out);
/// An unknown command kind is not a wire error: it is passed through as its numeric value so
/// that the device refuses it with a reason and acknowledges its id (see IsKnownControlKind).
WireError FromIdl(const idl::DeviceControl& in, DeviceControl& out);
WireError FromIdl(const idl::DeviceStatus& in, DeviceStatus& out);
/// Any value passes: the participant model judges what it reads (a non-finite value is no push).
void FromIdl(const idl::HandleInput& in, HandleInput& out);

/// Whether `kind` is one of the ControlKind values.
bool IsKnownControlKind(std::uint8_t kind);

}  // namespace hsc::device
