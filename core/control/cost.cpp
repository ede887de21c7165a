#include "hsc/core/control/cost.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

void RequireWeight(const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("cost parameter ") + field + " = " +
                                std::to_string(value) + ": expected a finite weight >= 0");
  }
}

double Quadratic(double w0, double w1, double w2, double w3, const State& e) {
  return 0.5 * (w0 * e[0] * e[0] + w1 * e[1] * e[1] + w2 * e[2] * e[2] + w3 * e[3] * e[3]);
}

}  // namespace

void Validate(const CostParams& params) {
  RequireWeight("q_theta", params.q_theta);
  RequireWeight("q_theta_dot", params.q_theta_dot);
  RequireWeight("q_cart_pos", params.q_cart_pos);
  RequireWeight("q_cart_vel", params.q_cart_vel);
  RequireWeight("p_theta", params.p_theta);
  RequireWeight("p_theta_dot", params.p_theta_dot);
  RequireWeight("p_cart_pos", params.p_cart_pos);
  RequireWeight("p_cart_vel", params.p_cart_vel);
  if (!std::isfinite(params.r_control) || params.r_control <= 0.0) {
    throw std::invalid_argument("cost parameter r_control = " + std::to_string(params.r_control) +
                                ": expected a finite weight > 0");
  }
}

State StateError(const State& x) {
  State e = x;
  e[kTheta] = WrapAngle(x[kTheta]);
  return e;
}

double StateCost(const CostParams& params, const State& x) {
  return Quadratic(params.q_theta, params.q_theta_dot, params.q_cart_pos, params.q_cart_vel,
                   StateError(x));
}

State StateCostGradient(const CostParams& params, const State& x) {
  const State e = StateError(x);
  return State(params.q_theta * e[0], params.q_theta_dot * e[1], params.q_cart_pos * e[2],
               params.q_cart_vel * e[3]);
}

double TerminalCost(const CostParams& params, const State& x) {
  return Quadratic(params.p_theta, params.p_theta_dot, params.p_cart_pos, params.p_cart_vel,
                   StateError(x));
}

State TerminalCostGradient(const CostParams& params, const State& x) {
  const State e = StateError(x);
  return State(params.p_theta * e[0], params.p_theta_dot * e[1], params.p_cart_pos * e[2],
               params.p_cart_vel * e[3]);
}

double SacRunningCost(const CostParams& params, const State& x, double u) {
  return StateCost(params, x) + 0.5 * params.r_control * u * u;
}

}  // namespace hsc::core
