#include "hsc/app/cli/check_timing_measurements.hpp"

#include <chrono>
#include <cmath>

#include "hsc/ui/participant_display.hpp"

namespace hsc::app::check_timing {
void MeasureFrameFigure(const CheckTimingOptions& o,
                        const std::map<std::string, TimingBudget>& budgets,
                        std::vector<Figure>* figures) {
  const ui::ParticipantDisplay display(ui::DisplayConfig{});
  ui::Image frame = display.MakeFrame();
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(o.frames));
  for (int i = 0; i < o.frames; ++i) {
    ui::ParticipantScreen s;
    s.task.trial_time_s = i / 60.0;
    s.task.x = core::State(std::sin(0.01 * i) * 3.0, 0.0, 4.0 * std::sin(0.003 * i), 0.0);
    const auto begin = Clock::now();
    display.Draw(s, &frame);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }
  Figure f = MillisecondFigure("participant_frame_draw", us, {"frames", o.frames}, budgets,
                               "trial screen, " + std::to_string(display.config().width_px) + "x" +
                                   std::to_string(display.config().height_px));
  f.counts.emplace_back("width_px", display.config().width_px);
  f.counts.emplace_back("height_px", display.config().height_px);
  figures->push_back(f);
}

}  // namespace hsc::app::check_timing
