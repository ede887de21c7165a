// The set-up walk-through (app/session/session_runner_setup.cpp) against the real nact3d-device
// in lockstep over DDS: a whole scripted session, set-up included, stores what the same session
// stores with the device in this process, tick for tick. The set-up's sensor zeroing steps the
// disabled device until the zeroing is done; over DDS the status saying so can arrive after the
// next step was sent, so the session must count the steps the zeroing needs, not wait for that
// status, or a step more now and then shifts every random stream of the session after it.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hsc/app/cli/demo_command.hpp"
#include "hsc/app/cli/play_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/session_runner.hpp"
#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/protocols/protocol_loader.hpp"

// Last: the real device for a test (tests/device/dds).
#include "device_process.hpp"

namespace hsc::app {
namespace {

// Every filter period of every trial: the state after it and the participant's input.
class TickSink final : public TrialSink {
 public:
  void BeginTrial(const TrialBegin&) override {}
  bool Push(const TickRecord& record) override {
    std::lock_guard lock(mutex_);
    ticks_.push_back(record);
    return true;
  }
  void EndTrial(const TrialEnd& end) override { end.samples->in_use = false; }
  std::vector<TickRecord> Ticks() {
    std::lock_guard lock(mutex_);
    return ticks_;
  }

 private:
  std::mutex mutex_;
  std::vector<TickRecord> ticks_;
};

constexpr char kPerson[] = "person:skill=0.5,seed=3";

SessionPlan ShortPractice() {
  const protocols::Protocol protocol =
      protocols::LoadProtocolFile((AssetsDir() / "protocols" / "demo.json").string());
  SessionPlan plan = PracticePlan(protocol);
  plan.timings.countdown_s = 0.5;
  plan.timings.trial_s = 4.0;
  return plan;
}

std::vector<TickRecord> RunSession(device::DeviceLink& link) {
  TickSink sink;
  RunnerOptions options;
  options.scripted = true;
  options.setup.participant_spec = kPerson;
  SessionRunner runner(ShortPractice(), link, sink, options);
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  EXPECT_EQ(result.trials_completed, 1);
  return sink.Ticks();
}

TEST(SessionRunnerSetup, ALockstepSessionOverDdsStoresWhatTheSameSessionInProcessStores) {
  using device::test_support::kQuietWatchdog;
  const std::vector<TickRecord> in_process = [] {
    device::InProcessDeviceLink link(
        device::test_support::InProcessOptions(true, kQuietWatchdog, "none"));
    return RunSession(link);
  }();
  ASSERT_EQ(in_process.size(), 240u) << "4 s at 60 Hz";

  // Three sessions, each on a device process of its own (a device's random streams run on
  // from one session to the next): over DDS the zeroing's last status races the next step.
  for (int run = 0; run < 3; ++run) {
    const int domain = hsc::test::UniqueDomainId();
    std::string why;
    auto process = device::test_support::StartDevice("lockstep", domain, kQuietWatchdog, &why,
                                                     {"--participant", "none"});
    ASSERT_NE(process, nullptr) << why;
    std::vector<TickRecord> over_dds;
    {
      device::DdsDeviceLink link(device::test_support::TestLinkOptions(domain, true));
      ASSERT_EQ(link.WaitForDevice(std::chrono::milliseconds(15000)), device::LinkResult::kOk);
      over_dds = RunSession(link);
    }
    const auto stopped = process->Stop();
    EXPECT_TRUE(stopped.Succeeded()) << stopped.Describe() << "\n" << process->Output();
    ASSERT_EQ(over_dds.size(), in_process.size()) << "run " << run;
    double largest_input = 0.0;
    for (std::size_t i = 0; i < in_process.size(); ++i) {
      const TickRecord& a = in_process[i];
      const TickRecord& b = over_dds[i];
      ASSERT_EQ(std::memcmp(a.x.data(), b.x.data(), sizeof(double) * 4), 0)
          << "run " << run << ", period " << i << ": the state differs";
      ASSERT_EQ(std::memcmp(&a.u_user, &b.u_user, sizeof a.u_user), 0)
          << "run " << run << ", period " << i << ": the input differs";
      largest_input = std::max(largest_input, std::abs(a.u_user));
    }
    EXPECT_GT(largest_input, 0.5) << "the person never pushed: the comparison proves little";
  }
}

}  // namespace
}  // namespace hsc::app
