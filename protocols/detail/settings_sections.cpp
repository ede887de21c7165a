#include "hsc/protocols/detail/settings_sections.hpp"

#include <array>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hsc::protocols::detail {
namespace {

// The RMS variant by core's parser. Protocol files spelled it "angle" and "full_state" until the
// format took core's spellings (FORMAT.md, "Retired spellings"); a study's stored copy keeps the
// text it was created with, so only there are those read as what they meant.
core::RmsVariant ReadRmsVariant(const Context& c, const Json& value, const std::string& pointer) {
  if (c.stored_study() && value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    if (text == "angle") return core::RmsVariant::kAngleOnly;
    if (text == "full_state") return core::RmsVariant::kFullState;
  }
  return ReadCoreEnum(c, value, pointer,
                      {core::RmsVariant::kAngleOnly, core::RmsVariant::kFullState},
                      &core::ParseRmsVariant);
}

// A reader of a number within `range`, for Optionally.
auto Number(const Context& c, const std::string& what, Range range) {
  return [&c, what, range](const Json& v, const std::string& p) {
    return ReadNumber(c, v, p, what, range);
  };
}

// A section's values must also pass core's own checks, the rules a session applies when it
// starts (written once, in core): a file they refuse is refused when it is loaded, not at the
// robot. The file's own ranges above only say what a field can hold.
template <typename Params>
void CheckWithCore(const Context& c, const std::string& pointer, const Params& params) {
  try {
    core::Validate(params);
  } catch (const std::invalid_argument& e) {
    c.Fail(pointer, std::string("expected values core accepts: ") + e.what());
  }
}

}  // namespace

core::CriterionParams ReadCriterion(const Context& c, const Json& value, const std::string& pointer,
                                    bool shadow) {
  if (!value.is_object()) c.Fail(pointer, "expected an object, got " + Describe(value));
  const auto type_it = value.find("type");
  if (type_it == value.end()) c.Fail(pointer, "missing required key \"type\"");
  core::CriterionParams criterion;
  criterion.kind = ReadCoreEnum(
      c, *type_it, Child(pointer, "type"),
      {core::CriterionKind::kNone, core::CriterionKind::kMig, core::CriterionKind::kOcip},
      &core::ParseCriterionKind);
  switch (criterion.kind) {
    case core::CriterionKind::kNone: {
      if (shadow) {
        c.Fail(Child(pointer, "type"),
               "expected a criterion to evaluate (\"mig\" or \"ocip\"), got \"none\"");
      }
      const ObjectReader o(c, value, pointer, {"type"});
      break;
    }
    case core::CriterionKind::kMig: {
      const ObjectReader o(c, value, pointer, {"type", "nominal"});
      Optionally(o, "nominal", &criterion.mig_nominal, [&](const Json& v, const std::string& p) {
        return ReadCoreEnum(c, v, p, {core::MigNominal::kZero, core::MigNominal::kController},
                            &core::ParseMigNominal);
      });
      break;
    }
    case core::CriterionKind::kOcip: {
      const ObjectReader o(c, value, pointer, {"type", "gamma_rad", "indifference_deadband_mps2"});
      Optionally(o, "gamma_rad", &criterion.ocip_cone_angle_rad,
                 Number(c, "an angle (rad)", Range{0.0, false, std::numbers::pi, true}));
      // The file states the band or leaves it out; leaving it out turns it off.
      if (const Json* band = o.Optional("indifference_deadband_mps2")) {
        criterion.ocip_indifference_enabled = true;
        criterion.ocip_indifference_mps2 =
            ReadNumber(c, *band, o.Pointer("indifference_deadband_mps2"), "an acceleration (m/s^2)",
                       Positive());
      }
      break;
    }
  }
  CheckWithCore(c, pointer, criterion);
  return criterion;
}

TaskSection ReadTask(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"coupling", "gravity_mps2", "length_m", "mass_kg", "damping", "u_sat_mps2",
                        "initial_theta_rad", "track_half_length_m", "cart_per_arm"});
  TaskSection t;
  Optionally(o, "coupling", &t.model.coupling, [&](const Json& v, const std::string& p) {
    return ReadCoreEnum(c, v, p, {core::Coupling::kPaper, core::Coupling::kPhysical},
                        &core::ParseCoupling);
  });
  Optionally(o, "gravity_mps2", &t.model.gravity_mps2,
             Number(c, "an acceleration (m/s^2)", Positive()));
  Optionally(o, "length_m", &t.model.length_m, Number(c, "a length (m)", Positive()));
  Optionally(o, "mass_kg", &t.model.mass_kg, Number(c, "a mass (kg)", Positive()));
  Optionally(o, "damping", &t.model.damping, Number(c, "a damping (N m s/rad)", NonNegative()));
  Optionally(o, "u_sat_mps2", &t.model.u_sat_mps2,
             Number(c, "an acceleration (m/s^2)", Positive()));
  Optionally(o, "initial_theta_rad", &t.settings.initial_theta_rad,
             Number(c, "an angle (rad)", Range{-std::numbers::pi, false, std::numbers::pi, true}));
  Optionally(o, "track_half_length_m", &t.settings.track_half_length_m,
             Number(c, "a length (m)", Positive()));
  Optionally(o, "cart_per_arm", &t.settings.cart_per_arm, Number(c, "a scale (m/m)", Positive()));
  return t;
}

core::NominalControllerParams ReadController(const Context& c, const Json& value,
                                             const std::string& pointer,
                                             const core::CartPendulumParams& model) {
  const ObjectReader o(c, value, pointer, {"filter_period_s", "sac", "lqr_handover"});
  // Core's defaults for the task's coupling (the physical one needs a longer SAC horizon).
  core::NominalControllerParams s = core::NominalControllerDefaults(model.coupling);
  s.model = model;
  Optionally(o, "filter_period_s", &s.period_s,
             Number(c, "a period (s)", Range{0.0, false, 1.0, true}));
  if (const Json* sac = o.Optional("sac")) {
    const ObjectReader so(
        c, *sac, o.Pointer("sac"),
        {"horizon_s", "gamma", "beta", "lambda0_s", "omega", "k_max", "q_diag", "r"});
    core::SacParams& a = s.sac;
    Optionally(so, "horizon_s", &a.horizon_s,
               Number(c, "a horizon (s)", Range{s.period_s, true, 60.0, true}));
    Optionally(
        so, "gamma", &a.gamma,
        Number(c, "a number", Range{-std::numeric_limits<double>::infinity(), true, 0.0, false}));
    Optionally(so, "beta", &a.beta, Number(c, "an exponent", Positive()));
    Optionally(so, "lambda0_s", &a.lambda0_s,
               Number(c, "a duration (s)", Range{0.0, false, 60.0, true}));
    Optionally(so, "omega", &a.omega, Number(c, "a factor", Range{0.0, false, 1.0, false}));
    // The file names the last line-search step k_max; core counts the durations, k = 0 … k_max.
    Optionally(so, "k_max", &a.line_search_steps, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a line-search step count", 0, 30) + 1;
    });
    if (const Json* q = so.Optional("q_diag")) {
      const std::string p = so.Pointer("q_diag");
      if (!q->is_array() || q->size() != 4) {
        c.Fail(p, "expected an array of 4 weights >= 0 (theta, theta_dot, x_c, x_c_dot), got " +
                      (q->is_array() ? std::to_string(q->size()) + " elements" : Describe(*q)));
      }
      const std::array<double*, 4> weights{&s.cost.q_theta, &s.cost.q_theta_dot, &s.cost.q_cart_pos,
                                           &s.cost.q_cart_vel};
      for (std::size_t i = 0; i < weights.size(); ++i) {
        *weights[i] = ReadNumber(c, (*q)[i], Child(p, i), "a weight", NonNegative());
      }
    }
    Optionally(so, "r", &s.cost.r_control, Number(c, "a weight", Positive()));
  }
  // The upright LQR pursues SAC's running cost: the same Q and R (ARCHITECTURE §3: no hand-tuned
  // gains), so the file has no LQR weights of its own.
  s.lqr = core::LqrParams{s.cost.q_theta, s.cost.q_theta_dot, s.cost.q_cart_pos, s.cost.q_cart_vel,
                          s.cost.r_control};
  if (const Json* lqr = o.Optional("lqr_handover")) {
    const ObjectReader lo(c, *lqr, o.Pointer("lqr_handover"),
                          {"enter_abs_theta_rad", "enter_abs_theta_dot_radps", "exit_abs_theta_rad",
                           "exit_abs_theta_dot_radps"});
    core::HandoverParams& h = s.handover;
    Optionally(lo, "enter_abs_theta_rad", &h.enter_theta_rad,
               Number(c, "an angle (rad)", Positive()));
    Optionally(lo, "enter_abs_theta_dot_radps", &h.enter_theta_dot_radps,
               Number(c, "a rate (rad/s)", Positive()));
    Optionally(lo, "exit_abs_theta_rad", &h.exit_theta_rad,
               Number(c, "an angle (rad)", Positive()));
    Optionally(lo, "exit_abs_theta_dot_radps", &h.exit_theta_dot_radps,
               Number(c, "a rate (rad/s)", Positive()));
    if (h.exit_theta_rad < h.enter_theta_rad) {
      c.Fail(lo.Pointer("exit_abs_theta_rad"),
             "expected an angle >= enter_abs_theta_rad (" + FormatNumber(h.enter_theta_rad) +
                 ") for hysteresis, got " + FormatNumber(h.exit_theta_rad));
    }
    if (h.exit_theta_dot_radps < h.enter_theta_dot_radps) {
      c.Fail(lo.Pointer("exit_abs_theta_dot_radps"),
             "expected a rate >= enter_abs_theta_dot_radps (" +
                 FormatNumber(h.enter_theta_dot_radps) + ") for hysteresis, got " +
                 FormatNumber(h.exit_theta_dot_radps));
    }
  }
  CheckWithCore(c, pointer, s);
  return s;
}

core::MetricParams ReadMetrics(const Context& c, const Json& value, const std::string& pointer,
                               double filter_period_s) {
  const ObjectReader o(c, value, pointer,
                       {"success_region", "ergodic", "pra_deadband_mps2", "rms_variant"});
  core::MetricParams m;
  m.sample_period_s = filter_period_s;
  if (const Json* region = o.Optional("success_region")) {
    const ObjectReader r(c, *region, o.Pointer("success_region"),
                         {"abs_theta_rad", "abs_theta_dot_radps"});
    Optionally(r, "abs_theta_rad", &m.region_theta_rad,
               Number(c, "an angle (rad)", Range{0.0, false, std::numbers::pi, true}));
    Optionally(r, "abs_theta_dot_radps", &m.region_theta_dot_radps,
               Number(c, "a rate (rad/s)", Positive()));
  }
  if (const Json* ergodic = o.Optional("ergodic")) {
    const ObjectReader e(c, *ergodic, o.Pointer("ergodic"), {"k", "theta_dot_limit_radps"});
    Optionally(e, "k", &m.ergodic_basis_per_dim, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a basis size K", 1, 64);
    });
    Optionally(e, "theta_dot_limit_radps", &m.ergodic_theta_dot_half_range_radps,
               Number(c, "a rate (rad/s)", Positive()));
  }
  Optionally(o, "pra_deadband_mps2", &m.pra_deadband_mps2,
             Number(c, "an acceleration (m/s^2)", NonNegative()));
  Optionally(o, "rms_variant", &m.rms_variant,
             [&](const Json& v, const std::string& p) { return ReadRmsVariant(c, v, p); });
  CheckWithCore(c, pointer, m);
  return m;
}

}  // namespace hsc::protocols::detail
