#include "hsc/core/model/cart_pendulum.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hsc/core/model/sin_cos_shift.hpp"

namespace hsc::core {

std::string_view ToString(Coupling coupling) {
  return coupling == Coupling::kPaper ? "paper" : "physical";
}

Coupling ParseCoupling(std::string_view text) {
  if (text == "paper") return Coupling::kPaper;
  if (text == "physical") return Coupling::kPhysical;
  throw std::invalid_argument("coupling: '" + std::string(text) +
                              "' is not a coupling; expected 'paper' or 'physical'");
}

namespace {

void RequirePositive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("cart-pendulum parameter ") + field + " = " +
                                std::to_string(value) + ": expected a finite value > 0");
  }
}

}  // namespace

void Validate(const CartPendulumParams& params) {
  RequirePositive("gravity_mps2", params.gravity_mps2);
  RequirePositive("length_m", params.length_m);
  RequirePositive("mass_kg", params.mass_kg);
  RequirePositive("u_sat_mps2", params.u_sat_mps2);
  if (!std::isfinite(params.damping) || params.damping < 0.0) {
    throw std::invalid_argument("cart-pendulum parameter damping = " +
                                std::to_string(params.damping) + ": expected a finite value >= 0");
  }
}

double CouplingTerm(const CartPendulumParams& params, double theta_rad, double u) {
  const double c = std::cos(theta_rad);
  return params.coupling == Coupling::kPaper ? u * c : -u * c / params.length_m;
}

State Dynamics(const CartPendulumParams& params, const State& x, double u) {
  const double l = params.length_m;
  const double viscous = params.damping / (params.mass_kg * l * l);
  State f;
  f[kTheta] = x[kThetaDot];
  f[kThetaDot] = params.gravity_mps2 / l * std::sin(x[kTheta]) +
                 CouplingTerm(params, x[kTheta], u) - viscous * x[kThetaDot];
  f[kCartPos] = x[kCartVel];
  f[kCartVel] = u;
  return f;
}

void DynamicsJacobians(const CartPendulumParams& params, const State& x, double u, StateJacobian* a,
                       InputJacobian* b) {
  const double l = params.length_m;
  const double s = std::sin(x[kTheta]);
  const double c = std::cos(x[kTheta]);
  const bool paper = params.coupling == Coupling::kPaper;
  a->setZero();
  (*a)(kTheta, kThetaDot) = 1.0;
  (*a)(kThetaDot, kTheta) = params.gravity_mps2 / l * c + (paper ? -u * s : u * s / l);
  (*a)(kThetaDot, kThetaDot) = -params.damping / (params.mass_kg * l * l);
  (*a)(kCartPos, kCartVel) = 1.0;
  b->setZero();
  (*b)[kThetaDot] = paper ? c : -c / l;
  (*b)[kCartVel] = 1.0;
}

namespace {

// Dynamics with the parameters' quotients taken once, at an angle given by its sine s and
// cosine c (θ itself does not enter f).
struct DynamicsOf {
  explicit DynamicsOf(const CartPendulumParams& params)
      : g_over_l(params.gravity_mps2 / params.length_m),
        viscous(params.damping / (params.mass_kg * params.length_m * params.length_m)),
        length_m(params.length_m),
        paper(params.coupling == Coupling::kPaper) {}

  State operator()(const State& x, double s, double c, double u) const {
    const double coupling = paper ? u * c : -u * c / length_m;
    State f;
    f[kTheta] = x[kThetaDot];
    f[kThetaDot] = g_over_l * s + coupling - viscous * x[kThetaDot];
    f[kCartPos] = x[kCartVel];
    f[kCartVel] = u;
    return f;
  }

  double g_over_l;
  double viscous;
  double length_m;
  bool paper;
};

}  // namespace

State Rk4Step(const CartPendulumParams& params, const State& x, double u, double dt_s) {
  const DynamicsOf dynamics(params);
  const double half_dt = 0.5 * dt_s;
  const double theta = x[kTheta];
  // The stages' angles are θ plus a fraction of a step: their sines and cosines by angle
  // addition from those of θ (sin_cos_shift.hpp), one libm call a step instead of four.
  const double s1 = std::sin(theta);
  const double c1 = std::cos(theta);
  double s2, c2, s3, c3, s4, c4;
  const State k1 = dynamics(x, s1, c1, u);
  ShiftSinCos(theta, s1, c1, half_dt * k1[kTheta], &s2, &c2);
  const State k2 = dynamics(x + half_dt * k1, s2, c2, u);
  ShiftSinCos(theta, s1, c1, half_dt * k2[kTheta], &s3, &c3);
  const State k3 = dynamics(x + half_dt * k2, s3, c3, u);
  ShiftSinCos(theta, s1, c1, dt_s * k3[kTheta], &s4, &c4);
  const State k4 = dynamics(x + dt_s * k3, s4, c4, u);
  State next = x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  next[kTheta] = WrapAngle(next[kTheta]);
  return next;
}

double BobOffsetX(const CartPendulumParams& params, double theta_rad) {
  const double offset = params.length_m * std::sin(theta_rad);
  return params.coupling == Coupling::kPaper ? -offset : offset;
}

}  // namespace hsc::core
