#pragma once

// DeviceLink to a nact3d-device process over DDS (ARCHITECTURE §4). No DDS type in this header.

#include <memory>

#include "hsc/device/dds/dds_profile.hpp"
#include "hsc/device/device_link.hpp"

namespace hsc::device {

struct DdsDeviceLinkOptions {
  int domain_id = 0;
  DdsProfile profile = DefaultDdsProfile();
  TopicTiming timing;     ///< Must match the device's (liveliness lease).
  bool lockstep = false;  ///< The device's clock mode (nact3d-device --mode).
};

class DdsDeviceLink final : public DeviceLink {
 public:
  /// Creates the participant (through the participant factory) and the endpoints.
  /// @throws std::runtime_error / std::invalid_argument from the participant factory.
  explicit DdsDeviceLink(const DdsDeviceLinkOptions& options);
  ~DdsDeviceLink() override;
  DdsDeviceLink(const DdsDeviceLink&) = delete;
  DdsDeviceLink& operator=(const DdsDeviceLink&) = delete;

  bool lockstep() const override;
  LinkResult WaitForDevice(std::chrono::milliseconds timeout) override;
  ControlAck SendControl(const DeviceControl& control, std::chrono::milliseconds timeout) override;
  LinkResult Step(const FilterCommand& command, DeviceSampleBatch* reply,
                  std::chrono::milliseconds timeout) override;
  LinkResult SendCommand(const FilterCommand& command) override;
  void SendTaskState(const core::TaskState& state) override;
  /// Real time: handed to the sender thread (newest only); lockstep: written at once.
  bool SendHandleInput(const HandleInput& input) override;
  std::uint32_t TakeSamples(DeviceSampleBatch* batch) override;
  DeviceStatus Status() const override;
  LinkHealth Health() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hsc::device
