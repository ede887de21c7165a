#pragma once

// DeviceLink to a device loop running in this process (fast simulated studies, tests): the
// same DeviceHost code nact3d-device runs, without DDS. Lockstep steps run on the calling
// thread; in real time the loop free-runs on its own thread.

#include <memory>

#include "hsc/device/device_host.hpp"
#include "hsc/device/device_link.hpp"

namespace hsc::device {

class InProcessDeviceLink final : public DeviceLink {
 public:
  /// Builds the device (disabled) and, in real time, starts its loop thread.
  /// @throws std::invalid_argument for an invalid configuration or participant spec.
  explicit InProcessDeviceLink(const DeviceHostOptions& options);
  ~InProcessDeviceLink() override;
  InProcessDeviceLink(const InProcessDeviceLink&) = delete;
  InProcessDeviceLink& operator=(const InProcessDeviceLink&) = delete;

  bool lockstep() const override;
  LinkResult WaitForDevice(std::chrono::milliseconds timeout) override;
  ControlAck SendControl(const DeviceControl& control, std::chrono::milliseconds timeout) override;
  LinkResult Step(const FilterCommand& command, DeviceSampleBatch* reply,
                  std::chrono::milliseconds timeout) override;
  LinkResult SendCommand(const FilterCommand& command) override;
  void SendTaskState(const core::TaskState& state) override;
  bool SendHandleInput(const HandleInput& input) override;
  std::uint32_t TakeSamples(DeviceSampleBatch* batch) override;
  DeviceStatus Status() const override;
  LinkHealth Health() const override;

 private:
  std::unique_ptr<DeviceHost> host_;
  LinkHealth health_;
  std::uint64_t next_command_id_ = 0;
};

}  // namespace hsc::device
