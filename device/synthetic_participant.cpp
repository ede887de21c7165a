#include "hsc/device/synthetic_participant.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::device {

namespace {

constexpr double kMuscleTimeConstantS = 0.04;
constexpr double kMotorNoiseTimeConstantS = 0.05;
// Balance is chosen near upright and left further out (hysteresis).
constexpr double kEnterBalanceAngleRad = 0.4;
constexpr double kEnterBalanceRateRadps = 1.5;
constexpr double kLeaveBalanceAngleRad = 0.7;
constexpr double kEnergyGain = 0.5;        // 1/(rad²/s²): saturates at 2 units of missing energy
constexpr double kCartCentringGain = 0.3;  // m/s² per task metre (and per m/s, halved)

// How the cart acceleration enters θ̈ (the coupling's sign and scale).
double CouplingScale(const core::CartPendulumParams& task) {
  return task.coupling == core::Coupling::kPaper ? 1.0 : -1.0 / task.length_m;
}

}  // namespace

SkillProfile SkillProfileFor(double skill) {
  if (!(skill >= 0.0 && skill <= 1.0)) {
    throw std::invalid_argument("synthetic participant skill=" + std::to_string(skill) +
                                ": expected in [0, 1]");
  }
  const double k = 1.0 - skill;
  SkillProfile p;
  p.delay_s = 0.15 + 0.2 * k;
  p.angle_noise_rad = 0.01 + 0.11 * k;
  p.rate_noise_radps = 0.05 + 0.55 * k;
  p.cart_noise_m = 0.02 + 0.3 * k;
  p.cart_rate_noise_mps = 0.05 + 0.3 * k;
  p.motor_noise_fraction = 0.05 + 0.35 * k;
  p.motor_noise_n = 0.2 + 2.1 * k;
  p.gain_error_sd = 0.05 + 0.4 * k;
  p.wrong_push_probability = 0.035 * k;
  p.wrong_push_duration_s = 0.15;
  p.swing_accel_fraction = 0.02 + 0.3 * skill;
  p.energy_aim_mean = 0.2 - 1.5 * k;
  p.energy_aim_sd = 0.5 + 0.3 * k;
  p.energy_aim_redraw_s = 15.0;
  p.prediction_fraction = 0.2 + 0.8 * skill;
  return p;
}

Eigen::Matrix<double, 1, 4> SyntheticParticipant::BalanceGains(
    const core::CartPendulumParams& task) {
  // Linearisation at upright: θ̈ = (g/l) θ + b u, ẍ_c = u; poles chosen slow enough for a
  // person with a visual-motor delay.
  const double w2 = task.gravity_mps2 / task.length_m;
  const double b = CouplingScale(task);
  Eigen::Matrix4d a;
  a << 0, 1, 0, 0, w2, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0;
  Eigen::Vector4d bu(0, b, 0, 1);
  Eigen::Matrix4d c;
  c.col(0) = bu;
  c.col(1) = a * bu;
  c.col(2) = a * a * bu;
  c.col(3) = a * a * a * bu;
  // Ackermann: K = [0 0 0 1] C⁻¹ φ(A), φ(s) = Π (s − p_i).
  const std::array<double, 4> poles{-1.2, -1.6, -2.0, -2.4};
  Eigen::Matrix4d phi = Eigen::Matrix4d::Identity();
  for (const double pole : poles) phi = phi * (a - pole * Eigen::Matrix4d::Identity());
  const Eigen::RowVector4d last(0, 0, 0, 1);
  return last * c.inverse() * phi;
}

double SyntheticParticipant::PolicyCartAcceleration(const ParticipantContext& context,
                                                    const SkillProfile& profile,
                                                    const core::State& x, bool balancing,
                                                    double energy_aim) {
  const auto& task = context.task;
  const double u_sat = task.u_sat_mps2;
  if (balancing) {
    core::State error = x;
    error(core::kTheta) = core::WrapAngle(x(core::kTheta));
    const double u = -(BalanceGains(task) * error)(0);
    return std::clamp(u, -u_sat, u_sat);
  }
  // Energy pumping: E = ½ θ̇² + (g/l)(cos θ − 1) is 0 upright at rest and dE/dt = θ̇ c(u, θ)
  // = b θ̇ cos θ · u, so push along b θ̇ cos θ while energy is missing (against it when there
  // is too much), plus a weak pull of the cart towards the centre of the track.
  const double theta = x(core::kTheta);
  const double rate = x(core::kThetaDot);
  const double energy =
      0.5 * rate * rate + task.gravity_mps2 / task.length_m * (std::cos(theta) - 1.0);
  const double pump_direction = CouplingScale(task) * rate * std::cos(theta) >= 0.0 ? 1.0 : -1.0;
  const double amount = std::clamp(kEnergyGain * (energy_aim - energy), -1.0, 1.0);
  const double swing = profile.swing_accel_fraction * u_sat * amount * pump_direction;
  const double centring = -kCartCentringGain * (x(core::kCartPos) + 0.5 * x(core::kCartVel));
  return std::clamp(swing + centring, -u_sat, u_sat);
}

SyntheticParticipant::SyntheticParticipant(const ParticipantContext& context, double skill,
                                           std::uint64_t seed)
    : context_(context),
      profile_(SkillProfileFor(skill)),
      rng_(seed),
      last_time_s_(-context.period_s),
      muscle_alpha_(1.0 - std::exp(-context.period_s / kMuscleTimeConstantS)),
      noise_rho_(std::exp(-context.period_s / kMotorNoiseTimeConstantS)) {
  gain_ = std::max(0.2, 1.0 + profile_.gain_error_sd * rng_.Normal());
}

void SyntheticParticipant::ObserveTaskState(const core::TaskState& state) {
  // The frame is on screen from the next tick on.
  frames_.Show(last_time_s_ + context_.period_s, state.x);
}

void SyntheticParticipant::Perceive(const detail::DisplayedFrame& frame, double now_s) {
  core::State seen = frame.x;
  seen(core::kTheta) += profile_.angle_noise_rad * rng_.Normal();
  seen(core::kThetaDot) += profile_.rate_noise_radps * rng_.Normal();
  seen(core::kCartPos) += profile_.cart_noise_m * rng_.Normal();
  seen(core::kCartVel) += profile_.cart_rate_noise_mps * rng_.Normal();
  seen(core::kTheta) = core::WrapAngle(seen(core::kTheta));
  // Forward model: where the task is now, given what was seen and what this person has been
  // doing since.
  seen = intentions_.Predict(context_.task, seen, frame.time_s,
                             frame.time_s + profile_.prediction_fraction * (now_s - frame.time_s));
  const double theta = std::abs(seen(core::kTheta));
  if (balancing_) {
    balancing_ = theta < kLeaveBalanceAngleRad;
  } else {
    balancing_ =
        theta < kEnterBalanceAngleRad && std::abs(seen(core::kThetaDot)) < kEnterBalanceRateRadps;
  }
  if (balancing_) {
    aim_until_s_ = -1.0;
  } else if (now_s >= aim_until_s_) {
    energy_aim_ = profile_.energy_aim_mean + profile_.energy_aim_sd * rng_.Normal();
    aim_until_s_ = now_s + profile_.energy_aim_redraw_s;
  }
  double u = PolicyCartAcceleration(context_, profile_, seen, balancing_, energy_aim_);
  if (now_s >= wrong_until_s_ && rng_.Uniform() < profile_.wrong_push_probability) {
    wrong_until_s_ = now_s + profile_.wrong_push_duration_s;
  }
  if (now_s < wrong_until_s_) u = -u;
  intended_u_ = u;
  intentions_.Record(now_s, u);
}

Vec3 SyntheticParticipant::HandleForce(const HandleState& handle) {
  const double now = handle.time_s;
  last_time_s_ = now;
  // Perceive every frame whose delay has passed, oldest first.
  frames_.PerceiveDue(now, profile_.delay_s,
                      [&](const detail::DisplayedFrame& frame) { Perceive(frame, now); });
  const double target = gain_ * (context_.effective_mass_kg / context_.k_cart * intended_u_ +
                                 context_.damping_nspm * handle.velocity_mps[0]);
  force_x_n_ += (target - force_x_n_) * muscle_alpha_;
  noise_state_ =
      noise_state_ * noise_rho_ + std::sqrt(1.0 - noise_rho_ * noise_rho_) * rng_.Normal();
  const double noise = noise_state_ * (profile_.motor_noise_n +
                                       profile_.motor_noise_fraction * std::abs(force_x_n_));
  const double force = std::clamp(force_x_n_ + noise, -context_.max_force_n, context_.max_force_n);
  return {force, 0.0, 0.0};
}

}  // namespace hsc::device
