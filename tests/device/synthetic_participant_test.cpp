#include "hsc/device/synthetic_participant.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "hsc/device/device_loop.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {
namespace {

constexpr double kDt = 0.001;

ParticipantContext Context(core::Coupling coupling = core::Coupling::kPaper) {
  ParticipantContext context;
  context.task.coupling = coupling;
  return context;
}

/// Shows `x` at 60 Hz-ish (every 16 ticks) for `ticks` ticks; returns the forces.
std::vector<double> Watch(SyntheticParticipant* person, const core::State& x, int ticks,
                          int first_tick = 0) {
  std::vector<double> forces;
  core::TaskState shown;
  shown.x = x;
  for (int k = first_tick; k < first_tick + ticks; ++k) {
    if (k % 16 == 0) person->ObserveTaskState(shown);
    HandleState handle;
    handle.time_s = k * kDt;
    forces.push_back(person->HandleForce(handle)[0]);
  }
  return forces;
}

/// A tick after the delay and the muscle lag, by when only the first frame has been acted on.
int FirstReactionTick(const SyntheticParticipant& person) {
  return static_cast<int>(std::lround(person.profile().delay_s / kDt)) + 15;
}

double Energy(const ParticipantContext& c, const core::State& x) {
  return 0.5 * x(1) * x(1) + c.task.gravity_mps2 / c.task.length_m * (std::cos(x(0)) - 1.0);
}

TEST(SyntheticParticipant, PushesInTheEnergyPumpingDirectionFarFromUpright) {
  for (const auto coupling : {core::Coupling::kPaper, core::Coupling::kPhysical}) {
    // dE/dt = θ̇ · c(u, θ): c = u cos θ (paper) or −u cos θ / l (physical).
    const double b = coupling == core::Coupling::kPaper ? 1.0 : -0.5;
    const std::vector<std::pair<double, double>> states{{2.5, 2.0},   {2.5, -2.0}, {-2.8, 1.5},
                                                        {-2.8, -1.5}, {3.0, 1.0},  {-2.5, 1.0}};
    for (const auto& [theta, rate] : states) {
      SyntheticParticipant person(Context(coupling), 1.0, 3);
      core::State x(theta, rate, 0.0, 0.0);
      // The reaction to the first frames, before its own pushes could have shown on screen.
      const auto forces = Watch(&person, x, FirstReactionTick(person));
      const double expected_sign = b * rate * std::cos(theta) > 0.0 ? 1.0 : -1.0;
      EXPECT_FALSE(person.balancing());
      EXPECT_GT(forces.back() * expected_sign, 0.2) << theta << " " << rate;
    }
  }
}

TEST(SyntheticParticipant, PushesInTheBalancingDirectionNearUpright) {
  for (const auto coupling : {core::Coupling::kPaper, core::Coupling::kPhysical}) {
    // Linearised: θ̈ = (g/l) θ + b u; a push against the fall has sign −b θ.
    const double b = coupling == core::Coupling::kPaper ? 1.0 : -0.5;
    for (const double theta : {0.1, -0.1, 0.05, -0.2}) {
      // One reaction is the policy's push plus motor noise, which at 0.05 rad can be the larger:
      // the push of each of 16 people (seeds), their mean and most of them, against the fall.
      constexpr int kPeople = 16;
      double sum = 0.0;
      int against = 0;
      for (int seed = 1; seed <= kPeople; ++seed) {
        SyntheticParticipant person(Context(coupling), 1.0, seed);
        const auto forces =
            Watch(&person, core::State(theta, 0.0, 0.0, 0.0), FirstReactionTick(person));
        EXPECT_TRUE(person.balancing());
        const double push = -forces.back() * b * theta;
        sum += push;
        against += push > 0.0 ? 1 : 0;
      }
      EXPECT_GT(sum / kPeople, 0.0) << theta;
      EXPECT_GE(against, 12) << theta;
    }
  }
}

TEST(SyntheticParticipant, BalanceGainsPlaceTheClosedLoopPoles) {
  for (const auto coupling : {core::Coupling::kPaper, core::Coupling::kPhysical}) {
    core::CartPendulumParams task;
    task.coupling = coupling;
    const double w2 = task.gravity_mps2 / task.length_m;
    const double b = coupling == core::Coupling::kPaper ? 1.0 : -1.0 / task.length_m;
    Eigen::Matrix4d a;
    a << 0, 1, 0, 0, w2, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0;
    const Eigen::Vector4d bu(0, b, 0, 1);
    const Eigen::Matrix4d closed = a - bu * SyntheticParticipant::BalanceGains(task);
    Eigen::EigenSolver<Eigen::Matrix4d> solver(closed);
    std::vector<double> re;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(solver.eigenvalues()(i).imag(), 0.0, 1e-6);
      re.push_back(solver.eigenvalues()(i).real());
    }
    std::sort(re.begin(), re.end());
    EXPECT_NEAR(re[0], -2.4, 1e-6);
    EXPECT_NEAR(re[1], -2.0, 1e-6);
    EXPECT_NEAR(re[2], -1.6, 1e-6);
    EXPECT_NEAR(re[3], -1.2, 1e-6);
  }
}

TEST(SyntheticParticipant, ItsSwingUpPolicyRaisesTheEnergyFromHangingDown) {
  const auto context = Context();
  const auto profile = SkillProfileFor(1.0);
  core::State x(3.1, 0.0, 0.0, 0.0);
  const double e0 = Energy(context, x);
  double e_max = e0;
  for (int k = 0; k < 15000; ++k) {
    const double u = SyntheticParticipant::PolicyCartAcceleration(context, profile, x, false);
    x = core::Rk4Step(context.task, x, u, kDt);
    e_max = std::max(e_max, Energy(context, x));
  }
  EXPECT_LT(e0, -9.0);
  EXPECT_GT(e_max, -0.5);  // close to the upright energy (0)
}

TEST(SyntheticParticipant, ReactsOnlyAfterItsVisualMotorDelay) {
  for (const double skill : {0.0, 0.5, 1.0}) {
    SyntheticParticipant steady(Context(), skill, 21);
    SyntheticParticipant surprised(Context(), skill, 21);
    const core::State before(2.5, 2.0, 0.0, 0.0);
    const core::State after(-2.5, -2.0, 0.0, 0.0);
    const int change_tick = 320;  // a frame boundary: shown from this tick on
    auto a = Watch(&steady, before, change_tick);
    auto b = Watch(&surprised, before, change_tick);
    const auto a2 = Watch(&steady, before, 600, change_tick);
    const auto b2 = Watch(&surprised, after, 600, change_tick);
    a.insert(a.end(), a2.begin(), a2.end());
    b.insert(b.end(), b2.begin(), b2.end());
    int first_difference = -1;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (a[k] != b[k]) {
        first_difference = static_cast<int>(k);
        break;
      }
    }
    const int expected =
        change_tick + static_cast<int>(std::lround(SkillProfileFor(skill).delay_s / kDt));
    EXPECT_EQ(first_difference, expected) << skill;
  }
}

TEST(SyntheticParticipant, HigherSkillGivesSmallerErrors) {
  const auto context = Context();
  const core::State x(2.5, 2.0, 0.0, 0.0);
  auto error_of = [&](double skill, int* wrong_ticks) {
    double sum_relative = 0.0;
    *wrong_ticks = 0;
    const auto profile = SkillProfileFor(skill);
    const double ideal = context.effective_mass_kg / context.k_cart *
                         SyntheticParticipant::PolicyCartAcceleration(context, profile, x, false);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      SyntheticParticipant person(context, skill, seed);
      const auto forces = Watch(&person, x, 2500);
      double sum2 = 0.0;
      for (std::size_t k = 500; k < forces.size(); ++k) {
        sum2 += (forces[k] - ideal) * (forces[k] - ideal);
        *wrong_ticks += forces[k] * ideal < 0.0 ? 1 : 0;
      }
      sum_relative += std::sqrt(sum2 / 2000.0) / std::abs(ideal);
    }
    return sum_relative / 20.0;
  };
  int wrong_low = 0;
  int wrong_mid = 0;
  int wrong_high = 0;
  const double low = error_of(0.1, &wrong_low);
  const double mid = error_of(0.5, &wrong_mid);
  const double high = error_of(1.0, &wrong_high);
  EXPECT_GT(low, mid);
  EXPECT_GT(mid, high);
  EXPECT_GT(wrong_low, 0);   // occasional wrong-direction pushes
  EXPECT_EQ(wrong_high, 0);  // none at full skill
}

TEST(SyntheticParticipant, SameSeedSamePerson) {
  SyntheticParticipant a(Context(), 0.3, 8);
  SyntheticParticipant b(Context(), 0.3, 8);
  SyntheticParticipant c(Context(), 0.3, 9);
  EXPECT_EQ(a.gain(), b.gain());
  EXPECT_NE(a.gain(), c.gain());
  EXPECT_EQ(Watch(&a, core::State(1.0, 1.0, 0.5, 0.0), 1000),
            Watch(&b, core::State(1.0, 1.0, 0.5, 0.0), 1000));
}

/// Seconds in the success region (|θ| ≤ 0.15, |θ̇| ≤ 0.6) of a 30 s unassisted trial played
/// through the device in lockstep, the pendulum integrated over the device's samples as the
/// app does and shown to the participant in every FilterCommand.
double BalanceSecondsThroughTheDevice(double skill, std::uint64_t seed) {
  DeviceConfig config;
  config.clock_mode = ClockMode::kLockstep;
  SimulatedArmParams arm_params;
  arm_params.seed = seed;
  SimulatedArm arm(arm_params, std::make_unique<SyntheticParticipant>(ParticipantContextFor(config),
                                                                      skill, seed));
  SimulatedClock device_clock;
  SimulatedClock wall_clock;
  DeviceLoop loop(config, 1, arm, device_clock, wall_clock, &arm);
  DeviceControl enable;
  enable.command_id = 1;
  enable.kind = ControlKind::kEnable;
  loop.PostControl(enable);
  core::State x(M_PI, 0.0, 0.0, 0.0);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  DeviceSampleBatch reply;
  double balance_s = 0.0;
  for (int i = 0; i < 1800; ++i) {
    command.seq = static_cast<std::uint64_t>(i + 1);
    command.ticks_to_advance = i % 3 == 2 ? 16 : 17;
    command.task_state.x = x;
    loop.Lockstep(command, &reply);
    for (std::uint32_t k = 0; k < reply.count; ++k) {
      x = core::Rk4Step(config.task, x, reply.samples[k].cart_acc_mps2, config.period_s);
      x(core::kCartPos) = reply.samples[k].cart_pos_m;
      x(core::kCartVel) = reply.samples[k].cart_vel_mps;
    }
    if (std::abs(x(core::kTheta)) <= 0.15 && std::abs(x(core::kThetaDot)) <= 0.6) {
      balance_s += 1.0 / 60.0;
    }
  }
  EXPECT_EQ(loop.Status().mode, DeviceMode::kEnabled);
  return balance_s;
}

TEST(SyntheticParticipant, SkilledPeopleSwingUpAndBalanceThroughTheDevice) {
  double skilled = 0.0;
  double unskilled = 0.0;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const double balance = BalanceSecondsThroughTheDevice(1.0, seed);
    EXPECT_GT(balance, 5.0) << seed;
    skilled += balance / 3.0;
    unskilled += BalanceSecondsThroughTheDevice(0.3, seed) / 3.0;
  }
  EXPECT_GT(skilled, unskilled + 5.0);
}

TEST(SyntheticParticipant, SkillOutsideZeroToOneIsRefused) {
  EXPECT_THROW(SyntheticParticipant(Context(), 1.5, 1), std::invalid_argument);
  EXPECT_THROW(SyntheticParticipant(Context(), -0.1, 1), std::invalid_argument);
  EXPECT_THROW(SkillProfileFor(std::nan("")), std::invalid_argument);
}

TEST(SkillProfile, MoreSkillMeansLessDelayNoiseAndError) {
  const auto low = SkillProfileFor(0.0);
  const auto high = SkillProfileFor(1.0);
  EXPECT_GT(low.delay_s, high.delay_s);
  EXPECT_GT(low.angle_noise_rad, high.angle_noise_rad);
  EXPECT_GT(low.motor_noise_n, high.motor_noise_n);
  EXPECT_GT(low.gain_error_sd, high.gain_error_sd);
  EXPECT_GT(low.wrong_push_probability, 0.0);
  EXPECT_EQ(high.wrong_push_probability, 0.0);
}

}  // namespace
}  // namespace hsc::device
