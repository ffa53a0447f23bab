// The wrists' drift followed before the first contact (WristDrift) on the
// simulated cell: what the engine takes off a wrist is the drift its sensor
// made between the tare and the search's first leg.
#include "engine/config/params.h"
#include "engine/control/robot_model.h"
#include "engine/engine.h"
#include "engine/run/run_driver.h"
#include "sim/engine_setup.h"
#include "sim/scenario.h"
#include "sim/sim_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace capstan::sim {
namespace {

using engine::Arm;

TEST(WristDriftOnTheCell, TakesOffTheDriftEachSensorMadeSinceTheTare) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  // Four times the benchmark's drift: 12 mN per axis by the search's first
  // leg, 34 s after the tare, against the 0.1 mN the engine follows there
  // without any (the same cell with no drift).
  sc.sensor.force_drift_N_per_sqrt_s = 0.002;
  sc.seed = 1;
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  SimBackend backend(sc, engine::RobotModel::defaultModel());
  engine::Engine eng(engine::RobotModel::defaultModel(), engineConfig(sc, params, Knowledge::kOperator));
  eng.startPipeline(engine::EstimatorKind::kTwoSensor);
  engine::RunDriver driver(eng, backend);
  // The sensor's drift in {B}, across the gripper line (the line runs along y: x).
  const auto drift_x = [&](Arm a, const engine::Snapshot& s) {
    const auto& m = a == Arm::kRight ? s.measurement.right : s.measurement.left;
    return (m.X_BS.rotation() * backend.cellConst().sensorBiasDrift(a).force_N).x();
  };
  // What a first-order filter of the drift since the tare with the
  // params' time constant holds when the first leg starts: the fixture
  // check and the descent move no gripper across the line.
  const double gain = 0.004 / params.pipeline.drift_tau_s;
  std::optional<double> tare_R, tare_L;
  double want_R = 0.0, want_L = 0.0;
  bool leg = false, reported = false;
  int drift_events = 0;
  while (backend.read().t_s < 90.0 && !reported) {
    const engine::Snapshot& s = driver.tick();
    for (const auto& e : s.events) {
      if (e.kind != engine::PipelineEvent::Kind::kTared) continue;
      if (!tare_R) {
        tare_R = drift_x(Arm::kRight, s);
        tare_L = drift_x(Arm::kLeft, s);
      } else {
        reported = e.text.find("drift across the gripper line") != std::string::npos;
        drift_events += reported ? 1 : 0;
      }
    }
    leg = leg || s.pipeline_state.rfind("search back and forth", 0) == 0;
    if (tare_R && !leg) {
      want_R += gain * (drift_x(Arm::kRight, s) - *tare_R - want_R);
      want_L += gain * (drift_x(Arm::kLeft, s) - *tare_L - want_L);
    }
  }
  ASSERT_TRUE(reported) << "no drift event by " << backend.read().t_s << " s";
  ASSERT_TRUE(leg);
  const engine::WristDrift& d = eng.pipeline()->drift();
  EXPECT_GT(std::max(std::abs(want_R), std::abs(want_L)), 0.004) << "a drift to follow";
  EXPECT_NEAR(d.takenRight().x(), want_R, 0.1 * std::abs(want_R) + 0.001);
  EXPECT_NEAR(d.takenLeft().x(), want_L, 0.1 * std::abs(want_L) + 0.001);
  // Once, and across the line only.
  for (int k = 0; k < 250; ++k) {
    for (const auto& e : driver.tick().events) drift_events += e.text.find("drift across") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(drift_events, 1);
  EXPECT_LT(std::abs(d.takenRight().y()), 1e-4);
  EXPECT_NEAR(d.takenRight().z(), 0.0, 1e-12);
}

}  // namespace
}  // namespace capstan::sim
