#include "hsc/protocols/detail/settings_sections.hpp"

#include <cstddef>
#include <limits>
#include <numbers>

namespace hsc::protocols::detail {

CriterionSettings ReadCriterion(const Context& c, const Json& value, const std::string& pointer,
                                bool shadow) {
  if (!value.is_object()) c.Fail(pointer, "expected an object, got " + Describe(value));
  const auto type_it = value.find("type");
  if (type_it == value.end()) c.Fail(pointer, "missing required key \"type\"");
  CriterionSettings criterion;
  criterion.type = ReadChoice<CriterionType>(c, *type_it, Child(pointer, "type"),
                                             {{"none", CriterionType::kNone},
                                              {"mig", CriterionType::kMig},
                                              {"ocip", CriterionType::kOcip}});
  switch (criterion.type) {
    case CriterionType::kNone: {
      if (shadow) {
        c.Fail(Child(pointer, "type"),
               "expected a criterion to evaluate (\"mig\" or \"ocip\"), got \"none\"");
      }
      const ObjectReader o(c, value, pointer, {"type"});
      break;
    }
    case CriterionType::kMig: {
      const ObjectReader o(c, value, pointer, {"type", "nominal"});
      Optionally(o, "nominal", &criterion.mig.nominal, [&](const Json& v, const std::string& p) {
        return ReadChoice<MigNominal>(
            c, v, p, {{"zero", MigNominal::kZero}, {"controller", MigNominal::kController}});
      });
      break;
    }
    case CriterionType::kOcip: {
      const ObjectReader o(c, value, pointer, {"type", "gamma_rad", "indifference_deadband_mps2"});
      Optionally(
          o, "gamma_rad", &criterion.ocip.gamma_rad, [&](const Json& v, const std::string& p) {
            return ReadNumber(c, v, p, "an angle (rad)", Range{0.0, false, std::numbers::pi, true});
          });
      if (const Json* band = o.Optional("indifference_deadband_mps2")) {
        criterion.ocip.indifference_deadband_mps2 =
            ReadNumber(c, *band, o.Pointer("indifference_deadband_mps2"), "an acceleration (m/s^2)",
                       Positive());
      }
      break;
    }
  }
  return criterion;
}

TaskSettings ReadTask(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"coupling", "gravity_mps2", "length_m", "mass_kg", "damping", "u_sat_mps2",
                        "initial_theta_rad", "track_half_length_m", "cart_per_arm"});
  TaskSettings t;
  Optionally(o, "coupling", &t.model.coupling, [&](const Json& v, const std::string& p) {
    return ReadCoreEnum(c, v, p, {core::Coupling::kPaper, core::Coupling::kPhysical},
                        &core::ParseCoupling);
  });
  const auto number = [&](const std::string& what, Range range) {
    return [&c, what, range](const Json& v, const std::string& p) {
      return ReadNumber(c, v, p, what, range);
    };
  };
  Optionally(o, "gravity_mps2", &t.model.gravity_mps2,
             number("an acceleration (m/s^2)", Positive()));
  Optionally(o, "length_m", &t.model.length_m, number("a length (m)", Positive()));
  Optionally(o, "mass_kg", &t.model.mass_kg, number("a mass (kg)", Positive()));
  Optionally(o, "damping", &t.model.damping, number("a damping (N m s/rad)", NonNegative()));
  Optionally(o, "u_sat_mps2", &t.model.u_sat_mps2, number("an acceleration (m/s^2)", Positive()));
  Optionally(o, "initial_theta_rad", &t.initial_theta_rad,
             number("an angle (rad)", Range{-std::numbers::pi, false, std::numbers::pi, true}));
  Optionally(o, "track_half_length_m", &t.track_half_length_m, number("a length (m)", Positive()));
  Optionally(o, "cart_per_arm", &t.cart_per_arm, number("a scale (m/m)", Positive()));
  return t;
}

ControllerSettings ReadController(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer, {"filter_period_s", "sac", "lqr_handover"});
  ControllerSettings s;
  const auto number = [&](const std::string& what, Range range) {
    return [&c, what, range](const Json& v, const std::string& p) {
      return ReadNumber(c, v, p, what, range);
    };
  };
  Optionally(o, "filter_period_s", &s.filter_period_s,
             number("a period (s)", Range{0.0, false, 1.0, true}));
  if (const Json* sac = o.Optional("sac")) {
    const ObjectReader so(
        c, *sac, o.Pointer("sac"),
        {"horizon_s", "gamma", "beta", "lambda0_s", "omega", "k_max", "q_diag", "r"});
    SacSettings& a = s.sac;
    Optionally(so, "horizon_s", &a.horizon_s,
               number("a horizon (s)", Range{s.filter_period_s, true, 60.0, true}));
    Optionally(
        so, "gamma", &a.gamma,
        number("a number", Range{-std::numeric_limits<double>::infinity(), true, 0.0, false}));
    Optionally(so, "beta", &a.beta, number("an exponent", Positive()));
    Optionally(so, "lambda0_s", &a.lambda0_s,
               number("a duration (s)", Range{0.0, false, 60.0, true}));
    Optionally(so, "omega", &a.omega, number("a factor", Range{0.0, false, 1.0, false}));
    Optionally(so, "k_max", &a.k_max, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a line-search step count", 0, 30);
    });
    if (const Json* q = so.Optional("q_diag")) {
      const std::string p = so.Pointer("q_diag");
      if (!q->is_array() || q->size() != 4) {
        c.Fail(p, "expected an array of 4 weights >= 0 (theta, theta_dot, x_c, x_c_dot), got " +
                      (q->is_array() ? std::to_string(q->size()) + " elements" : Describe(*q)));
      }
      for (std::size_t i = 0; i < 4; ++i) {
        a.q_diag[i] = ReadNumber(c, (*q)[i], Child(p, i), "a weight", NonNegative());
      }
    }
    Optionally(so, "r", &a.r, number("a weight", Positive()));
  }
  if (const Json* lqr = o.Optional("lqr_handover")) {
    const ObjectReader lo(c, *lqr, o.Pointer("lqr_handover"),
                          {"enter_abs_theta_rad", "enter_abs_theta_dot_radps", "exit_abs_theta_rad",
                           "exit_abs_theta_dot_radps"});
    LqrHandoverSettings& h = s.lqr_handover;
    Optionally(lo, "enter_abs_theta_rad", &h.enter_abs_theta_rad,
               number("an angle (rad)", Positive()));
    Optionally(lo, "enter_abs_theta_dot_radps", &h.enter_abs_theta_dot_radps,
               number("a rate (rad/s)", Positive()));
    Optionally(lo, "exit_abs_theta_rad", &h.exit_abs_theta_rad,
               number("an angle (rad)", Positive()));
    Optionally(lo, "exit_abs_theta_dot_radps", &h.exit_abs_theta_dot_radps,
               number("a rate (rad/s)", Positive()));
    if (h.exit_abs_theta_rad < h.enter_abs_theta_rad) {
      c.Fail(lo.Pointer("exit_abs_theta_rad"),
             "expected an angle >= enter_abs_theta_rad (" + FormatNumber(h.enter_abs_theta_rad) +
                 ") for hysteresis, got " + FormatNumber(h.exit_abs_theta_rad));
    }
    if (h.exit_abs_theta_dot_radps < h.enter_abs_theta_dot_radps) {
      c.Fail(lo.Pointer("exit_abs_theta_dot_radps"),
             "expected a rate >= enter_abs_theta_dot_radps (" +
                 FormatNumber(h.enter_abs_theta_dot_radps) + ") for hysteresis, got " +
                 FormatNumber(h.exit_abs_theta_dot_radps));
    }
  }
  return s;
}

MetricSettings ReadMetrics(const Context& c, const Json& value, const std::string& pointer) {
  const ObjectReader o(c, value, pointer,
                       {"success_region", "ergodic", "pra_deadband_mps2", "rms_variant"});
  MetricSettings m;
  if (const Json* region = o.Optional("success_region")) {
    const ObjectReader r(c, *region, o.Pointer("success_region"),
                         {"abs_theta_rad", "abs_theta_dot_radps"});
    Optionally(
        r, "abs_theta_rad", &m.region_abs_theta_rad, [&](const Json& v, const std::string& p) {
          return ReadNumber(c, v, p, "an angle (rad)", Range{0.0, false, std::numbers::pi, true});
        });
    Optionally(r, "abs_theta_dot_radps", &m.region_abs_theta_dot_radps,
               [&](const Json& v, const std::string& p) {
                 return ReadNumber(c, v, p, "a rate (rad/s)", Positive());
               });
  }
  if (const Json* ergodic = o.Optional("ergodic")) {
    const ObjectReader e(c, *ergodic, o.Pointer("ergodic"), {"k", "theta_dot_limit_radps"});
    Optionally(e, "k", &m.ergodic_k, [&](const Json& v, const std::string& p) {
      return ReadInt(c, v, p, "a basis size K", 1, 64);
    });
    Optionally(e, "theta_dot_limit_radps", &m.ergodic_theta_dot_limit_radps,
               [&](const Json& v, const std::string& p) {
                 return ReadNumber(c, v, p, "a rate (rad/s)", Positive());
               });
  }
  Optionally(o, "pra_deadband_mps2", &m.pra_deadband_mps2,
             [&](const Json& v, const std::string& p) {
               return ReadNumber(c, v, p, "an acceleration (m/s^2)", NonNegative());
             });
  Optionally(o, "rms_variant", &m.rms_variant, [&](const Json& v, const std::string& p) {
    return ReadChoice<RmsVariant>(
        c, v, p, {{"angle", RmsVariant::kAngle}, {"full_state", RmsVariant::kFullState}});
  });
  return m;
}

}  // namespace hsc::protocols::detail
