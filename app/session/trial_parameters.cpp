#include "hsc/app/session/trial_parameters.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "hsc/device/participant_spec.hpp"

namespace hsc::app {
namespace {

using nlohmann::json;

json CriterionJson(const core::CriterionParams& c) {
  return {{"kind", std::string(core::ToString(c.kind))},
          {"mig_nominal", std::string(core::ToString(c.mig_nominal))},
          {"ocip_cone_angle_rad", c.ocip_cone_angle_rad},
          {"ocip_indifference_enabled", c.ocip_indifference_enabled},
          {"ocip_indifference_mps2", c.ocip_indifference_mps2}};
}

core::CriterionParams CriterionFrom(const json& j) {
  core::CriterionParams c;
  c.kind = core::ParseCriterionKind(j.at("kind").get<std::string>());
  c.mig_nominal = core::ParseMigNominal(j.at("mig_nominal").get<std::string>());
  c.ocip_cone_angle_rad = j.at("ocip_cone_angle_rad").get<double>();
  c.ocip_indifference_enabled = j.at("ocip_indifference_enabled").get<bool>();
  c.ocip_indifference_mps2 = j.at("ocip_indifference_mps2").get<double>();
  return c;
}

}  // namespace

std::string TrialParametersJson(const core::SharedControlParams& control,
                                const core::MetricParams& metrics, const RunnerTimings& timings,
                                const DeviceSetup& setup) {
  const core::NominalControllerParams& n = control.controller;
  json j;
  j["model"] = {{"gravity_mps2", n.model.gravity_mps2},
                {"length_m", n.model.length_m},
                {"mass_kg", n.model.mass_kg},
                {"damping", n.model.damping},
                {"coupling", std::string(core::ToString(n.model.coupling))},
                {"u_sat_mps2", n.model.u_sat_mps2}};
  j["cost"] = {{"q_theta", n.cost.q_theta},         {"q_theta_dot", n.cost.q_theta_dot},
               {"q_cart_pos", n.cost.q_cart_pos},   {"q_cart_vel", n.cost.q_cart_vel},
               {"r_control", n.cost.r_control},     {"p_theta", n.cost.p_theta},
               {"p_theta_dot", n.cost.p_theta_dot}, {"p_cart_pos", n.cost.p_cart_pos},
               {"p_cart_vel", n.cost.p_cart_vel}};
  j["sac"] = {{"horizon_s", n.sac.horizon_s},
              {"steps_per_period", n.sac.steps_per_period},
              {"gamma", n.sac.gamma},
              {"beta", n.sac.beta},
              {"lambda0_s", n.sac.lambda0_s},
              {"omega", n.sac.omega},
              {"line_search_steps", n.sac.line_search_steps}};
  j["lqr"] = {{"q_theta", n.lqr.q_theta},
              {"q_theta_dot", n.lqr.q_theta_dot},
              {"q_cart_pos", n.lqr.q_cart_pos},
              {"q_cart_vel", n.lqr.q_cart_vel},
              {"r_control", n.lqr.r_control}};
  j["handover"] = {{"enter_theta_rad", n.handover.enter_theta_rad},
                   {"enter_theta_dot_radps", n.handover.enter_theta_dot_radps},
                   {"exit_theta_rad", n.handover.exit_theta_rad},
                   {"exit_theta_dot_radps", n.handover.exit_theta_dot_radps}};
  j["filter_period_s"] = n.period_s;
  j["criterion"] = CriterionJson(control.criterion);
  j["shadow"] = CriterionJson(control.shadow);
  j["filter"] = {{"on_reject", std::string(core::ToString(control.filter.on_reject))}};
  j["metrics"] = {
      {"sample_period_s", metrics.sample_period_s},
      {"region_theta_rad", metrics.region_theta_rad},
      {"region_theta_dot_radps", metrics.region_theta_dot_radps},
      {"rms_variant", std::string(core::ToString(metrics.rms_variant))},
      {"ergodic_basis_per_dim", metrics.ergodic_basis_per_dim},
      {"ergodic_theta_half_range_rad", metrics.ergodic_theta_half_range_rad},
      {"ergodic_theta_dot_half_range_radps", metrics.ergodic_theta_dot_half_range_radps},
      {"pra_deadband_mps2", metrics.pra_deadband_mps2}};
  j["timing"] = {{"countdown_s", timings.countdown_s},
                 {"trial_s", timings.trial_s},
                 {"rest_between_trials_s", timings.rest_between_trials_s},
                 {"rest_between_sets_s", timings.rest_between_sets_s}};
  j["device"] = {{"arm_mass_kg", setup.arm_mass_kg},
                 {"inertia_kg", setup.inertia_kg},
                 {"shoulder_m", {setup.shoulder_m[0], setup.shoulder_m[1], setup.shoulder_m[2]}},
                 {"limit_x_min_m", setup.limits.x_min_m},
                 {"limit_x_max_m", setup.limits.x_max_m},
                 {"max_speed_mps", setup.limits.max_speed_mps},
                 {"max_force_n", setup.limits.max_force_n},
                 {"participant_model", setup.participant_spec}};
  // The participant model's name and version beside its spec, so a stored trial says which
  // model (and which revision of it) produced its input.
  if (!setup.participant_spec.empty()) {
    try {
      j["device"]["participant_model_version"] = std::string(device::ParticipantModelVersion(
          device::ParseParticipantSpec(setup.participant_spec).kind));
    } catch (const std::invalid_argument&) {
      j["device"]["participant_model_version"] = "unknown";
    }
  }
  return j.dump();
}

core::SharedControlParams SharedControlFromJson(const std::string& json_text) {
  try {
    const json j = json::parse(json_text);
    core::SharedControlParams p;
    core::NominalControllerParams& n = p.controller;
    const json& m = j.at("model");
    n.model.gravity_mps2 = m.at("gravity_mps2");
    n.model.length_m = m.at("length_m");
    n.model.mass_kg = m.at("mass_kg");
    n.model.damping = m.at("damping");
    n.model.coupling = core::ParseCoupling(m.at("coupling").get<std::string>());
    n.model.u_sat_mps2 = m.at("u_sat_mps2");
    const json& c = j.at("cost");
    n.cost.q_theta = c.at("q_theta");
    n.cost.q_theta_dot = c.at("q_theta_dot");
    n.cost.q_cart_pos = c.at("q_cart_pos");
    n.cost.q_cart_vel = c.at("q_cart_vel");
    n.cost.r_control = c.at("r_control");
    n.cost.p_theta = c.at("p_theta");
    n.cost.p_theta_dot = c.at("p_theta_dot");
    n.cost.p_cart_pos = c.at("p_cart_pos");
    n.cost.p_cart_vel = c.at("p_cart_vel");
    const json& s = j.at("sac");
    n.sac.horizon_s = s.at("horizon_s");
    n.sac.steps_per_period = s.at("steps_per_period");
    n.sac.gamma = s.at("gamma");
    n.sac.beta = s.at("beta");
    n.sac.lambda0_s = s.at("lambda0_s");
    n.sac.omega = s.at("omega");
    n.sac.line_search_steps = s.at("line_search_steps");
    const json& l = j.at("lqr");
    n.lqr.q_theta = l.at("q_theta");
    n.lqr.q_theta_dot = l.at("q_theta_dot");
    n.lqr.q_cart_pos = l.at("q_cart_pos");
    n.lqr.q_cart_vel = l.at("q_cart_vel");
    n.lqr.r_control = l.at("r_control");
    const json& h = j.at("handover");
    n.handover.enter_theta_rad = h.at("enter_theta_rad");
    n.handover.enter_theta_dot_radps = h.at("enter_theta_dot_radps");
    n.handover.exit_theta_rad = h.at("exit_theta_rad");
    n.handover.exit_theta_dot_radps = h.at("exit_theta_dot_radps");
    n.period_s = j.at("filter_period_s");
    p.criterion = CriterionFrom(j.at("criterion"));
    p.shadow = CriterionFrom(j.at("shadow"));
    p.filter.on_reject = core::ParseRejectAction(j.at("filter").at("on_reject").get<std::string>());
    return p;
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("trial parameters: ") + e.what() +
                                " (expected the object TrialParametersJson writes)");
  }
}

}  // namespace hsc::app
