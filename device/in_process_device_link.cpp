#include "hsc/device/in_process_device_link.hpp"

#include <thread>

namespace hsc::device {

InProcessDeviceLink::InProcessDeviceLink(const DeviceHostOptions& options)
    : host_(std::make_unique<DeviceHost>(options, NewIncarnationId())) {
  health_.connected = true;
  health_.incarnation_id = host_->incarnation_id();
  health_.incarnations_seen = 1;
  host_->Start();
}

InProcessDeviceLink::~InProcessDeviceLink() {
  host_->Stop();
}

bool InProcessDeviceLink::lockstep() const {
  return host_->lockstep();
}

LinkResult InProcessDeviceLink::WaitForDevice(std::chrono::milliseconds) {
  return LinkResult::kOk;
}

ControlAck InProcessDeviceLink::SendControl(const DeviceControl& control,
                                            std::chrono::milliseconds timeout) {
  ControlAck ack;
  ack.command_id = ++next_command_id_;
  DeviceControl sent = control;
  sent.command_id = ack.command_id;
  if (!host_->PostControl(sent)) return ack;  // queue full: as if lost
  // Lockstep applies it at once; real time at the loop's next tick.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const DeviceStatus status = host_->Status();
    if (status.last_acked_command_id == ack.command_id) {
      ack.result = status.last_command_ok ? LinkResult::kOk : LinkResult::kRefused;
      ack.reason = status.last_command_reason;
      return ack;
    }
    if (std::chrono::steady_clock::now() >= deadline) return ack;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

LinkResult InProcessDeviceLink::Step(const FilterCommand& command, DeviceSampleBatch* reply,
                                     std::chrono::milliseconds) {
  if (!host_->lockstep()) return LinkResult::kWrongMode;
  ++health_.commands_sent;
  return host_->Lockstep(command, reply).applied ? LinkResult::kOk : LinkResult::kIgnored;
}

LinkResult InProcessDeviceLink::SendCommand(const FilterCommand& command) {
  if (host_->lockstep()) return LinkResult::kWrongMode;
  ++health_.commands_sent;
  host_->PostFilterCommand(command);
  return LinkResult::kOk;
}

void InProcessDeviceLink::SendTaskState(const core::TaskState& state) {
  host_->PostTaskState(state);
}

std::uint32_t InProcessDeviceLink::TakeSamples(DeviceSampleBatch* batch) {
  return host_->CollectSamples(batch);
}

DeviceStatus InProcessDeviceLink::Status() const {
  return host_->Status();
}

LinkHealth InProcessDeviceLink::Health() const {
  return health_;
}

bool InProcessDeviceLink::SendHandleInput(const HandleInput& input) {
  host_->PostHandleInput(input);
  return true;
}

}  // namespace hsc::device
