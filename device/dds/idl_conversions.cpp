#include "hsc/device/dds/idl_conversions.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace hsc::device {
namespace {

constexpr std::uint8_t kMaxDeviceMode = static_cast<std::uint8_t>(DeviceMode::kSafeHold);
constexpr std::uint8_t kMaxFilterMode = static_cast<std::uint8_t>(FilterMode::kRehome);
constexpr std::uint8_t kMaxFilterAction = static_cast<std::uint8_t>(core::FilterAction::kReplace);
constexpr std::uint8_t kMaxControlKind = static_cast<std::uint8_t>(ControlKind::kSetWorkspace);

template <std::size_t N, std::size_t M>
void CopyText(const std::array<char, N>& in, eprosima::fastrtps::fixed_string<M>& out) {
  static_assert(M + 1 >= N, "the IDL string bound must hold the plain array");
  // Through a terminated copy and operator=: Fast DDS 2.9's fixed_string::assign(ptr, n) does
  // not terminate, so a shorter text after a longer one would leave the longer one's tail on the
  // wire (its serializer writes up to the terminator).
  std::array<char, N + 1> terminated{};
  std::memcpy(terminated.data(), in.data(), std::min(strnlen(in.data(), N), M));
  out = terminated.data();
}

template <std::size_t M, std::size_t N>
void CopyText(const eprosima::fastrtps::fixed_string<M>& in, std::array<char, N>& out) {
  out.fill('\0');
  const std::size_t length = std::min(in.size(), N - 1);
  std::memcpy(out.data(), in.c_str(), length);
}

}  // namespace

std::string_view Describe(WireError error) {
  switch (error) {
    case WireError::kOk:
      return "ok";
    case WireError::kBadEnum:
      return "unknown enumeration value";
    case WireError::kTooManySamples:
      return "more samples than a batch holds";
  }
  return "unknown wire error";
}

bool IsKnownControlKind(std::uint8_t kind) {
  return kind <= kMaxControlKind;
}

void ToIdl(const core::TaskState& in, idl::TaskState& out) {
  out.trial_time_s(in.trial_time_s);
  for (int i = 0; i < 4; ++i) out.x()[static_cast<std::size_t>(i)] = in.x(i);
}

void ToIdl(const DeviceSample& in, idl::DeviceSample& out) {
  out.tick(in.tick);
  out.time_s(in.time_s);
  out.p_m(in.p_m);
  out.v_mps(in.v_mps);
  out.a_mps2(in.a_mps2);
  out.measured_p_m(in.measured_p_m);
  out.force_n(in.force_n);
  out.cart_pos_m(in.cart_pos_m);
  out.cart_vel_mps(in.cart_vel_mps);
  out.cart_acc_mps2(in.cart_acc_mps2);
  out.u_user_mps2(in.u_user_mps2);
  out.accepted(in.accepted);
  out.mode(static_cast<std::uint8_t>(in.mode));
  out.filter_mode(static_cast<std::uint8_t>(in.filter_mode));
  out.rehome_done(in.rehome_done);
  out.faults(in.faults);
  out.command_seq(in.command_seq);
}

void ToIdl(const DeviceSampleBatch& in, idl::DeviceSamples& out) {
  out.seq(in.seq);
  out.incarnation_id(in.incarnation_id);
  const std::size_t count = std::min<std::size_t>(in.count, kMaxSamplesPerBatch);
  out.samples().resize(count);
  for (std::size_t i = 0; i < count; ++i) ToIdl(in.samples[i], out.samples()[i]);
}

void ToIdl(const FilterCommand& in, idl::FilterCommand& out) {
  out.seq(in.seq);
  out.mode(static_cast<std::uint8_t>(in.mode));
  out.trial_id(in.trial_id);
  out.action(static_cast<std::uint8_t>(in.action));
  out.u_applied_mps2(in.u_applied_mps2);
  out.ticks_to_advance(in.ticks_to_advance);
  ToIdl(in.task_state, out.task_state());
}

void ToIdl(const DeviceControl& in, idl::DeviceControl& out) {
  out.command_id(in.command_id);
  out.kind(static_cast<std::uint8_t>(in.kind));
  out.inertia_kg(in.inertia_kg);
  out.limits().x_min_m(in.limits.x_min_m);
  out.limits().x_max_m(in.limits.x_max_m);
  out.limits().max_speed_mps(in.limits.max_speed_mps);
  out.limits().max_force_n(in.limits.max_force_n);
  CopyText(in.participant_spec, out.participant_spec());
  out.arm_mass_kg(in.arm_mass_kg);
  out.shoulder_m(in.shoulder_m);
}

void ToIdl(const DeviceStatus& in, idl::DeviceStatus& out) {
  out.incarnation_id(in.incarnation_id);
  out.mode(static_cast<std::uint8_t>(in.mode));
  out.latched_faults(in.latched_faults);
  out.last_acked_command_id(in.last_acked_command_id);
  out.last_command_ok(in.last_command_ok);
  CopyText(in.last_command_reason, out.last_command_reason());
  out.ticks(in.ticks);
  out.overruns(in.overruns);
  out.period_error_p50_s(in.period_error_p50_s);
  out.period_error_p99_s(in.period_error_p99_s);
  out.period_error_max_s(in.period_error_max_s);
  out.sched_fifo_granted(in.sched_fifo_granted);
  out.mlockall_granted(in.mlockall_granted);
  out.commands_ignored(in.commands_ignored);
  out.sensor_faults(in.sensor_faults);
  CopyText(in.fault_reason, out.fault_reason());
  out.samples_dropped(in.samples_dropped);
  out.arm_mass_kg(in.arm_mass_kg);
  out.inertia_kg(in.inertia_kg);
  out.shoulder_m(in.shoulder_m);
  out.limits().x_min_m(in.limits.x_min_m);
  out.limits().x_max_m(in.limits.x_max_m);
  out.limits().max_speed_mps(in.limits.max_speed_mps);
  out.limits().max_force_n(in.limits.max_force_n);
  out.zero_count(in.zero_count);
  out.zero_ticks_left(in.zero_ticks_left);
  out.force_offset_n(in.force_offset_n);
}

void FromIdl(const idl::TaskState& in, core::TaskState& out) {
  out.trial_time_s = in.trial_time_s();
  for (int i = 0; i < 4; ++i) out.x(i) = in.x()[static_cast<std::size_t>(i)];
}

WireError FromIdl(const idl::DeviceSample& in, DeviceSample& out) {
  if (in.mode() > kMaxDeviceMode || in.filter_mode() > kMaxFilterMode) return WireError::kBadEnum;
  out.tick = in.tick();
  out.time_s = in.time_s();
  out.p_m = in.p_m();
  out.v_mps = in.v_mps();
  out.a_mps2 = in.a_mps2();
  out.measured_p_m = in.measured_p_m();
  out.force_n = in.force_n();
  out.cart_pos_m = in.cart_pos_m();
  out.cart_vel_mps = in.cart_vel_mps();
  out.cart_acc_mps2 = in.cart_acc_mps2();
  out.u_user_mps2 = in.u_user_mps2();
  out.accepted = in.accepted();
  out.mode = static_cast<DeviceMode>(in.mode());
  out.filter_mode = static_cast<FilterMode>(in.filter_mode());
  out.rehome_done = in.rehome_done();
  out.faults = in.faults();
  out.command_seq = in.command_seq();
  return WireError::kOk;
}

WireError FromIdl(const idl::DeviceSamples& in, DeviceSampleBatch& out) {
  if (in.samples().size() > static_cast<std::size_t>(kMaxSamplesPerBatch)) {
    return WireError::kTooManySamples;
  }
  out.seq = in.seq();
  out.incarnation_id = in.incarnation_id();
  out.count = static_cast<std::uint32_t>(in.samples().size());
  for (std::size_t i = 0; i < in.samples().size(); ++i) {
    const WireError error = FromIdl(in.samples()[i], out.samples[i]);
    if (error != WireError::kOk) return error;
  }
  return WireError::kOk;
}

WireError FromIdl(const idl::FilterCommand& in, FilterCommand& out) {
  if (in.mode() > kMaxFilterMode || in.action() > kMaxFilterAction) return WireError::kBadEnum;
  out.seq = in.seq();
  out.mode = static_cast<FilterMode>(in.mode());
  out.trial_id = in.trial_id();
  out.action = static_cast<core::FilterAction>(in.action());
  out.u_applied_mps2 = in.u_applied_mps2();
  out.ticks_to_advance = in.ticks_to_advance();
  FromIdl(in.task_state(), out.task_state);
  return WireError::kOk;
}

WireError FromIdl(const idl::DeviceControl& in, DeviceControl& out) {
  out.command_id = in.command_id();
  out.kind = static_cast<ControlKind>(in.kind());
  out.inertia_kg = in.inertia_kg();
  out.limits.x_min_m = in.limits().x_min_m();
  out.limits.x_max_m = in.limits().x_max_m();
  out.limits.max_speed_mps = in.limits().max_speed_mps();
  out.limits.max_force_n = in.limits().max_force_n();
  CopyText(in.participant_spec(), out.participant_spec);
  out.arm_mass_kg = in.arm_mass_kg();
  out.shoulder_m = in.shoulder_m();
  return WireError::kOk;
}

WireError FromIdl(const idl::DeviceStatus& in, DeviceStatus& out) {
  if (in.mode() > kMaxDeviceMode) return WireError::kBadEnum;
  out.incarnation_id = in.incarnation_id();
  out.mode = static_cast<DeviceMode>(in.mode());
  out.latched_faults = in.latched_faults();
  out.last_acked_command_id = in.last_acked_command_id();
  out.last_command_ok = in.last_command_ok();
  CopyText(in.last_command_reason(), out.last_command_reason);
  out.ticks = in.ticks();
  out.overruns = in.overruns();
  out.period_error_p50_s = in.period_error_p50_s();
  out.period_error_p99_s = in.period_error_p99_s();
  out.period_error_max_s = in.period_error_max_s();
  out.sched_fifo_granted = in.sched_fifo_granted();
  out.mlockall_granted = in.mlockall_granted();
  out.commands_ignored = in.commands_ignored();
  out.sensor_faults = in.sensor_faults();
  CopyText(in.fault_reason(), out.fault_reason);
  out.samples_dropped = in.samples_dropped();
  out.arm_mass_kg = in.arm_mass_kg();
  out.inertia_kg = in.inertia_kg();
  out.shoulder_m = in.shoulder_m();
  out.limits.x_min_m = in.limits().x_min_m();
  out.limits.x_max_m = in.limits().x_max_m();
  out.limits.max_speed_mps = in.limits().max_speed_mps();
  out.limits.max_force_n = in.limits().max_force_n();
  out.zero_count = in.zero_count();
  out.zero_ticks_left = in.zero_ticks_left();
  out.force_offset_n = in.force_offset_n();
  return WireError::kOk;
}

void ToIdl(const HandleInput& in, idl::HandleInput& out) {
  out.seq(in.seq);
  out.present(in.present);
  out.pointer_m(in.pointer_m);
  out.axis(in.axis);
  out.read_ns(in.read_ns);
}

void FromIdl(const idl::HandleInput& in, HandleInput& out) {
  out.seq = in.seq();
  out.present = in.present();
  out.pointer_m = in.pointer_m();
  out.axis = in.axis();
  out.read_ns = in.read_ns();
}

}  // namespace hsc::device
