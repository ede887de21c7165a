#include "hsc/app/cli/report_command.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/session/trial_parameters.hpp"
#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/ui/figures.hpp"
#include "hsc/ui/offscreen_sinks.hpp"
#include "hsc/ui/participant_display.hpp"
#include "hsc/ui/replay_video.hpp"

namespace hsc::app {
namespace {

constexpr int kTrialsPerBlock = 5;

struct ParticipantTrials {
  std::string group;
  std::vector<storage::TrialRecord> trials;  // complete trials in session, set, trial order
};

ui::BlockStat Stat(const std::vector<double>& values) {
  ui::BlockStat stat;
  if (values.empty()) {
    stat.mean = std::numeric_limits<double>::quiet_NaN();
    return stat;
  }
  const double n = static_cast<double>(values.size());
  stat.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  if (values.size() > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - stat.mean) * (v - stat.mean);
    stat.standard_error = std::sqrt(ss / (n - 1.0)) / std::sqrt(n);
  }
  return stat;
}

}  // namespace

int RunReport(const std::string& db_path, const std::string& study, const std::string& code,
              const std::filesystem::path& out_dir, std::ostream& out) {
  storage::Database db = OpenStation(db_path, "hsc report");
  const StudyContext context = LoadStudy(db, study);
  std::map<std::string, std::vector<ParticipantTrials>> by_group;
  std::vector<std::string> group_order;
  for (const protocols::Group& g : context.protocol.groups) group_order.push_back(g.id);
  std::map<std::string, std::vector<ui::PhaseTrajectory>> phase_by_group;
  int participants = 0;
  for (const storage::ParticipantRecord& p : db.ListParticipants(context.study.id)) {
    if (!code.empty() && p.code != code) continue;
    ParticipantTrials pt;
    pt.group = p.group_code;
    for (const storage::SessionRecord& s : db.ListSessions(p.id)) {
      for (const storage::TrialRecord& t : db.ListTrialsOfSession(s.id)) {
        if (t.status != core::TrialStatus::kComplete) continue;
        pt.trials.push_back(t);
        ui::PhaseTrajectory trajectory;
        for (const storage::SampleRecord& sample : db.LoadSamples(t.id)) {
          trajectory.push_back({sample.theta_rad, sample.theta_dot_rad_s});
        }
        phase_by_group[p.group_code].push_back(std::move(trajectory));
      }
    }
    by_group[p.group_code].push_back(std::move(pt));
    ++participants;
  }
  if (participants == 0) {
    throw CommandError(code.empty() ? "the study has no participants to report on"
                                    : "no participant '" + code + "' in the study");
  }
  std::filesystem::create_directories(out_dir);
  struct MetricPick {
    const char* file;
    const char* title;
    const char* label;
    double core::TrialMetrics::*field;
  };
  const MetricPick metrics[] = {
      {"balance-time.png", "Balance time", "balance time (s)", &core::TrialMetrics::balance_time_s},
      {"time-to-success.png", "Time to success", "time to success (s)",
       &core::TrialMetrics::time_to_success_s},
      {"rms-error.png", "RMS error", "RMS error (fraction of hanging down)",
       &core::TrialMetrics::rms_error},
      {"ergodic-metric.png", "Ergodic metric", "ergodic metric (-)",
       &core::TrialMetrics::ergodic_metric},
  };
  int figures = 0;
  for (const MetricPick& pick : metrics) {
    ui::LearningCurve curve;
    curve.title = pick.title;
    curve.y_label = pick.label;
    curve.trials_per_block = kTrialsPerBlock;
    for (const std::string& group : group_order) {
      auto it = by_group.find(group);
      if (it == by_group.end()) continue;
      std::size_t blocks = 0;
      for (const ParticipantTrials& p : it->second) {
        blocks = std::max(blocks, (p.trials.size() + kTrialsPerBlock - 1) / kTrialsPerBlock);
      }
      ui::GroupBlocks series;
      series.group = group + " (n=" + std::to_string(it->second.size()) + ")";
      for (std::size_t b = 0; b < blocks; ++b) {
        // One value per participant: the mean over their trials in this block.
        std::vector<double> per_participant;
        for (const ParticipantTrials& p : it->second) {
          double sum = 0.0;
          int n = 0;
          for (std::size_t i = b * kTrialsPerBlock;
               i < std::min(p.trials.size(), (b + 1) * kTrialsPerBlock); ++i) {
            // A trial without metrics (not computed) has no value to average.
            if (const std::optional<core::TrialMetrics>& m = p.trials[i].metrics) {
              sum += (*m).*(pick.field);
              ++n;
            }
          }
          if (n > 0) per_participant.push_back(sum / n);
        }
        series.blocks.push_back(Stat(per_participant));
      }
      curve.groups.push_back(std::move(series));
    }
    ui::Image image(1200, 700);
    ui::DrawLearningCurve(curve, &image);
    ui::WritePng(image, out_dir / pick.file);
    ++figures;
  }
  ui::PraPerTrial pra;
  for (const std::string& group : group_order) {
    auto it = by_group.find(group);
    if (it == by_group.end()) continue;
    std::size_t longest = 0;
    for (const ParticipantTrials& p : it->second) longest = std::max(longest, p.trials.size());
    ui::GroupPra series;
    series.group = group;
    for (std::size_t i = 0; i < longest; ++i) {
      std::vector<double> values;
      for (const ParticipantTrials& p : it->second) {
        if (i < p.trials.size() && p.trials[i].metrics && p.trials[i].metrics->pra) {
          values.push_back(100.0 * *p.trials[i].metrics->pra);
        }
      }
      series.pra_percent.push_back(values.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                  : Stat(values).mean);
    }
    pra.groups.push_back(std::move(series));
  }
  ui::Image pra_image(1200, 700);
  ui::DrawPraPerTrial(pra, &pra_image);
  ui::WritePng(pra_image, out_dir / "pra-per-trial.png");
  ++figures;
  std::vector<ui::PhaseTrajectory> all;
  for (const auto& [group, trajectories] : phase_by_group) {
    all.insert(all.end(), trajectories.begin(), trajectories.end());
  }
  const ui::HistogramBins bins;
  ui::Image density_image(1000, 800);
  ui::DrawDensity(ui::ComputeDensity(all, bins), "(theta, theta-dot) density, every trial",
                  &density_image);
  ui::WritePng(density_image, out_dir / "phase-density.png");
  ++figures;
  if (group_order.size() >= 2 && phase_by_group.count(group_order[0]) &&
      phase_by_group.count(group_order[1])) {
    const ui::DensityHistogram a = ui::ComputeDensity(phase_by_group[group_order[0]], bins);
    const ui::DensityHistogram b = ui::ComputeDensity(phase_by_group[group_order[1]], bins);
    ui::Image diff_image(1000, 800);
    ui::DrawDensityDifference(ui::DensityDifference(a, b),
                              "density difference: " + group_order[0] + " minus " + group_order[1],
                              &diff_image);
    ui::WritePng(diff_image, out_dir / "phase-density-difference.png");
    ++figures;
  }
  out << "report of study '" << context.study.code << "' (" << participants
      << " participants): " << figures << " figures in " << out_dir.string() << "\n";
  return 0;
}

int RunTaskDemo(const std::string& protocol_path, const std::filesystem::path& out_dir,
                std::ostream& out) {
  const protocols::Protocol protocol = protocols::LoadProtocolFile(protocol_path);
  const core::NominalControllerParams& params = protocol.controller;
  core::NominalController controller(params);
  std::filesystem::create_directories(out_dir);
  const double dt = params.period_s;
  const int ticks = static_cast<int>(std::lround(protocol.timing.trial_duration_s / dt));
  std::ofstream csv(out_dir / "task-demo.csv", std::ios::binary | std::ios::trunc);
  if (!csv) throw CommandError("cannot write " + (out_dir / "task-demo.csv").string());
  csv << "t_s,theta_rad,theta_dot_rad_s,x_c_m,x_c_dot_m_s,u_m_s2,controller\r\n";
  ui::DisplayConfig config;
  config.params = protocol.controller.model;
  config.track_half_length_m = protocol.task.track_half_length_m;
  config.trial_duration_s = protocol.timing.trial_duration_s;
  const ui::ParticipantDisplay display(config);
  ui::Image frame = display.MakeFrame();
  const std::filesystem::path video = out_dir / "task-demo.avi";
  ui::VideoSink sink(video, ui::VideoFormat::kMjpgAvi, 1.0 / dt, config.width_px, config.height_px);
  core::State x(protocol.task.initial_theta_rad, 0.0, 0.0, 0.0);
  double balanced_from = -1.0;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    const double u = controller.Step(x);
    csv << t << ',' << x[0] << ',' << x[1] << ',' << x[2] << ',' << x[3] << ',' << u << ','
        << core::ToString(controller.mode()) << "\r\n";
    ui::ParticipantScreen screen;
    screen.task.trial_time_s = t;
    screen.task.x = x;
    display.Draw(screen, &frame);
    sink.Show(frame);
    const bool in_box = std::abs(x[0]) <= 0.15 && std::abs(x[1]) <= 0.6;
    if (in_box && balanced_from < 0.0) balanced_from = t;
    if (!in_box) balanced_from = -1.0;
    x = core::Rk4Step(params.model, x, u, dt);
  }
  sink.Close();
  out << "task demonstration: " << video.string() << " (" << sink.frames_shown() << " frames) and "
      << (out_dir / "task-demo.csv").string() << "; the controller alone "
      << (balanced_from >= 0.0
              ? "balances the pendulum from t = " + std::to_string(balanced_from) + " s to the end"
              : std::string("does not stay balanced"))
      << "\n";
  return 0;
}

int WriteTrialReplay(const std::string& db_path, std::int64_t trial_id,
                     const std::filesystem::path& video_path) {
  storage::Database db = OpenStation(db_path, "hsc replay");
  const storage::TrialRecord trial = db.GetTrial(trial_id);
  std::vector<ui::ReplaySample> samples;
  for (const storage::SampleRecord& s : db.LoadSamples(trial_id)) {
    ui::ReplaySample r;
    r.t_s = s.t_s;
    r.x = core::State(s.theta_rad, s.theta_dot_rad_s, s.x_c_m, s.x_c_dot_m_s);
    r.u_user_mps2 = s.u_user_m_s2;
    r.u_applied_mps2 = s.u_applied_m_s2;
    r.accepted = s.accepted;
    samples.push_back(r);
  }
  if (samples.empty()) throw CommandError("trial " + std::to_string(trial_id) + " has no samples");
  ui::DisplayConfig config;
  // The drawing follows the coupling and length the trial ran with.
  config.params = SharedControlFromJson(trial.parameters_json).controller.model;
  std::filesystem::create_directories(video_path.parent_path());
  return ui::WriteReplayVideo(config, samples, ui::ReplayOptions{}, video_path);
}

}  // namespace hsc::app
