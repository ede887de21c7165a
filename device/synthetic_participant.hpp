#pragma once

// A synthetic participant (ARCHITECTURE §4): a person who sees only the displayed task state,
// through a visual-motor delay, and pushes the handle with an energy-pumping swing-up and a
// balancing policy of their own. Skill in [0, 1] sets the delay, perception and motor noise,
// a gain error (drawn once per person) and occasional wrong-direction pushes. It never sees
// u_c, ρ, the criterion, the acceptance or the success region. Seeded; all state inside.
//
// How it works, per displayed frame that has become old enough (now − delay):
//  perceive the frame with noise → predict it forward by the delay with the task model and
//  the pushes it intended since (an internal forward model with an efference copy) → choose
//  swing-up or balance (hysteresis) → intended cart acceleration. Per device tick: force = gain ·
//  (M/k_cart · u
//  + D · v_handle), through a 40 ms muscle lag, plus low-pass motor noise, limited to
//  max_force_n.

#include <cstdint>

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/device/detail/visual_motor_memory.hpp"
#include "hsc/device/participant.hpp"
#include "hsc/device/rng.hpp"

namespace hsc::device {

/// What skill sets (all derived from skill ∈ [0, 1] by SkillProfileFor).
struct SkillProfile {
  double delay_s = 0.0;                 ///< Visual-motor delay.
  double angle_noise_rad = 0.0;         ///< Perception noise σ on θ, per frame.
  double rate_noise_radps = 0.0;        ///< … on θ̇.
  double cart_noise_m = 0.0;            ///< … on x_c (task metres).
  double cart_rate_noise_mps = 0.0;     ///< … on ẋ_c.
  double motor_noise_fraction = 0.0;    ///< Motor noise σ as a fraction of the force.
  double motor_noise_n = 0.0;           ///< … plus this much (N).
  double gain_error_sd = 0.0;           ///< σ of the person's force gain about 1.
  double wrong_push_probability = 0.0;  ///< Per perceived frame: start pushing the wrong way.
  double wrong_push_duration_s = 0.0;
  double swing_accel_fraction = 0.0;  ///< Swing-up pushes up to this fraction of u_sat.
  /// The energy the person pumps towards (E = ½θ̇² + (g/l)(cos θ − 1), 0 upright at rest) is
  /// misjudged: an aim ~ Normal(mean, sd) (rad²/s²), drawn anew every time a swing-up starts
  /// and every energy_aim_redraw_s while it lasts. Too much energy swings through the top
  /// too fast to be caught; too little never gets there.
  double energy_aim_mean = 0.0;
  double energy_aim_sd = 0.0;
  double energy_aim_redraw_s = 3.0;
  /// How much of the delay the person's forward model predicts ahead (1: all of it). The rest
  /// is acted on as if it were now.
  double prediction_fraction = 1.0;
};

/// @throws std::invalid_argument unless skill ∈ [0, 1].
SkillProfile SkillProfileFor(double skill);

class SyntheticParticipant final : public Participant {
 public:
  /// @throws std::invalid_argument unless skill ∈ [0, 1].
  SyntheticParticipant(const ParticipantContext& context, double skill, std::uint64_t seed);

  void ObserveTaskState(const core::TaskState& state) override;
  Vec3 HandleForce(const HandleState& handle) override;

  /// The policy alone (no delay, noise or errors): the cart acceleration (m/s²) this person
  /// aims for at state x; `balancing` selects the balance law, else energy pumping.
  static double PolicyCartAcceleration(const ParticipantContext& context,
                                       const SkillProfile& profile, const core::State& x,
                                       bool balancing, double energy_aim = 0.0);
  /// Balance-law gains K (u = −K x), by pole placement on the linearisation at upright.
  static Eigen::Matrix<double, 1, 4> BalanceGains(const core::CartPendulumParams& task);

  const SkillProfile& profile() const { return profile_; }
  double gain() const { return gain_; }
  /// The intended cart acceleration in force now (after a wrong-direction flip, if any).
  double intended_accel_mps2() const { return intended_u_; }
  bool balancing() const { return balancing_; }

 private:
  void Perceive(const detail::DisplayedFrame& frame, double now_s);

  ParticipantContext context_;
  SkillProfile profile_;
  Rng rng_;
  double gain_ = 1.0;
  detail::DelayedFrames frames_;
  double last_time_s_;
  double intended_u_ = 0.0;
  detail::EfferenceCopy intentions_;
  bool balancing_ = false;
  double wrong_until_s_ = -1.0;
  double energy_aim_ = 0.0;
  double aim_until_s_ = -1.0;
  double force_x_n_ = 0.0;
  double noise_state_ = 0.0;
  double muscle_alpha_;
  double noise_rho_;
};

}  // namespace hsc::device
