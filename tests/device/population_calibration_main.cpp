// Calibration measurement of the synthetic population (device/README.md, "Calibration"):
// unassisted trials of a protocol's task, per skill level and for a population drawn from the
// default skill distribution, next to the paper's unassisted column. Measured, not asserted.
//   hsc_population_calibration PROTOCOL [PARTICIPANTS=40] [TRIALS=30] [SEED=1] [SKILLS=0.2,0.5,0.8]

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
                 "usage: %s PROTOCOL [PARTICIPANTS=40] [TRIALS=30] [SEED=1] [SKILLS=0.2,0.5,0.8]\n",
                 argv[0]);
    return 1;
  }
  const ProtocolSetup setup = SetupFromProtocol(argv[1]);
  const int participants = argc > 2 ? std::atoi(argv[2]) : 40;
  const int trials = argc > 3 ? std::atoi(argv[3]) : 30;
  const std::uint64_t seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  std::vector<double> skills;
  std::stringstream list(argc > 5 ? argv[5] : "0.2,0.5,0.8");
  for (std::string item; std::getline(list, item, ',');) skills.push_back(std::stod(item));
  const auto started = std::chrono::steady_clock::now();

  std::printf("%-22s %7s %9s %11s %10s %7s\n", "who", "trials", "success", "balance_s", "tts_s",
              "rms");
  const auto print = [](const std::string& who, const Measured& m) {
    std::printf("%-22s %7d %9.3f %11.3f %10.2f %7.3f\n", who.c_str(), m.trials, m.success_rate,
                m.balance_time_s, m.time_to_success_s, m.rms_error);
  };
  for (const double skill : skills) {
    Measured sum;
    for (int p = 0; p < 8; ++p) MeasureParticipant(setup, skill, 1000 + p, trials, &sum);
    print("skill " + std::to_string(skill).substr(0, 4) + " (8 people)", Mean(sum));
  }
  const PopulationParams population;
  Measured total;
  std::vector<double> rates;
  for (int p = 0; p < participants; ++p) {
    Measured one;
    const double skill = DrawSkill(population, seed, static_cast<std::uint64_t>(p));
    MeasureParticipant(setup, skill, ParticipantModelSeed(seed, static_cast<std::uint64_t>(p)),
                       trials, &one);
    rates.push_back(one.success_rate / one.trials);
    total.trials += one.trials;
    total.success_rate += one.success_rate;
    total.balance_time_s += one.balance_time_s;
    total.time_to_success_s += one.time_to_success_s;
    total.rms_error += one.rms_error;
  }
  print("population (" + std::to_string(participants) + ")", Mean(total));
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
