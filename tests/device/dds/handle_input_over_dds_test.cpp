// The person's input device over DDS as on the robot PC (device/README.md, "Human input"): the
// app's DdsDeviceLink publishes hsc_HandleInput, the real nact3d-device takes it into its loop's
// slot, and its mouse participant pushes the handle with the spring. Lockstep and real time, on
// the UDP-loopback test profile in a leased domain.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "device_process.hpp"
#include "hsc/device/human_input.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;
using namespace test_support;

constexpr milliseconds kHandleAckTimeout(3000);

DeviceControl HandleControl(ControlKind kind) {
  DeviceControl control;
  control.kind = kind;
  return control;
}

HandleInput Pointer(double pointer_m, std::uint64_t seq) {
  HandleInput input;
  input.seq = seq;
  input.present = true;
  input.pointer_m = pointer_m;
  return input;
}

class HandleInputOverDds : public testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    std::string why;
    device_ = StartDevice(GetParam() ? "lockstep" : "realtime", domain_.id(), kQuietWatchdog, &why,
                          {"--participant", "mouse:spring=200,damping=40"});
    ASSERT_NE(device_, nullptr) << why;
    link_ = std::make_unique<DdsDeviceLink>(TestLinkOptions(domain_.id(), GetParam()));
    ASSERT_EQ(link_->WaitForDevice(milliseconds(15000)), LinkResult::kOk);
    ASSERT_EQ(link_->SendControl(HandleControl(ControlKind::kEnable), kHandleAckTimeout).result,
              LinkResult::kOk);
  }
  void TearDown() override {
    link_.reset();
    if (device_) {
      const auto status = device_->Stop();
      EXPECT_TRUE(status.Succeeded()) << status.Describe() << "\n" << device_->Output();
    }
  }

  // Trial-mode periods until a sample's force is the spring's for a pointer at `pointer_m`
  // (within the arm's noise); returns that sample's force, or NaN after 10 s.
  double ForceWhenArrived(double pointer_m) {
    std::uint64_t input_seq = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < until) {
      link_->SendHandleInput(Pointer(pointer_m, ++input_seq));
      FilterCommand command;
      command.seq = ++seq_;
      command.mode = FilterMode::kTrial;
      command.trial_id = 1;
      DeviceSampleBatch batch;
      if (GetParam()) {
        command.ticks_to_advance = 16;
        if (link_->Step(command, &batch, milliseconds(3000)) != LinkResult::kOk) continue;
      } else {
        link_->SendCommand(command);
        std::this_thread::sleep_for(milliseconds(16));
        link_->TakeSamples(&batch);
      }
      for (std::uint32_t i = 0; i < batch.count; ++i) {
        const DeviceSample& s = batch.samples[i];
        const double spring = 200.0 * (pointer_m - s.measured_p_m) - 40.0 * s.v_mps;
        if (std::abs(s.force_n[0]) > 1.0 && std::abs(s.force_n[0] - spring) < 1.0) {
          return s.force_n[0];
        }
      }
    }
    return std::nan("");
  }

  hsc::test::DomainLease domain_;
  std::unique_ptr<hsc::test::ChildProcess> device_;
  std::unique_ptr<DeviceLink> link_;
  std::uint64_t seq_ = 0;
};

TEST_P(HandleInputOverDds, ThePointerReachesTheDeviceAndPullsTheHandleThroughTheSpring) {
  const double right = ForceWhenArrived(0.05);
  EXPECT_GT(right, 1.0) << device_->Output();
  // The pointer moved the other way: the newest reading wins.
  const double left = ForceWhenArrived(-0.05);
  EXPECT_LT(left, -1.0) << device_->Output();
}

INSTANTIATE_TEST_SUITE_P(Modes, HandleInputOverDds, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& info) {
                           return info.param ? "Lockstep" : "RealTime";
                         });

}  // namespace
}  // namespace hsc::device
