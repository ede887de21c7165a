// Calibration measurement of the participant models (device/README.md, "Calibration"): trials
// of a protocol's task through the lockstep harness, per skill level and for a cohort, next to
// the paper's unassisted column. Measured, not asserted.
//   hsc_population_calibration PROTOCOL [PARTICIPANTS=40] [TRIALS=30] [SEED=1]
//       [SKILLS=0.2,0.5,0.8] [MODEL=person] [ASSIST=none|protocol] [MEAN=0.27] [SD=0.12]
// MODEL: person, person-still (intent off), synthetic. ASSIST=protocol: the protocol's first
// assisted set's criterion on every trial.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "hsc/device/synthetic_population.hpp"
#include "population_measure.hpp"

int main(int argc, char** argv) {
  using namespace hsc::device;
  using namespace hsc::device::test;
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s PROTOCOL [PARTICIPANTS=40] [TRIALS=30] [SEED=1] [SKILLS=0.2,0.5,0.8] "
                 "[MODEL=person] [ASSIST=none|protocol] [MEAN=0.27] [SD=0.12]\n",
                 argv[0]);
    return 1;
  }
  ProtocolSetup setup = SetupFromProtocol(argv[1]);
  const int participants = argc > 2 ? std::atoi(argv[2]) : 40;
  const int trials = argc > 3 ? std::atoi(argv[3]) : 30;
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  std::vector<double> skills;
  std::stringstream list(argc > 5 ? argv[5] : "0.2,0.5,0.8");
  for (std::string item; std::getline(list, item, ',');) skills.push_back(std::stod(item));
  const std::string model = argc > 6 ? argv[6] : "person";
  const std::string assist = argc > 7 ? argv[7] : "none";
  if (assist == "protocol") setup.options.assistance = FirstAssistance(setup.protocol);
  PopulationParams population;
  if (argc > 8) population.skill_mean = std::stod(argv[8]);
  if (argc > 9) population.skill_sd = std::stod(argv[9]);
  const auto started = std::chrono::steady_clock::now();

  std::printf("model %s, %s\n", model.c_str(),
              assist == "protocol" ? "assisted by the protocol's criterion" : "unassisted");
  std::printf("%-22s %7s %9s %11s %10s %7s %8s %7s\n", "who", "trials", "success", "balance_s",
              "tts_s", "rms", "ergodic", "pra");
  const auto print = [](const std::string& who, const Measured& m) {
    std::printf("%-22s %7d %9.3f %11.3f %10.2f %7.3f %8.3f %7.3f\n", who.c_str(), m.trials,
                m.success_rate, m.balance_time_s, m.time_to_success_s, m.rms_error, m.ergodic,
                m.pra);
  };
  for (const double skill : skills) {
    Measured sum;
    for (int p = 0; p < 8; ++p) MeasureParticipant(setup, model, skill, 1000 + p, trials, &sum);
    print("skill " + std::to_string(skill).substr(0, 4) + " (8 people)", Mean(sum));
    if (sum.near_actions + sum.far_actions > 0) {
      std::printf(
          "    actions/trial near upright %.0f (%.0f %% rejected), further out %.0f (%.0f %%)\n",
          static_cast<double>(sum.near_actions) / sum.trials,
          100.0 * sum.near_rejected / std::max(1L, sum.near_actions),
          static_cast<double>(sum.far_actions) / sum.trials,
          100.0 * sum.far_rejected / std::max(1L, sum.far_actions));
    }
  }
  Measured total;
  std::vector<double> rates;
  for (int p = 0; p < participants; ++p) {
    Measured one;
    const double skill = DrawSkill(population, seed, static_cast<std::uint64_t>(p));
    MeasureParticipant(setup, model, skill,
                       ParticipantModelSeed(seed, static_cast<std::uint64_t>(p)), trials, &one);
    rates.push_back(one.success_rate / one.trials);
    total.trials += one.trials;
    total.success_rate += one.success_rate;
    total.balance_time_s += one.balance_time_s;
    total.time_to_success_s += one.time_to_success_s;
    total.rms_error += one.rms_error;
    total.ergodic += one.ergodic;
    total.pra += one.pra;
    total.pra_trials += one.pra_trials;
    total.near_all_actions += one.near_all_actions;
    total.near_lqr_sign += one.near_lqr_sign;
    total.near_rate_sum += one.near_rate_sum;
    total.near_cart_speed_sum += one.near_cart_speed_sum;
    total.region_stays_s.insert(total.region_stays_s.end(), one.region_stays_s.begin(),
                                one.region_stays_s.end());
    total.outcomes.insert(total.outcomes.end(), one.outcomes.begin(), one.outcomes.end());
  }
  print("cohort (" + std::to_string(participants) + ")", Mean(total));
  if (total.near_all_actions > 0) {
    const double n = static_cast<double>(total.near_all_actions);
    std::printf(
        "  near upright (|theta| < 0.7): %.0f actions/trial, %.0f %% with the upright LQR's sign; "
        "mean |theta_dot| %.2f rad/s, |cart velocity| %.2f m/s there\n",
        n / total.trials, 100.0 * static_cast<double>(total.near_lqr_sign) / n,
        total.near_rate_sum / n, total.near_cart_speed_sum / n);
  }
  if (!total.region_stays_s.empty()) {
    std::vector<double> stays = total.region_stays_s;
    std::sort(stays.begin(), stays.end());
    std::printf(
        "  success region entered %.1f times a trial, a stay lasting median %.2f s, p90 %.2f s\n",
        static_cast<double>(stays.size()) / total.trials, stays[stays.size() / 2],
        stays[stays.size() * 9 / 10]);
  }
  // Trial-to-trial spread (what the per-trial strategy is fitted to: the paper's unassisted SDs).
  const auto sd_of = [&](auto get) {
    double mean = 0.0;
    const double n = static_cast<double>(total.outcomes.size());
    for (const TrialOutcome& o : total.outcomes) mean += get(o) / n;
    double var = 0.0;
    for (const TrialOutcome& o : total.outcomes) var += (get(o) - mean) * (get(o) - mean);
    return n > 1 ? std::sqrt(var / (n - 1)) : 0.0;
  };
  if (total.outcomes.size() > 1) {
    std::printf(
        "  trial SD: balance %.3f s, time to success %.2f s, RMS error %.3f "
        "(paper unassisted: 0.411, 7.648, 0.062)\n",
        sd_of([](const TrialOutcome& o) { return o.metrics.balance_time_s; }),
        sd_of([](const TrialOutcome& o) { return o.metrics.time_to_success_s; }),
        sd_of([](const TrialOutcome& o) { return o.metrics.rms_error; }));
  }
  // Practice: the cohort's first and last fifth of trials.
  const int fifth = std::max(1, trials / 5);
  Measured early;
  Measured late;
  for (const TrialOutcome& o : total.outcomes) {
    Measured* into = o.trial < fifth ? &early : (o.trial >= trials - fifth ? &late : nullptr);
    if (into == nullptr) continue;
    ++into->trials;
    into->success_rate += o.metrics.success ? 1.0 : 0.0;
    into->balance_time_s += o.metrics.balance_time_s;
    into->time_to_success_s += o.metrics.time_to_success_s;
    into->rms_error += o.metrics.rms_error;
    into->ergodic += o.metrics.ergodic_metric;
  }
  print("  first " + std::to_string(fifth) + " trials", Mean(early));
  print("  last " + std::to_string(fifth) + " trials", Mean(late));
  std::vector<double> pra;
  std::vector<double> balance;
  std::vector<double> rms;
  for (const TrialOutcome& o : total.outcomes) {
    if (!o.metrics.pra || o.metrics.actions == 0) continue;
    pra.push_back(*o.metrics.pra);
    balance.push_back(o.metrics.balance_time_s);
    rms.push_back(o.metrics.rms_error);
  }
  if (pra.size() > 2) {
    std::printf(
        "PRA vs the trial's balance time r = %.3f, vs its RMS error r = %.3f (%zu trials)\n",
        Pearson(pra, balance), Pearson(pra, rms), pra.size());
  }
  double mean = 0.0;
  for (const double r : rates) mean += r / static_cast<double>(rates.size());
  double var = 0.0;
  for (const double r : rates)
    var += (r - mean) * (r - mean) / static_cast<double>(rates.size() - 1);
  std::printf("per-participant success rate: mean %.3f SD %.3f (paper: 0.348, SD 0.163)\n", mean,
              std::sqrt(var));
  std::printf(
      "paper, unassisted: success 0.348, balance 0.191 s, time to success 25.33 s, rms 0.632\n");
  std::printf("wall %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}
