// SimBackend: the start pose, capabilities, determinism, joint velocity and
// position limits, bad commands, the sensor rate, stop(), and an unreachable
// start. Short runs on configuration 1 (a few simulated seconds in total).
#include "sim/sim_backend.h"

#include "engine/control/robot_model.h"
#include "engine/io/config_error.h"
#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace capstan::sim {
namespace {

using engine::Arm;
using engine::BackendStatus;
using engine::Command;
using engine::Measurement;

const engine::RobotModel& robot() {
  static const engine::RobotModel r = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  return r;
}

std::string config1Text() {
  std::ifstream in(scenarioPath("config1"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string edit(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in config1.yaml";
  std::string out = text;
  if (at != std::string::npos) out.replace(at, from.size(), to);
  return out;
}

/// A joint-velocity command with the same velocities on both arms [rad/s].
Command jointCommand(const Eigen::VectorXd& qdot_rad_s) {
  Command c;
  c.qdot_right_rad_s = qdot_rad_s;
  c.qdot_left_rad_s = qdot_rad_s;
  return c;
}

/// A smooth joint-velocity wave, well inside the limits, at tick k.
Command waveCommand(int k, int dof) {
  Eigen::VectorXd qdot(dof);
  for (int j = 0; j < dof; ++j) qdot[j] = 0.05 * std::sin(0.05 * k + j);
  return jointCommand(qdot);
}

bool bitEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

Eigen::VectorXd wrench(const engine::ArmMeasurement& m) {
  Eigen::VectorXd w(6);
  w << m.wrench_S.force_N, m.wrench_S.torque_Nm;
  return w;
}

TEST(SimBackend, StartsWithBothTcpsAtTheScenarioStart) {
  const Scenario sc = loadScenario(scenarioPath("config1"));
  SimBackend backend(sc, robot());
  const Measurement m = backend.read();
  EXPECT_EQ(m.status, BackendStatus::kOk) << m.status_text;
  EXPECT_LT((m.right.X_BT.translation() - sc.start_right_tcp_B_m).norm(), 1e-5);
  EXPECT_LT((m.left.X_BT.translation() - sc.start_left_tcp_B_m).norm(), 1e-5);
  EXPECT_EQ(m.right.q_rad.size(), robot().arm(Arm::kRight).dof());
  EXPECT_TRUE(m.right.qdot_rad_s.isZero());
  EXPECT_TRUE(m.truth.valid);
}

TEST(SimBackend, ReportsItsCapabilities) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  sc.sim.control_hz = 500.0;  // not the default, so the rate must come from the scenario
  SimBackend backend(sc, robot());
  const auto c = backend.capabilities();
  EXPECT_EQ(c.name, "sim");
  EXPECT_DOUBLE_EQ(c.control_rate_hz, 500.0);
  EXPECT_TRUE(c.ground_truth);
  EXPECT_TRUE(c.joint_velocity);
  EXPECT_FALSE(c.realtime);
}

TEST(SimBackend, IsBitIdenticalForTheSameScenarioAndSeed) {
  const Scenario sc = loadScenario(scenarioPath("config1"));
  SimBackend a(sc, robot()), b(sc, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  const int ticks = static_cast<int>(sc.sim.control_hz);  // 1 s
  for (int k = 0; k < ticks; ++k) {
    a.write(waveCommand(k, dof));
    b.write(waveCommand(k, dof));
    const Measurement ma = a.read(), mb = b.read();
    ASSERT_EQ(ma.status, BackendStatus::kOk) << ma.status_text;
    ASSERT_TRUE(bitEqual(wrench(ma.right), wrench(mb.right))) << "tick " << k;
    ASSERT_TRUE(bitEqual(wrench(ma.left), wrench(mb.left))) << "tick " << k;
    ASSERT_TRUE(bitEqual(ma.right.q_rad, mb.right.q_rad)) << "tick " << k;
    ASSERT_TRUE(bitEqual(ma.left.q_rad, mb.left.q_rad)) << "tick " << k;
  }
  // The arms did move, so the comparison covered a moving cell.
  EXPECT_GT((a.read().right.q_rad - robot().home(Arm::kRight)).norm(), 0.0);
}

TEST(SimBackend, ADifferentSeedGivesDifferentSensorNoise) {
  const Scenario s1 = parseScenario(config1Text(), "seed1.yaml");
  const Scenario s2 = parseScenario(edit(config1Text(), "seed: 1", "seed: 2"), "seed2.yaml");
  ASSERT_NE(s1.seed, s2.seed);
  SimBackend a(s1, robot()), b(s2, robot());
  double max_diff_N = 0.0;
  bool differ = false;
  for (int k = 0; k < 10; ++k) {
    a.write(Command::zero());
    b.write(Command::zero());
    const Eigen::VectorXd fa = wrench(a.read().right), fb = wrench(b.read().right);
    differ = differ || !bitEqual(fa, fb);
    max_diff_N = std::max(max_diff_N, (fa - fb).head<3>().cwiseAbs().maxCoeff());
  }
  EXPECT_TRUE(differ);
  // Only the noise differs, not the physics: a few noise sigmas at most.
  EXPECT_GT(max_diff_N, 0.0);
  EXPECT_LT(max_diff_N, 10.0 * s1.sensor.force_noise_N);
}

TEST(SimBackend, ClampsAJointVelocityToItsUrdfLimit) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  makeIdealWorld(sc);  // the integrator itself: no EGM delays, no joint lag
  SimBackend backend(sc, robot());
  const auto& kin = robot().arm(Arm::kRight);
  const Eigen::VectorXd vmax = kin.velocityLimits();
  ASSERT_GT(vmax[0], 0.0);
  EXPECT_NEAR(vmax[0], kin.joints()[0].velocity_rad_s, 0.0);
  EXPECT_EQ(backend.saturatedTicks(), 0);

  Command c;
  c.qdot_right_rad_s = Eigen::VectorXd::Zero(kin.dof());
  c.qdot_right_rad_s[0] = 10.0 * vmax[0];
  const Eigen::VectorXd q0 = backend.read().right.q_rad;
  backend.write(c);
  const Measurement m = backend.read();
  EXPECT_DOUBLE_EQ(m.right.qdot_rad_s[0], vmax[0]);
  EXPECT_NEAR(m.right.q_rad[0] - q0[0], vmax[0] / sc.sim.control_hz, 1e-9);
  EXPECT_EQ(backend.saturatedTicks(), 1);

  c.qdot_right_rad_s[0] = -10.0 * vmax[0];
  backend.write(c);
  EXPECT_DOUBLE_EQ(backend.read().right.qdot_rad_s[0], -vmax[0]);
  EXPECT_EQ(backend.saturatedTicks(), 2);

  c.qdot_right_rad_s[0] = 0.5 * vmax[0];  // within the limit: passed through, not counted
  backend.write(c);
  EXPECT_DOUBLE_EQ(backend.read().right.qdot_rad_s[0], 0.5 * vmax[0]);
  EXPECT_EQ(backend.saturatedTicks(), 2);
}

TEST(SimBackend, JointsNeverLeaveTheirLimitsWhenDrivenHard) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  makeIdealWorld(sc);  // the integrator itself: no EGM delays, no joint lag
  SimBackend backend(sc, robot());
  const engine::ArmKinematics* kin[2] = {&robot().arm(Arm::kRight), &robot().arm(Arm::kLeft)};
  const int ticks = static_cast<int>(sc.sim.control_hz);  // 1 s up, then 1 s down
  const double T_s = ticks / sc.sim.control_hz;
  int joints_on_limit = 0;
  for (int phase = 0; phase < 2; ++phase) {
    const double sign = phase == 0 ? 1.0 : -1.0;
    const Measurement m0 = backend.read();
    const Eigen::VectorXd q0[2] = {m0.right.q_rad, m0.left.q_rad};
    Command c;
    c.qdot_right_rad_s = sign * 100.0 * kin[0]->velocityLimits();
    c.qdot_left_rad_s = sign * 100.0 * kin[1]->velocityLimits();
    for (int k = 0; k < ticks; ++k) {
      backend.write(c);
      const Measurement m = backend.read();
      ASSERT_EQ(m.status, BackendStatus::kOk) << m.status_text << ", phase " << phase << " tick " << k;
      ASSERT_TRUE(kin[0]->withinLimits(m.right.q_rad, 0.0)) << "phase " << phase << " tick " << k;
      ASSERT_TRUE(kin[1]->withinLimits(m.left.q_rad, 0.0)) << "phase " << phase << " tick " << k;
    }
    // Each joint whose limit lay within 1 s at its velocity limit now rests
    // on it and is still; every other one moved by exactly vmax * 1 s.
    const Measurement m = backend.read();
    const engine::ArmMeasurement* arm[2] = {&m.right, &m.left};
    for (int a = 0; a < 2; ++a) {
      const Eigen::VectorXd limit = phase == 0 ? kin[a]->upperLimits() : kin[a]->lowerLimits();
      const Eigen::VectorXd vmax = kin[a]->velocityLimits();
      for (int j = 0; j < kin[a]->dof(); ++j) {
        const double travel = std::abs(limit[j] - q0[a][j]);
        if (travel < vmax[j] * T_s - 1e-6) {
          EXPECT_EQ(arm[a]->q_rad[j], limit[j]) << "arm " << a << " joint " << j << " phase " << phase;
          EXPECT_EQ(arm[a]->qdot_rad_s[j], 0.0) << "a joint at its limit does not push on";
          ++joints_on_limit;
        } else {
          EXPECT_NEAR(arm[a]->q_rad[j] - q0[a][j], sign * vmax[j] * T_s, 1e-9) << "arm " << a << " joint " << j;
        }
      }
    }
  }
  EXPECT_GE(joints_on_limit, 10) << "the test drove too few joints onto a limit";
}

TEST(SimBackend, StandsStillOnANonFiniteCommand) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  makeIdealWorld(sc);  // the integrator itself: no EGM delays, no joint lag
  SimBackend backend(sc, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  backend.write(waveCommand(10, dof));  // moving before the bad command
  const Measurement before = backend.read();
  ASSERT_FALSE(before.right.qdot_rad_s.isZero());

  Eigen::VectorXd bad = Eigen::VectorXd::Constant(dof, 0.1);
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  backend.write(jointCommand(bad));
  Measurement m = backend.read();
  EXPECT_EQ(m.status, BackendStatus::kOk) << m.status_text;
  EXPECT_TRUE(m.right.qdot_rad_s.isZero());
  EXPECT_TRUE(m.left.qdot_rad_s.isZero());
  EXPECT_EQ(m.right.q_rad, before.right.q_rad);
  EXPECT_EQ(m.left.q_rad, before.left.q_rad);
  EXPECT_TRUE(m.right.q_rad.allFinite());

  Command twist;
  twist.mode = Command::Mode::kCartesianTwist;
  twist.V_right[0] = std::numeric_limits<double>::infinity();
  twist.V_left[2] = std::numeric_limits<double>::quiet_NaN();
  backend.write(twist);
  m = backend.read();
  EXPECT_EQ(m.right.q_rad, before.right.q_rad);
  EXPECT_EQ(m.left.q_rad, before.left.q_rad);
  EXPECT_TRUE(m.right.X_BT.translation().allFinite());
  EXPECT_TRUE(wrench(m.right).allFinite());
}

TEST(SimBackend, SamplesTheSensorsAtTheScenarioRate) {
  for (const double rate_hz : {1000.0, 500.0}) {
    Scenario sc = loadScenario(scenarioPath("config1"));
    sc.sensor.rate_hz = rate_hz;
    SimBackend backend(sc, robot());
    const double per_tick = rate_hz / sc.sim.control_hz;
    const long seq0 = backend.read().right.wrench_sequence;
    long prev = seq0;
    const int ticks = 50;
    for (int k = 0; k < ticks; ++k) {
      backend.write(Command::zero());
      const Measurement m = backend.read();
      EXPECT_NEAR(static_cast<double>(m.right.wrench_sequence - prev), per_tick, 1.0) << rate_hz << " Hz, tick " << k;
      EXPECT_EQ(m.left.wrench_sequence, m.right.wrench_sequence);
      EXPECT_LE(m.right.wrench_time_s, m.t_s + 1e-12);
      prev = m.right.wrench_sequence;
    }
    EXPECT_NEAR(static_cast<double>(prev - seq0), ticks * per_tick, 1.0) << rate_hz << " Hz";
  }
}

// A tick reads the mean of the sensor's samples since the previous tick (4 at
// 1 kHz and 250 Hz), as the Net F/T client gives it: white noise of sigma
// per sample is sigma / 2 per tick, and the tick-to-tick difference sigma /
// sqrt(2) (the latest sample alone: sigma sqrt(2)). Reading again without a
// step gives the same wrench.
TEST(SimBackend, ATickReadsTheMeanOfTheSamplesSinceTheLastTick) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  sc.sensor.force_noise_N = 0.2;  // well above what the settling cable moves per tick
  SimBackend backend(sc, robot());
  const double per_tick = sc.sensor.rate_hz / sc.sim.control_hz;
  ASSERT_DOUBLE_EQ(per_tick, 4.0);
  double prev_mean = 0.0, prev_latest = 0.0, ss_mean = 0.0, ss_latest = 0.0;
  const int ticks = 1000;
  for (int k = 0; k <= ticks; ++k) {
    backend.write(Command::zero());
    const Measurement m = backend.read();
    EXPECT_TRUE(bitEqual(wrench(m.right), wrench(backend.read().right))) << "tick " << k;
    const double mean = m.right.wrench_S.force_N.x();
    const double latest = backend.cellConst().sensorWrench(Arm::kRight).force_N.x();
    if (k > 0) {
      ss_mean += (mean - prev_mean) * (mean - prev_mean);
      ss_latest += (latest - prev_latest) * (latest - prev_latest);
    }
    prev_mean = mean;
    prev_latest = latest;
  }
  const double sd_mean = std::sqrt(ss_mean / ticks), sd_latest = std::sqrt(ss_latest / ticks);
  EXPECT_NEAR(sd_mean, 0.2 / std::sqrt(2.0), 0.1 * 0.2 / std::sqrt(2.0));
  EXPECT_NEAR(sd_latest, 0.2 * std::sqrt(2.0), 0.1 * 0.2 * std::sqrt(2.0));
}

TEST(SimBackend, StopHoldsTheArmsAndReportsStopped) {
  const Scenario sc = loadScenario(scenarioPath("config1"));
  SimBackend backend(sc, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  backend.write(waveCommand(10, dof));
  backend.stop();
  const Measurement stopped = backend.read();
  EXPECT_EQ(stopped.status, BackendStatus::kStopped);
  EXPECT_FALSE(stopped.status_text.empty());
  EXPECT_TRUE(stopped.right.qdot_rad_s.isZero());
  for (int k = 0; k < 5; ++k) backend.write(waveCommand(k, dof));
  const Measurement m = backend.read();
  EXPECT_EQ(m.status, BackendStatus::kStopped);
  EXPECT_EQ(m.right.q_rad, stopped.right.q_rad);
  EXPECT_EQ(m.left.q_rad, stopped.left.q_rad);
  EXPECT_TRUE(m.right.X_BT.isApprox(stopped.right.X_BT, 0.0));
}

TEST(SimBackend, RejectsAnUnreachableStart) {
  // [0.69, -0.44, 0.44] lies inside the workspace but out of the right arm's
  // reach. The cable is lengthened so that the loader's check of the cable
  // between the grippers (0.71 m apart) passes and the backend's IK decides.
  std::string text = edit(config1Text(), "right_tcp_m: [0.40, -0.14, 0.15]", "right_tcp_m: [0.69, -0.44, 0.44]");
  text = edit(text, "length_m: 0.30", "length_m: 1.00");
  text = edit(text, "left_s_m: 0.30", "left_s_m: 1.00");
  const Scenario sc = parseScenario(text, "unreachable.yaml");
  try {
    SimBackend backend(sc, robot());
    FAIL() << "built a backend with an unreachable start";
  } catch (const engine::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), "start.right_tcp_m") << what;
    EXPECT_NE(what.find("unreachable.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("start.right_tcp_m"), std::string::npos) << what;
    EXPECT_NE(what.find("[0.69, -0.44, 0.44]"), std::string::npos) << what;
  }
}

// The arms as EGM answers (the scenario's `arms:`): a command acts
// command_delay_cycles later.
TEST(SimBackend, ACommandActsCommandDelayCyclesLater) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  makeIdealWorld(sc);
  sc.arms.command_delay_cycles = 2;
  SimBackend backend(sc, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(dof);
  v[0] = 0.1;
  const Eigen::VectorXd q0 = backend.read().right.q_rad;
  backend.write(jointCommand(v));
  EXPECT_EQ(backend.read().right.q_rad, q0) << "one cycle after the command";
  backend.write(jointCommand(v));
  EXPECT_EQ(backend.read().right.q_rad, q0) << "two cycles after the command";
  backend.write(jointCommand(v));
  EXPECT_NEAR(backend.read().right.q_rad[0] - q0[0], 0.1 / sc.sim.control_hz, 1e-12);
}

// read() reports the joints of feedback_delay_cycles ago: the same commands
// on an ideal cell give, two cycles earlier, what the delayed one reads now.
TEST(SimBackend, TheJointsReadFeedbackDelayCyclesLate) {
  Scenario ideal = loadScenario(scenarioPath("config1"));
  makeIdealWorld(ideal);
  Scenario late = ideal;
  late.arms.feedback_delay_cycles = 2;
  SimBackend a(ideal, robot()), b(late, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  std::vector<Eigen::VectorXd> q_ideal{a.read().left.q_rad};
  for (int k = 0; k < 20; ++k) {
    a.write(waveCommand(k, dof));
    b.write(waveCommand(k, dof));
    q_ideal.push_back(a.read().left.q_rad);
    const Measurement m = b.read();
    const size_t then = q_ideal.size() >= 3 ? q_ideal.size() - 3 : 0;
    EXPECT_TRUE(bitEqual(m.left.q_rad, q_ideal[then])) << "tick " << k;
    EXPECT_TRUE(m.left.X_BT.isApprox(robot().arm(Arm::kLeft).tcpPose(q_ideal[then]), 1e-12)) << "tick " << k;
  }
  EXPECT_FALSE(bitEqual(q_ideal.back(), q_ideal[q_ideal.size() - 3])) << "the arms moved";
}

// The joints follow a step of the commanded velocity with the first-order
// lag joint_lag_s: 1 - exp(-t / tau) of it after t.
TEST(SimBackend, TheJointsFollowTheirCommandWithTheStatedLag) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  makeIdealWorld(sc);
  sc.arms.joint_lag_s = 0.02;
  SimBackend backend(sc, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(dof);
  v[1] = 0.2;
  const double tick_s = 1.0 / sc.sim.control_hz;
  for (int k = 1; k <= 25; ++k) {
    backend.write(jointCommand(v));
    const double expected = 0.2 * (1.0 - std::exp(-k * tick_s / 0.02));
    EXPECT_NEAR(backend.read().right.qdot_rad_s[1], expected, 1e-12) << "tick " << k;
  }
}

// The sensors' bias drifts as a random walk of the stated intensity, on its
// own random stream: the same cell without drift reads the same noise, and
// the difference is the drift. Its quadratic variation over the run is
// sigma^2 t per axis (within 10 % over 3 axes and 1000 ticks).
TEST(SimBackend, TheSensorBiasDriftsAsARandomWalkOfTheStatedIntensity) {
  Scenario still = loadScenario(scenarioPath("config1"));
  makeIdealWorld(still);
  still.sensor.rate_hz = still.sim.control_hz;  // one sample a tick: the tick reads the drift of its sample
  Scenario drifting = still;
  drifting.sensor.force_drift_N_per_sqrt_s = 0.01;
  drifting.sensor.torque_drift_Nm_per_sqrt_s = 0.0002;
  SimBackend a(still, robot()), b(drifting, robot());
  const int dof = robot().arm(Arm::kRight).dof();
  const Command stand = jointCommand(Eigen::VectorXd::Zero(dof));
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  double quadratic_variation = 0.0;
  const int ticks = 1000;
  for (int k = 0; k < ticks; ++k) {
    a.write(stand);
    b.write(stand);
    const Measurement ma = a.read(), mb = b.read();
    const engine::Wrench drift = b.cellConst().sensorBiasDrift(Arm::kRight);
    if (k > 0) {  // (the first tick's mean holds the cell's start sample too)
      EXPECT_LT((mb.right.wrench_S.force_N - drift.force_N - ma.right.wrench_S.force_N).norm(), 1e-9) << "tick " << k;
    }
    quadratic_variation += (drift.force_N - last).squaredNorm();
    last = drift.force_N;
  }
  const double t_s = ticks / still.sim.control_hz;
  EXPECT_NEAR(quadratic_variation / (3.0 * 0.01 * 0.01 * t_s), 1.0, 0.1);
  EXPECT_TRUE(a.cellConst().sensorBiasDrift(Arm::kLeft).force_N.isZero()) << "no drift stated, none drawn";
  EXPECT_FALSE(b.cellConst().sensorBiasDrift(Arm::kLeft).torque_Nm.isZero());
}

}  // namespace
}  // namespace capstan::sim
