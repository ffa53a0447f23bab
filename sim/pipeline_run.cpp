#include "sim/pipeline_run.h"

#include "engine/control/robot_model.h"
#include "engine/engine.h"
#include "engine/io/json.h"
#include "sim/engine_setup.h"
#include "sim/sim_backend.h"

#include <chrono>
#include <filesystem>
#include <fstream>

namespace capstan::sim {
namespace {

const engine::RobotModel& robot() {
  static const engine::RobotModel r = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  return r;
}

void csvHeader(std::ostream& o) {
  o << "t_s";
  for (const char* arm : {"R", "L"}) {
    for (const char* c : {"fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"}) o << ",wrench_" << arm << "_" << c;
    for (const char* c : {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"}) o << ",tcp_" << arm << "_" << c;
  }
  o << ",tension_R_N,tension_L_N,p_hat_x_m,p_hat_y_m,p_hat_z_m,lambda1_m2,lambda2_m2,lambda3_m2,"
       "err_x_mm,err_y_mm,err_z_mm,primitive,pipeline_state,events\n";
}

}  // namespace

RunResult runPipeline(const Scenario& scenario_in, const engine::Params& params, unsigned seed,
                      engine::EstimatorKind estimator, const std::string& out_dir, double max_sim_s) {
  const auto wall0 = std::chrono::steady_clock::now();
  Scenario sc = scenario_in;
  sc.seed = seed;
  RunResult res;
  res.scenario = sc.name;
  res.seed = seed;
  SimBackend backend(sc, robot());
  engine::Engine eng(robot(), engineConfig(sc, params));
  eng.startPipeline(estimator);

  std::ofstream csv;
  std::string base;
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    base = out_dir + "/" + sc.name + "_seed" + std::to_string(seed) +
           (estimator == engine::EstimatorKind::kOneSensor ? "_one-sensor" : "");
    csv.open(base + ".csv");
    csv.precision(9);
    csvHeader(csv);
  }
  while (backend.read().t_s < max_sim_s) {
    const engine::Snapshot& s = eng.tick(backend);
    if (s.status == engine::EngineStatus::kFault) {
      res.failure = "engine fault: " + s.status_text;
      break;
    }
    const engine::Pipeline* pl = eng.pipeline();
    // The active estimate's error against its truth element, once per tick.
    const engine::ContactRecord* act = pl ? pl->active() : nullptr;
    const auto& contacts = s.measurement.truth.contacts;
    Eigen::Vector3d err = Eigen::Vector3d::Constant(std::nan(""));
    if (act && act->truth_index >= 0 && act->truth_index < static_cast<int>(contacts.size())) {
      err = (act->estimate_B - contacts[act->truth_index].contact_mean_B) * 1e3;
    }
    const bool scored = act && act->converged;
    res.error_mm.push_back({s.t_s, scored ? err.x() : std::nan(""), scored ? err.y() : std::nan(""),
                            scored ? err.z() : std::nan("")});
    if (csv.is_open()) {
      const auto& m = s.measurement;
      csv << s.t_s;
      for (const engine::ArmMeasurement* a : {&m.right, &m.left}) {
        const Eigen::Quaterniond q(a->X_BT.rotation());
        csv << ',' << a->wrench_S.force_N.x() << ',' << a->wrench_S.force_N.y() << ',' << a->wrench_S.force_N.z()
            << ',' << a->wrench_S.torque_Nm.x() << ',' << a->wrench_S.torque_Nm.y() << ',' << a->wrench_S.torque_Nm.z()
            << ',' << a->X_BT.translation().x() << ',' << a->X_BT.translation().y() << ','
            << a->X_BT.translation().z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
      }
      const auto& edges = eng.graph().edges();
      csv << ',' << (edges.empty() ? 0.0 : edges.front().tension_N) << ','
          << (edges.empty() ? 0.0 : edges.back().tension_N);
      const Eigen::Vector3d p = act ? act->estimate_B : Eigen::Vector3d::Zero();
      const Eigen::Vector3d lam = act ? pl->estimator().eigenvalues() : Eigen::Vector3d::Zero();
      csv << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << lam.x() << ',' << lam.y() << ',' << lam.z() << ','
          << err.x() << ',' << err.y() << ',' << err.z() << ',' << s.primitive << ',' << '"' << s.pipeline_state << '"'
          << ',';
    }
    if (pl) {
      const auto fresh = const_cast<engine::Pipeline*>(pl)->takeNewEvents();
      std::string evs;
      for (const auto& e : fresh) evs += (evs.empty() ? "" : "; ") + std::string(engine::toString(e.kind));
      if (csv.is_open()) csv << '"' << evs << '"' << '\n';
      if (pl->done()) break;
    } else if (csv.is_open()) {
      csv << "\"\"\n";
    }
  }
  const engine::Pipeline* pl = eng.pipeline();
  res.sim_s = backend.read().t_s;
  res.events = pl->events();
  res.pipeline_ok = pl->done() && !pl->failed() && res.failure.empty();
  if (!pl->done() && res.failure.empty()) res.failure = "pipeline did not finish within " + std::to_string(max_sim_s) + " s";
  if (pl->failed()) res.failure = pl->events().back().text;

  // Score per expected truth element.
  const engine::GroundTruth truth = backend.read().truth;
  for (const auto& ex : sc.expected) {
    for (size_t i = 0; i < truth.contacts.size(); ++i) {
      const auto& tc = truth.contacts[i];
      if (tc.obstacle != ex.obstacle) continue;
      ScoredContact sc_out;
      sc_out.obstacle = tc.obstacle;
      sc_out.element = tc.element;
      sc_out.true_class = tc.cls;
      sc_out.truth_B = tc.contact_mean_B;
      for (const auto& rec : pl->contacts()) {
        if (rec.truth_index != static_cast<int>(i) || !rec.converged) continue;
        sc_out.classified = std::string(engine::toString(rec.cls));
        sc_out.converged = true;
        sc_out.convergence_s = rec.converged_s - rec.detected_s;
        sc_out.estimate_B = rec.estimate_B;
        if (rec.error_samples > 0) sc_out.mean_abs_error_m = rec.error_sum_m / static_cast<double>(rec.error_samples);
        break;
      }
      res.contacts.push_back(sc_out);
    }
  }
  res.graph_json = eng.graph().toJsonString();
  res.log_base = base;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!base.empty()) {
    YAML::Node n;
    n["scenario"] = sc.name;
    n["seed"] = seed;
    n["estimator"] = estimator == engine::EstimatorKind::kOneSensor ? "one-sensor" : "two-sensor";
    n["pipeline_ok"] = res.pipeline_ok;
    n["failure"] = res.failure;
    n["sim_s"] = res.sim_s;
    for (const auto& c : res.contacts) {
      YAML::Node cn;
      cn["obstacle"] = c.obstacle;
      cn["element"] = c.element;
      cn["true_class"] = std::string(engine::toString(c.true_class));
      cn["classified"] = c.classified;
      cn["converged"] = c.converged;
      for (int k = 0; k < 3; ++k) cn["mean_abs_error_mm"].push_back(c.mean_abs_error_m[k] * 1e3);
      for (int k = 0; k < 3; ++k) cn["estimate_m"].push_back(c.estimate_B[k]);
      for (int k = 0; k < 3; ++k) cn["truth_m"].push_back(c.truth_B[k]);
      n["contacts"].push_back(cn);
    }
    for (const auto& e : res.events) {
      YAML::Node en;
      en["t_s"] = e.t_s;
      en["kind"] = std::string(engine::toString(e.kind));
      en["point"] = e.point_id;
      en["text"] = e.text;
      n["events"].push_back(en);
    }
    n["graph"] = YAML::Load(res.graph_json);
    n["params"] = YAML::Load(engine::toYamlString(params));
    std::ofstream(base + "_summary.json") << engine::toJson(n) << "\n";
  }
  return res;
}

}  // namespace capstan::sim
