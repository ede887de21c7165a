#include "hsc/app/cli/check_timing_measurements.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>

#include "hsc/device/loop_timing.hpp"

namespace hsc::app::check_timing {
void MeasureLoopFigure(const CheckTimingOptions& o,
                       const std::map<std::string, TimingBudget>& budgets,
                       std::vector<Figure>* figures) {
  device::LoopTimingOptions timing;
  timing.seconds = o.loop_seconds;
  timing.block_seconds = std::min(timing.block_seconds, o.loop_seconds);
  timing.unlock_after = true;
  const device::LoopTimingResult r = device::MeasureLoopTiming(timing);
  Figure f;
  f.name = "device_loop_period_error";
  f.unit = "us";
  f.stats = {{"p50", r.device.Quantile(0.5) * 1e6},
             {"p99", r.device.Quantile(0.99) * 1e6},
             {"p999", r.device.Quantile(0.999) * 1e6},
             {"max", r.device.max_s() * 1e6}};
  f.extra = {{"bare_p50", r.bare.Quantile(0.5) * 1e6},
             {"bare_p99", r.bare.Quantile(0.99) * 1e6},
             {"bare_max", r.bare.max_s() * 1e6},
             {"ratio", device::DeviceToBareP99Ratio(r)},
             // The two bare halves against each other: how far the ratio moves by chance.
             {"bare_halves_ratio", device::BareHalvesP99Ratio(r)}};
  f.counts = {{"ticks", static_cast<std::int64_t>(r.device.count())},
              {"overruns", static_cast<std::int64_t>(r.device.overruns())},
              {"bare_overruns", static_cast<std::int64_t>(r.bare.overruns())}};
  f.flags = {{"sched_fifo", r.grant.sched_fifo_granted}, {"mlockall", r.grant.mlockall_granted}};
  f.budget = budgets.at(f.name);
  std::ostringstream note;
  note << "1 kHz, " << o.loop_seconds
       << " s of each in alternating blocks (bare, device, bare); the bare halves' own p99 ratio "
       << "is the noise floor; SCHED_FIFO "
       << (r.grant.sched_fifo_granted ? "granted" : "not granted") << ", mlockall "
       << (r.grant.mlockall_granted ? "granted" : "not granted")
       << "; overruns reported, not gated";
  f.note = note.str();
  figures->push_back(f);
}

}  // namespace hsc::app::check_timing
