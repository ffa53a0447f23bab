#include "engine/config/params.h"

#include "engine/io/yaml_reader.h"

#include <numbers>
#include <cmath>

namespace capstan::engine {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMm = 1e-3;
constexpr double kMm2 = 1e-6;
}

Params readParams(YamlMap& root) {
  Params p;
  {
    YamlMap m = root.map("model");
    p.model.mass_per_length_kg_per_m = m.positive("mass_per_length_kg_per_m");
    p.model.sag_threshold_m = m.positive("sag_threshold_m");
    p.model.taut_tension_N = m.positive("taut_tension_N");
    p.model.friction_mu = m.nonNegative("friction_mu");
    p.model.elasticity_forgetting = m.numberIn("elasticity_forgetting", 0.5, 1.0);
    p.model.gravity_m_per_s2 = m.numberIn("gravity_m_per_s2", 9.0, 10.5);  // on Earth; 0 would make every weight term vanish
    // Up to a 6 mm steel rod's (6e-3 N m^2); stiffer is no longer a DLO.
    p.model.bending_stiffness_Nm2 = m.numberIn("bending_stiffness_Nm2", 0.0, 0.01);
    m.done();
  }
  {
    YamlMap m = root.map("estimator");
    // The paper's units (see EstimatorParams), converted to SI here.
    p.estimator.sigma_N2m = m.positive("sigma_N2mm") * kMm;
    p.estimator.q_m2 = m.nonNegative("q_mm2") * kMm2;
    p.estimator.eps_m2 = m.positive("eps_mm2") * kMm2;
    p.estimator.T_v_m2 = m.positive("T_v_mm2") * kMm2;
    p.estimator.sigma_one_force_N2m = m.positive("sigma_one_force_N2mm") * kMm;
    p.estimator.T_n = m.integer("T_n", 1);
    p.estimator.T_p_m = m.nonNegative("T_p_mm") * kMm;
    p.estimator.T_c1_m = m.positive("T_c1_mm") * kMm;
    p.estimator.T_c2_m = m.positive("T_c2_mm") * kMm;
    p.estimator.W_s = m.nonNegative("W_s");
    p.estimator.hold_bend_rad = m.numberIn("hold_bend_deg", 0.0, 180.0) * kDeg;
    p.estimator.torque_line_origin = m.flag("torque_line_origin");
    p.estimator.torque_line_in_plane = m.flag("torque_line_in_plane");
    p.estimator.hanging_end_off = m.flag("hanging_end_off");
    m.done();
  }
  {
    YamlMap m = root.map("pipeline");
    p.pipeline.theta_max_rad = m.numberIn("theta_max_deg", 1.0, 180.0) * kDeg;
    p.pipeline.alpha_max_rad = m.numberIn("alpha_max_deg", 0.1, 90.0) * kDeg;
    p.pipeline.theta_d_rad = m.numberIn("theta_d_deg", 0.0, 90.0) * kDeg;
    p.pipeline.tension_N = m.positive("tension_N");
    p.pipeline.search_height_m = m.nonNegative("search_height_m");
    p.pipeline.sweep_distance_m = m.positive("sweep_distance_m");
    p.pipeline.sweep_speed_m_s = m.positive("sweep_speed_m_s");
    p.pipeline.contact_angle_rad = m.numberIn("contact_angle_deg", 0.1, 45.0) * kDeg;
    p.pipeline.fixture_check_m = m.positive("fixture_check_m");
    p.pipeline.extra_force_N = m.positive("extra_force_N");
    p.pipeline.fixture_guess_m = m.positive("fixture_guess_m");
    p.pipeline.circle_speed_rad_s = m.positive("circle_speed_rad_s");
    p.pipeline.motion = m.choice("motion", {"search", "route"}) == "route" ? PipelineParams::Motion::kRoute
                                                                           : PipelineParams::Motion::kSearch;
    p.pipeline.route_approach_m = m.numberIn("route_approach_m", 0.0, 0.15);
    p.pipeline.new_contact_angle_rad = m.numberIn("new_contact_angle_deg", 0.1, 45.0) * kDeg;
    p.pipeline.chain_min_crossing_rad = m.numberIn("chain_min_crossing_deg", 0.0, 89.0) * kDeg;
    p.pipeline.triangulation_spread_rad = m.numberIn("triangulation_spread_deg", 0.0, 90.0) * kDeg;
    p.pipeline.turn_back_fraction = m.numberIn("turn_back_fraction", 0.1, 1.0);
    p.pipeline.probe_turn_rad = m.numberIn("probe_turn_deg", 0.0, 60.0) * kDeg;
    p.pipeline.probe_fresh_lines = m.flag("probe_fresh_lines");
    p.pipeline.probe_stall_s = m.numberIn("probe_stall_s", 0.0, 30.0);
    p.pipeline.estimate_when_taut = m.flag("estimate_when_taut");
    p.pipeline.drift_tau_s = m.numberIn("drift_tau_s", 0.0, 600.0);
    p.pipeline.drift_max_N = m.numberIn("drift_max_N", 0.0, 1.0);
    p.pipeline.two_peg_refine_s = m.nonNegative("two_peg_refine_s");
    p.pipeline.two_peg_leave_rad = m.numberIn("two_peg_leave_deg", 0.5, 90.0) * kDeg;
    p.pipeline.two_peg_skip_pressed = m.flag("two_peg_skip_pressed");
    p.pipeline.two_peg_hold_check = m.flag("two_peg_hold_check");
    p.pipeline.leg_extension_m = m.numberIn("leg_extension_m", 0.0, 0.05);
    p.pipeline.turn_back_retry = m.flag("turn_back_retry");
    p.pipeline.turn_back_rearm_per_leg = m.flag("turn_back_rearm_per_leg");
    p.pipeline.fixture_slack_tare = m.flag("fixture_slack_tare");
    p.pipeline.fixture_finger_bend = m.flag("fixture_finger_bend");
    p.pipeline.slot_pairing_m = m.positive("slot_pairing_m");
    p.pipeline.release_ticks = m.integer("release_ticks", 1);
    p.pipeline.slack_release_s = m.nonNegative("slack_release_s");
    p.pipeline.route_min_radius_m = m.positive("route_min_radius_m");
    p.pipeline.fixture_settle_s = m.nonNegative("fixture_settle_s");
    p.pipeline.fixture_filter_s = m.positive("fixture_filter_s");
    p.pipeline.tare_s = m.nonNegative("tare_s");
    p.pipeline.chain_max_drift_m_s = m.positive("chain_max_drift_mm_s") * kMm;
    p.pipeline.time_budget_s = m.nonNegative("time_budget_s");
    m.done();
  }
  {
    YamlMap m = root.map("controller");
    p.controller.k_p_per_s = m.positive("k_p_per_s");
    p.controller.k_o_per_s = m.positive("k_o_per_s");
    p.controller.k_f_m_per_Ns = m.nonNegative("k_f_m_per_Ns");
    p.controller.k_f_default_m_per_Ns = m.positive("k_f_default_m_per_Ns");
    p.controller.k_f_bandwidth_per_s = m.positive("k_f_bandwidth_per_s");
    p.max_tcp_speed_m_s = m.positive("max_tcp_speed_m_s");
    p.max_tcp_rate_rad_s = m.positive("max_tcp_rate_rad_s");
    m.done();
  }
  {
    YamlMap m = root.map("ik");
    p.ik.damping = m.nonNegative("damping");
    p.ik.singular_threshold = m.positive("singular_threshold");
    p.ik.limit_margin_rad = m.nonNegative("limit_margin_rad");
    p.ik.nullspace_gain = m.nonNegative("nullspace_gain");
    m.done();
  }
  return p;
}

Params loadParams(const std::string& file) {
  YamlMap root = YamlMap::loadFile(file);
  Params p = readParams(root);
  root.done();
  return p;
}

Params parseParams(const std::string& text, const std::string& name) {
  YamlMap root = YamlMap::loadString(text, name);
  Params p = readParams(root);
  root.done();
  return p;
}

std::string defaultParamsPath() { return std::string(CAPSTAN_RESOURCE_DIR) + "/params/default.yaml"; }

std::string toYamlString(const Params& p) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mass_per_length_kg_per_m" << YAML::Value << p.model.mass_per_length_kg_per_m;
  out << YAML::Key << "sag_threshold_m" << YAML::Value << p.model.sag_threshold_m;
  out << YAML::Key << "taut_tension_N" << YAML::Value << p.model.taut_tension_N;
  out << YAML::Key << "friction_mu" << YAML::Value << p.model.friction_mu;
  out << YAML::Key << "elasticity_forgetting" << YAML::Value << p.model.elasticity_forgetting;
  out << YAML::Key << "gravity_m_per_s2" << YAML::Value << p.model.gravity_m_per_s2;
  out << YAML::Key << "bending_stiffness_Nm2" << YAML::Value << p.model.bending_stiffness_Nm2;
  out << YAML::EndMap;
  out << YAML::Key << "estimator" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sigma_N2mm" << YAML::Value << p.estimator.sigma_N2m / kMm;
  out << YAML::Key << "q_mm2" << YAML::Value << p.estimator.q_m2 / kMm2;
  out << YAML::Key << "eps_mm2" << YAML::Value << p.estimator.eps_m2 / kMm2;
  out << YAML::Key << "T_v_mm2" << YAML::Value << p.estimator.T_v_m2 / kMm2;
  out << YAML::Key << "sigma_one_force_N2mm" << YAML::Value << p.estimator.sigma_one_force_N2m / kMm;
  out << YAML::Key << "T_n" << YAML::Value << p.estimator.T_n;
  out << YAML::Key << "T_p_mm" << YAML::Value << p.estimator.T_p_m / kMm;
  out << YAML::Key << "T_c1_mm" << YAML::Value << p.estimator.T_c1_m / kMm;
  out << YAML::Key << "T_c2_mm" << YAML::Value << p.estimator.T_c2_m / kMm;
  out << YAML::Key << "W_s" << YAML::Value << p.estimator.W_s;
  out << YAML::Key << "hold_bend_deg" << YAML::Value << p.estimator.hold_bend_rad / kDeg;
  out << YAML::Key << "torque_line_origin" << YAML::Value << p.estimator.torque_line_origin;
  out << YAML::Key << "torque_line_in_plane" << YAML::Value << p.estimator.torque_line_in_plane;
  out << YAML::Key << "hanging_end_off" << YAML::Value << p.estimator.hanging_end_off;
  out << YAML::EndMap;
  out << YAML::Key << "pipeline" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "theta_max_deg" << YAML::Value << p.pipeline.theta_max_rad / kDeg;
  out << YAML::Key << "alpha_max_deg" << YAML::Value << p.pipeline.alpha_max_rad / kDeg;
  out << YAML::Key << "theta_d_deg" << YAML::Value << p.pipeline.theta_d_rad / kDeg;
  out << YAML::Key << "tension_N" << YAML::Value << p.pipeline.tension_N;
  out << YAML::Key << "search_height_m" << YAML::Value << p.pipeline.search_height_m;
  out << YAML::Key << "sweep_distance_m" << YAML::Value << p.pipeline.sweep_distance_m;
  out << YAML::Key << "sweep_speed_m_s" << YAML::Value << p.pipeline.sweep_speed_m_s;
  out << YAML::Key << "contact_angle_deg" << YAML::Value << p.pipeline.contact_angle_rad / kDeg;
  out << YAML::Key << "fixture_check_m" << YAML::Value << p.pipeline.fixture_check_m;
  out << YAML::Key << "extra_force_N" << YAML::Value << p.pipeline.extra_force_N;
  out << YAML::Key << "fixture_guess_m" << YAML::Value << p.pipeline.fixture_guess_m;
  out << YAML::Key << "circle_speed_rad_s" << YAML::Value << p.pipeline.circle_speed_rad_s;
  out << YAML::Key << "motion" << YAML::Value
      << (p.pipeline.motion == PipelineParams::Motion::kRoute ? "route" : "search");
  out << YAML::Key << "route_approach_m" << YAML::Value << p.pipeline.route_approach_m;
  out << YAML::Key << "new_contact_angle_deg" << YAML::Value << p.pipeline.new_contact_angle_rad / kDeg;
  out << YAML::Key << "chain_min_crossing_deg" << YAML::Value << p.pipeline.chain_min_crossing_rad / kDeg;
  out << YAML::Key << "triangulation_spread_deg" << YAML::Value << p.pipeline.triangulation_spread_rad / kDeg;
  out << YAML::Key << "turn_back_fraction" << YAML::Value << p.pipeline.turn_back_fraction;
  out << YAML::Key << "probe_turn_deg" << YAML::Value << p.pipeline.probe_turn_rad / kDeg;
  out << YAML::Key << "probe_fresh_lines" << YAML::Value << p.pipeline.probe_fresh_lines;
  out << YAML::Key << "probe_stall_s" << YAML::Value << p.pipeline.probe_stall_s;
  out << YAML::Key << "estimate_when_taut" << YAML::Value << p.pipeline.estimate_when_taut;
  out << YAML::Key << "drift_tau_s" << YAML::Value << p.pipeline.drift_tau_s;
  out << YAML::Key << "drift_max_N" << YAML::Value << p.pipeline.drift_max_N;
  out << YAML::Key << "two_peg_refine_s" << YAML::Value << p.pipeline.two_peg_refine_s;
  out << YAML::Key << "two_peg_leave_deg" << YAML::Value << p.pipeline.two_peg_leave_rad / kDeg;
  out << YAML::Key << "two_peg_skip_pressed" << YAML::Value << p.pipeline.two_peg_skip_pressed;
  out << YAML::Key << "two_peg_hold_check" << YAML::Value << p.pipeline.two_peg_hold_check;
  out << YAML::Key << "leg_extension_m" << YAML::Value << p.pipeline.leg_extension_m;
  out << YAML::Key << "turn_back_retry" << YAML::Value << p.pipeline.turn_back_retry;
  out << YAML::Key << "turn_back_rearm_per_leg" << YAML::Value << p.pipeline.turn_back_rearm_per_leg;
  out << YAML::Key << "fixture_slack_tare" << YAML::Value << p.pipeline.fixture_slack_tare;
  out << YAML::Key << "fixture_finger_bend" << YAML::Value << p.pipeline.fixture_finger_bend;
  out << YAML::Key << "slot_pairing_m" << YAML::Value << p.pipeline.slot_pairing_m;
  out << YAML::Key << "release_ticks" << YAML::Value << p.pipeline.release_ticks;
  out << YAML::Key << "slack_release_s" << YAML::Value << p.pipeline.slack_release_s;
  out << YAML::Key << "route_min_radius_m" << YAML::Value << p.pipeline.route_min_radius_m;
  out << YAML::Key << "fixture_settle_s" << YAML::Value << p.pipeline.fixture_settle_s;
  out << YAML::Key << "fixture_filter_s" << YAML::Value << p.pipeline.fixture_filter_s;
  out << YAML::Key << "tare_s" << YAML::Value << p.pipeline.tare_s;
  out << YAML::Key << "chain_max_drift_mm_s" << YAML::Value << p.pipeline.chain_max_drift_m_s / kMm;
  out << YAML::Key << "time_budget_s" << YAML::Value << p.pipeline.time_budget_s;
  out << YAML::EndMap;
  out << YAML::Key << "controller" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "k_p_per_s" << YAML::Value << p.controller.k_p_per_s;
  out << YAML::Key << "k_o_per_s" << YAML::Value << p.controller.k_o_per_s;
  out << YAML::Key << "k_f_m_per_Ns" << YAML::Value << p.controller.k_f_m_per_Ns;
  out << YAML::Key << "k_f_default_m_per_Ns" << YAML::Value << p.controller.k_f_default_m_per_Ns;
  out << YAML::Key << "k_f_bandwidth_per_s" << YAML::Value << p.controller.k_f_bandwidth_per_s;
  out << YAML::Key << "max_tcp_speed_m_s" << YAML::Value << p.max_tcp_speed_m_s;
  out << YAML::Key << "max_tcp_rate_rad_s" << YAML::Value << p.max_tcp_rate_rad_s;
  out << YAML::EndMap;
  out << YAML::Key << "ik" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "damping" << YAML::Value << p.ik.damping;
  out << YAML::Key << "singular_threshold" << YAML::Value << p.ik.singular_threshold;
  out << YAML::Key << "limit_margin_rad" << YAML::Value << p.ik.limit_margin_rad;
  out << YAML::Key << "nullspace_gain" << YAML::Value << p.ik.nullspace_gain;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return out.c_str();
}

}  // namespace capstan::engine
