// Measured, never asserted: from a change of the person's input to the cart moving on the
// participant frame (device/README.md, "Human input"). The same chain `hsc play` and
// `hsc session run --arm mouse --device inprocess` run in real time — SessionRunner on its
// thread with the in-process device loop at 1 kHz, the display loop on this thread sending
// each reading through the link and drawing the participant frame from the runner's newest
// snapshot at 60 frames/s — with the pointer scripted instead of read from X: it rests at the
// handle until the cart is still, then jumps 5 cm (arm) to one side. For each jump: the frames
// and the milliseconds from the frame that read the new pointer to the first drawn frame whose
// cart is moving (kMovingMps), the budgeted figure; and the milliseconds to the first whose cart
// has moved by ≥ 1 mm, which adds the admittance's own rise time.
//
// With --x-server (under an X server, e.g. xvfb-run -a) the pointer is the X server's and the
// display loop is `hsc`'s own (RunDisplayLoop in window mode: the participant and console
// windows, the pointer read by ParticipantInput as `hsc play` reads it); a second X connection
// warps the pointer (XWarpPointer, then XSync) at a random moment, and each jump is timed from
// the warp's return to the end of showing the first frame whose cart is moving (and has moved
// 1 mm). This adds what
// the scripted mode leaves out: the X server, the wait until the loop's next read and the
// windows' drawing. Frames are then ms / 16.7, rounded up.
//
//   hsc_human_input_latency [JUMPS] [--x-server]      (default 40; about 1.6 s a jump)

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hsc/app/cli/demo_command.hpp"
#include "hsc/app/cli/participant_input.hpp"
#include "hsc/app/cli/play_command.hpp"
#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/session/session_runner.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/ui/frame_pacer.hpp"
#include "hsc/ui/participant_display.hpp"
#include "hsc/ui/scene_geometry.hpp"
#include "hsc/ui/window_sink.hpp"

// Last: Xlib defines macros (Success, None, Status) that Eigen's headers must not see.
#include <X11/Xlib.h>

namespace {

using namespace hsc;

class NullSink final : public app::TrialSink {
 public:
  void BeginTrial(const app::TrialBegin&) override {}
  bool Push(const app::TickRecord&) override { return true; }
  void EndTrial(const app::TrialEnd& end) override { end.samples->in_use = false; }
};

std::int64_t MonotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

// The cart is moving on a frame when the state it was drawn from has the cart's velocity changed
// by at least this much since the jump: one millisecond device tick of the spring's 10 N pull
// (20 m/s² at the cart) makes 0.02 m/s. It has moved when it is 1 mm from where it was; that
// takes the admittance about 10 ms more (½·a·t², the same on the robot), and one pixel is
// 8.6 mm.
constexpr double kMovingMps = 0.01;
constexpr double kMovedM = 1e-3;

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const std::size_t i =
      std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(p * values.size())) - 1);
  return values[i];
}

// The X server's pointer (--x-server): see the file's comment. Runs `hsc`'s own display loop
// (RunDisplayLoop in window mode, the participant and console windows) and fills frames_late
// and ms_late from what each shown frame showed.
void MeasureThroughX(app::SessionRunner& runner, const std::atomic<bool>& done,
                     const ui::DisplayConfig& config, double k_cart,
                     device::InProcessDeviceLink& link, int jumps, std::vector<double>* frames_late,
                     std::vector<double>* ms_late, std::vector<double>* moved_ms) {
  Display* warp = XOpenDisplay(nullptr);
  if (warp == nullptr) throw std::runtime_error("--x-server: cannot open the X display");
  const ui::SceneGeometry geometry = ui::MakeSceneGeometry(config);
  app::ParticipantInput input(device::HumanInputParams{}, k_cart);
  constexpr double kFrameMs = 1000.0 / 60.0;
  // The warping thread: told where, it waits a random part of a frame, warps and says when.
  std::atomic<int> warp_to_px{-1};
  std::atomic<std::int64_t> warped_ns{0};
  std::atomic<bool> stop{false};
  std::thread warper([&] {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> phase_ms(0.0, kFrameMs);
    while (!stop.load()) {
      const int x = warp_to_px.exchange(-1);
      if (x < 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(phase_ms(random)));
      XWarpPointer(warp, None, DefaultRootWindow(warp), 0, 0, 0, 0, x, geometry.track_y_px);
      XSync(warp, False);
      warped_ns = MonotonicNs();
    }
  });
  const auto pixel_of = [&](double cart_m) { return ui::CartPixelX(geometry, cart_m); };
  warp_to_px = pixel_of(0.0);  // the hand at the handle's start

  double at_jump_x_c = 0.0;
  double at_jump_v_c = 0.0;
  bool jump_pending = false;
  bool responded = false;
  std::int64_t still_since_ns = -1;
  double last_x_c = 0.0;
  int side = 1;
  std::atomic<bool> enough{false};
  app::DisplayLoopOptions display;
  display.mode = app::DisplayMode::kWindow;
  display.display = config;
  display.participant_code = "latency";
  display.participant_window_at = ui::PixelPoint{0, 0};
  display.input = &input;
  display.input_link = &link;
  display.on_frame = [&](const app::RunnerSnapshot& s, const ui::ConsoleStatus& status) {
    const std::int64_t shown_ns = MonotonicNs();
    const double x_c = s.x[2];
    const bool hand_on = status.input_device.find(" - ") == std::string::npos;
    if (s.state == app::RunnerState::kTrial && !jump_pending && hand_on) {
      // Rest at the handle until the cart has been still for half a second, then jump 5 cm.
      still_since_ns =
          std::abs(x_c - last_x_c) < 1e-4 ? (still_since_ns < 0 ? shown_ns : still_since_ns) : -1;
      if (still_since_ns >= 0 && shown_ns - still_since_ns >= 500'000'000) {
        warped_ns = 0;
        warp_to_px = pixel_of(x_c + side * 0.05 * k_cart);
        side = -side;
        at_jump_x_c = x_c;
        at_jump_v_c = s.x[3];
        jump_pending = true;
        responded = false;
        still_since_ns = -1;
      }
    } else if (jump_pending && warped_ns.load() != 0) {
      const double ms = 1e-6 * static_cast<double>(shown_ns - warped_ns.load());
      if (!responded && std::abs(s.x[3] - at_jump_v_c) >= kMovingMps) {
        ms_late->push_back(ms);
        frames_late->push_back(std::ceil(ms / kFrameMs));
        responded = true;
      }
      if (responded && std::abs(x_c - at_jump_x_c) >= kMovedM) {
        moved_ms->push_back(ms);
        jump_pending = false;
        if (static_cast<int>(ms_late->size()) >= jumps) enough = true;
      }
    }
    last_x_c = x_c;
  };
  app::RunDisplayLoop(runner, display, done, enough);
  stop = true;
  warper.join();
  XCloseDisplay(warp);
}

}  // namespace

int main(int argc, char** argv) {
  int jumps = 40;
  bool through_x = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--x-server") == 0) {
      through_x = true;
    } else {
      jumps = std::atoi(argv[i]);
    }
  }
  if (jumps <= 0) {
    std::fprintf(stderr, "usage: hsc_human_input_latency [JUMPS > 0] [--x-server]\n");
    return 2;
  }
  if (through_x) {
    if (const auto problem = ui::XDisplayProblem()) {
      std::fprintf(stderr, "--x-server: %s (run it under xvfb-run -a)\n", problem->c_str());
      return 2;
    }
  }
  protocols::Protocol protocol =
      protocols::LoadProtocolFile((app::AssetsDir() / "protocols" / "demo.json").string());
  protocol.timing.trial_duration_s = std::min(600.0, 1.7 * jumps + 5.0);
  app::SessionPlan plan = app::PracticePlan(protocol);
  device::HumanInputParams mouse;
  device::DeviceHostOptions host;
  host.config.task = protocol.controller.model;
  host.config.k_cart = protocol.task.cart_per_arm;
  host.participant_spec = device::HumanInputSpec(mouse);
  device::InProcessDeviceLink link(host);
  NullSink sink;
  app::RunnerOptions options;
  options.scripted = true;
  options.setup.participant_spec = host.participant_spec;
  plan.timings.trial_s = protocol.timing.trial_duration_s;
  app::SessionRunner runner(plan, link, sink, options);

  std::atomic<bool> done{false};
  std::thread filter([&] {
    try {
      runner.Run();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "runner: %s\n", e.what());
    }
    done = true;
  });
  ui::DisplayConfig config;
  config.params = protocol.controller.model;
  config.track_half_length_m = protocol.task.track_half_length_m;
  const ui::ParticipantDisplay display(config);
  ui::Image frame = display.MakeFrame();
  ui::FramePacer pacer(60.0);
  const double k_cart = protocol.task.cart_per_arm;

  std::vector<double> frames_late;
  std::vector<double> ms_late;
  std::vector<double> moved_ms;
  if (through_x) {
    try {
      MeasureThroughX(runner, done, config, protocol.task.cart_per_arm, link, jumps, &frames_late,
                      &ms_late, &moved_ms);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
    }
    jumps = 0;  // the scripted loop below does not run
  }
  std::uint64_t seq = 0;
  double pointer_m = 0.0;
  double at_jump_x_c = 0.0;
  double at_jump_v_c = 0.0;
  bool responded = false;
  std::int64_t jump_frame = -1;
  std::int64_t jump_ns = 0;
  std::int64_t still_since = -1;
  double last_x_c = 0.0;
  int side = 1;
  std::int64_t frame_index = 0;
  while (!done.load() && static_cast<int>(moved_ms.size()) < jumps) {
    frame_index += 1 + pacer.WaitForNextFrame();  // the slots missed count as frames
    const std::int64_t now_ns = MonotonicNs();
    app::RunnerSnapshot s;
    if (!runner.ReadSnapshot(&s)) continue;
    const double x_c = s.x[2];
    const bool in_trial = s.state == app::RunnerState::kTrial;
    if (in_trial && jump_frame < 0) {
      // Rest at the handle until the cart has been still for 30 frames, then jump.
      pointer_m = x_c / k_cart;
      still_since =
          std::abs(x_c - last_x_c) < 1e-4 ? (still_since < 0 ? frame_index : still_since) : -1;
      if (still_since >= 0 && frame_index - still_since >= 30) {
        pointer_m = x_c / k_cart + side * 0.05;
        side = -side;
        at_jump_x_c = x_c;
        at_jump_v_c = s.x[3];
        responded = false;
        jump_frame = frame_index;
        jump_ns = now_ns;
        still_since = -1;
      }
    }
    device::HandleInput input;
    input.seq = ++seq;
    input.present = true;
    input.pointer_m = pointer_m;
    input.read_ns = now_ns;
    link.SendHandleInput(input);
    ui::ParticipantScreen screen;
    screen.task.x = core::State(s.x[0], s.x[1], s.x[2], s.x[3]);
    screen.hand_cart_m = pointer_m * k_cart;
    display.Draw(screen, &frame);
    if (jump_frame >= 0 && frame_index > jump_frame) {
      const double ms = 1e-6 * static_cast<double>(now_ns - jump_ns);
      if (!responded && std::abs(s.x[3] - at_jump_v_c) >= kMovingMps) {
        frames_late.push_back(static_cast<double>(frame_index - jump_frame));
        ms_late.push_back(ms);
        responded = true;
      }
      if (responded && std::abs(x_c - at_jump_x_c) >= kMovedM) {
        moved_ms.push_back(ms);
        jump_frame = -1;
      }
    }
    last_x_c = x_c;
  }
  runner.Post(app::OperatorIntent::kQuit);
  filter.join();
  if (ms_late.empty()) {
    std::printf("no jump measured\n");
    return 1;
  }
  std::printf(
      "%s pointer change -> cart moving on the participant frame, %zu jumps at 60 frames/s:\n"
      "  frames p50 %.0f, p99 %.0f, max %.0f;  ms p50 %.1f, p99 %.1f, max %.1f  (budget p99 <= 2 "
      "frames)\n",
      through_x ? "X server's" : "scripted", ms_late.size(), Percentile(frames_late, 0.5),
      Percentile(frames_late, 0.99), Percentile(frames_late, 1.0), Percentile(ms_late, 0.5),
      Percentile(ms_late, 0.99), Percentile(ms_late, 1.0));
  if (!moved_ms.empty()) {
    std::printf("  ... and moved >= 1 mm on the frame: ms p50 %.1f, p99 %.1f, max %.1f\n",
                Percentile(moved_ms, 0.5), Percentile(moved_ms, 0.99), Percentile(moved_ms, 1.0));
  }
  return 0;
}
