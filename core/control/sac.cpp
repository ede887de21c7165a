#include "hsc/core/control/sac.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

[[noreturn]] void Reject(const char* field, double value, const char* expected) {
  throw std::invalid_argument(std::string("SAC parameter ") + field + " = " +
                              std::to_string(value) + ": expected " + expected);
}

double StepOf(const SacParams& params, double period_s) {
  return period_s / params.steps_per_period;
}

}  // namespace

SacParams SacDefaultsFor(Coupling coupling) {
  SacParams params;
  if (coupling == Coupling::kPhysical) params.horizon_s = 2.0;
  return params;
}

void Validate(const SacParams& params, double period_s) {
  if (!std::isfinite(period_s) || period_s <= 0.0) {
    Reject("period_s", period_s, "a finite period > 0");
  }
  if (params.steps_per_period < 1 || params.steps_per_period > 100) {
    Reject("steps_per_period", params.steps_per_period, "an integer in [1, 100]");
  }
  if (!std::isfinite(params.horizon_s) ||
      params.horizon_s < period_s / params.steps_per_period * params.steps_per_period ||
      params.horizon_s > 10.0) {
    Reject("horizon_s", params.horizon_s, "at least one filter period and at most 10 s");
  }
  if (!std::isfinite(params.gamma) || params.gamma >= 0.0) {
    Reject("gamma", params.gamma, "a finite value < 0");
  }
  if (!std::isfinite(params.beta) || params.beta <= 0.0) {
    Reject("beta", params.beta, "a finite value > 0");
  }
  if (!std::isfinite(params.lambda0_s) || params.lambda0_s <= 0.0) {
    Reject("lambda0_s", params.lambda0_s, "a finite duration > 0");
  }
  if (!std::isfinite(params.omega) || params.omega <= 0.0 || params.omega >= 1.0) {
    Reject("omega", params.omega, "a value in (0, 1)");
  }
  if (params.line_search_steps < 1 || params.line_search_steps > 30) {
    Reject("line_search_steps", params.line_search_steps, "an integer in [1, 30]");
  }
}

int SacHorizonSteps(const SacParams& params, double period_s) {
  const double step = StepOf(params, period_s);
  return std::max(params.steps_per_period, static_cast<int>(std::lround(params.horizon_s / step)));
}

double SacOptimalAction(double rho_dot_h, double u1, double alpha_d, double r_control) {
  const double lambda = rho_dot_h * rho_dot_h;
  return (lambda * u1 + rho_dot_h * alpha_d) / (lambda + r_control);
}

SacWorkspace::SacWorkspace(const SacParams& params, double period_s) {
  const int steps = SacHorizonSteps(params, period_s);
  const double step = StepOf(params, period_s);
  for (Horizon& buffer : buffers) ResizeHorizon(steps, step, &buffer);
  time_penalty.resize(steps);
  for (int k = 0; k < steps; ++k) time_penalty[k] = std::pow(k * step, params.beta);
  duration_steps.resize(params.line_search_steps);
  for (int i = 0; i < params.line_search_steps; ++i) {
    const double lambda = params.lambda0_s * std::pow(params.omega, i);
    duration_steps[i] = std::max(1, static_cast<int>(std::lround(lambda / step)));
  }
}

void ResetSac(SacWorkspace* workspace) {
  workspace->has_schedule = false;
  workspace->kept = 0;
}

void SeedSacSchedule(std::span<const double> schedule, SacWorkspace* workspace) {
  std::vector<double>& u = workspace->buffers[workspace->kept].u;
  const std::size_t n = std::min(u.size(), schedule.size());
  std::copy(schedule.begin(), schedule.begin() + static_cast<std::ptrdiff_t>(n), u.begin());
  std::fill(u.begin() + static_cast<std::ptrdiff_t>(n), u.end(), 0.0);
  workspace->has_schedule = true;
}

void SacStep(const CartPendulumParams& model, const CostParams& cost, const SacParams& params,
             const State& x, SacWorkspace* workspace, SacStepInfo* info,
             CompanionHorizon* companion) {
  Horizon& nominal = workspace->buffers[workspace->kept];
  const int n = nominal.steps;
  const int shift = params.steps_per_period;
  const double r = cost.r_control;
  const double u_sat = model.u_sat_mps2;
  const double coupling = model.coupling == Coupling::kPaper ? 1.0 : -1.0 / model.length_m;

  // 1. Nominal schedule: the previous one shifted by t_s, zero where unknown.
  std::vector<double>& u1 = nominal.u;
  if (workspace->has_schedule) {
    std::copy(u1.begin() + std::min(shift, n), u1.end(), u1.begin());
    std::fill(u1.end() - std::min(shift, n), u1.end(), 0.0);
  } else {
    std::fill(u1.begin(), u1.end(), 0.0);
  }
  workspace->has_schedule = true;

  // 2. Simulate under u1; J1. 3. Adjoint backwards (SAC's running cost has the state cost's
  // gradient). A companion goes in the second lane of both.
  SetHorizonStart(x, &nominal);
  if (companion == nullptr) {
    SimulateHorizon(model, cost, r, 0, std::numeric_limits<double>::infinity(), &nominal);
    ComputeAdjoint(model, cost, nominal, nominal.rho);
  } else {
    SetHorizonStart(x, companion->horizon);
    const double r_lanes[2] = {r, 0.0};
    Horizon* const lanes[2] = {&nominal, companion->horizon};
    SimulateHorizons(model, cost, r_lanes, lanes);
    const Horizon* const read[2] = {&nominal, companion->horizon};
    const std::span<State> rho[2] = {nominal.rho, companion->rho};
    ComputeAdjoints(model, cost, read, rho);
    companion->computed = true;
  }
  nominal.adjoint_valid = true;
  const double j1 = nominal.cost;

  // 4. Desired sensitivity.
  const double alpha_d = params.gamma * j1;

  // 5–6. u2* at the nodes and the application time τ.
  int tau = 0;
  double best = std::numeric_limits<double>::infinity();
  double u2_tau = 0.0;
  double djdl_tau = 0.0;
  for (int k = 0; k < n; ++k) {
    const double rho_h =
        nominal.rho[k][kThetaDot] * coupling * nominal.cos_theta[k] + nominal.rho[k][kCartVel];
    const double u2 = SacOptimalAction(rho_h, u1[k], alpha_d, r);
    const double djdl = rho_h * (u2 - u1[k]);
    const double score = std::abs(u2) + djdl + workspace->time_penalty[k];
    if (score < best) {
      best = score;
      tau = k;
      u2_tau = u2;
      djdl_tau = djdl;
    }
  }

  *info = SacStepInfo{};
  info->nominal_cost = j1;
  info->kept_cost = j1;
  if (djdl_tau < 0.0) {
    info->application_step = tau;
    // 7. Saturate.
    const double action = std::clamp(u2_tau, -u_sat, u_sat);
    info->action = action;
    // 8. Duration line search, kCandidateLanes durations at a time (longest first); a
    // candidate stops simulating once its cost reaches J1, and the first that stays below wins.
    const auto& durations = workspace->duration_steps;
    const int count = static_cast<int>(durations.size());
    for (int first = 0; first < count && !info->inserted; first += kCandidateLanes) {
      CandidateSchedule batch[kCandidateLanes];
      Horizon* out[kCandidateLanes];
      int out_index[kCandidateLanes];
      const int lanes = std::min(kCandidateLanes, count - first);
      for (int j = 0, b = 0; j < lanes; ++j, ++b) {
        const int duration = durations[first + j];
        batch[j].begin = std::max(0, tau - duration / 2);
        batch[j].end = std::min(n, tau - duration / 2 + duration);
        batch[j].action = action;
        if (b == workspace->kept) ++b;
        out_index[j] = b;
        out[j] = &workspace->buffers[b];
      }
      const int winner = SimulateCandidates(model, cost, r, nominal, std::span(batch, lanes), j1,
                                            std::span(out, lanes));
      if (winner >= 0) {
        info->inserted = true;
        info->duration_steps = batch[winner].end - batch[winner].begin;
        info->kept_cost = out[winner]->cost;
        workspace->kept = out_index[winner];
      }
    }
  }
  // 9. The kept schedule's value at t0.
  info->u_c = workspace->buffers[workspace->kept].u[0];
}

}  // namespace hsc::core
