#pragma once

// The cart-pendulum task model (ARCHITECTURE §3, the paper's eq. 4): state, parameters, dynamics,
// analytic Jacobians, RK4 and angle wrapping. Pure computation; every function is real-time
// safe (no allocation, no I/O).

#include <Eigen/Core>

#include <string_view>

namespace hsc::core {

/// State x = [θ (rad, 0 upright, wrapped to (−π, π]), θ̇ (rad/s), x_c (m), ẋ_c (m/s)].
using State = Eigen::Matrix<double, 4, 1>;
/// D_x f, 4×4.
using StateJacobian = Eigen::Matrix<double, 4, 4>;
/// D_u f for the scalar cart acceleration, 4×1.
using InputJacobian = Eigen::Matrix<double, 4, 1>;

/// Indices into State.
enum StateIndex : int { kTheta = 0, kThetaDot = 1, kCartPos = 2, kCartVel = 3 };

/// How the cart's acceleration u enters the pendulum's angular acceleration.
///  - kPaper:    c(u, θ) =  u cos θ      (the paper's eq. 4; the default). Drawn with the bob at
///               (x_c − l sin θ, l cos θ).
///  - kPhysical: c(u, θ) = −u cos θ / l  (the lab's code). Drawn with the bob at
///               (x_c + l sin θ, l cos θ).
/// Either way, accelerating the cart to the right tips an upright pendulum to the left.
enum class Coupling { kPaper, kPhysical };

/// "paper" or "physical".
std::string_view ToString(Coupling coupling);
/// Inverse of ToString; throws std::invalid_argument naming the text and the accepted values.
Coupling ParseCoupling(std::string_view text);

/// Every parameter of the task model. Stored with each trial.
struct CartPendulumParams {
  double gravity_mps2 = 9.81;
  double length_m = 2.0;
  double mass_kg = 0.1;
  double damping = 0.1;  ///< b in b/(m l²) θ̇, N·m·s/rad.
  Coupling coupling = Coupling::kPaper;
  double u_sat_mps2 = 20.0;  ///< Saturation of the cart acceleration input.
  bool operator==(const CartPendulumParams&) const = default;
};

/// Throws std::invalid_argument naming the field when a parameter is not finite or not
/// positive.
void Validate(const CartPendulumParams& params);

/// Wraps an angle to (−π, π]. Inline: the horizon integrators call it at every node.
///
/// The value is that of fmod(θ + π, 2π), moved into (0, 2π], minus π. Within two turns of the
/// interval fmod's exact remainder is a ± 2π, which the subtraction gives exactly (Sterbenz:
/// |a| is within a factor two of 2π), so those angles (the unwrapped horizons') skip the call
/// with the same bits.
inline double WrapAngle(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  const double a = angle_rad + kPi;
  double wrapped;
  if (a >= kTwoPi && a <= 2.0 * kTwoPi) {
    wrapped = a - kTwoPi;
  } else if (a > -kTwoPi && a <= 0.0) {
    wrapped = a;
  } else if (a > -2.0 * kTwoPi && a <= -kTwoPi) {
    wrapped = a + kTwoPi;
  } else {
    wrapped = std::fmod(a, kTwoPi);
  }
  if (wrapped <= 0.0) wrapped += kTwoPi;
  return wrapped - kPi;
}

/// c(u, θ) and its derivatives for the chosen coupling.
double CouplingTerm(const CartPendulumParams& params, double theta_rad, double u);

/// f(x, u).
State Dynamics(const CartPendulumParams& params, const State& x, double u);

/// Analytic D_x f (a) and D_u f (b) at (x, u).
void DynamicsJacobians(const CartPendulumParams& params, const State& x, double u, StateJacobian* a,
                       InputJacobian* b);

/// One classical Runge–Kutta step of length dt_s with u held constant; θ is wrapped after the
/// step.
State Rk4Step(const CartPendulumParams& params, const State& x, double u, double dt_s);

/// Horizontal offset of the bob from the cart for the chosen coupling (m): −l sin θ for kPaper,
/// +l sin θ for kPhysical. The bob's height above the pivot is l cos θ in both.
double BobOffsetX(const CartPendulumParams& params, double theta_rad);

}  // namespace hsc::core
