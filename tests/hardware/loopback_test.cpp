// The hardware backend against loopback fakes of the YuMi controller (EGM)
// and of two Net F/T boxes (RDT) on 127.0.0.1.
#include "cell_fakes.h"

#include "engine/control/robot_model.h"
#include "engine/hardware/hardware_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

namespace capstan::hardware {
namespace {

using capstan::testing::Clock;
using capstan::testing::FakeEgmController;
using capstan::testing::FakeNetFtBox;

const engine::RobotModel& robot() {
  static const engine::RobotModel r = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  return r;
}

constexpr double kCpf = 1e6, kCpt = 2e6;

// Which watchdog a test runs with. The template's (3 EGM cycles, 20 ms of
// Net F/T) for the tests of the watchdog itself; the wide one
// (cell_fakes.h) for the tests of everything else.
enum class Watchdog { kTemplate, kWide };

// The cell's template with every address on loopback and ephemeral ports.
HardwareConfig loopbackConfig(std::uint16_t ft_right_port, std::uint16_t ft_left_port, Watchdog watchdog) {
  HardwareConfig c = loadHardwareConfig(std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_cell.yaml");
  for (ArmConfig* a : {&c.right, &c.left}) {
    Endpoint::parse("127.0.0.1", 0, a->egm.local);
    Endpoint::parse("127.0.0.1", 0, a->egm.controller);
    Endpoint::parse("127.0.0.1", 0, a->ft.local);
    a->ft.counts_per_force = kCpf;
    a->ft.counts_per_torque = kCpt;
  }
  Endpoint::parse("127.0.0.1", ft_right_port, c.right.ft.sensor);
  Endpoint::parse("127.0.0.1", ft_left_port, c.left.ft.sensor);
  if (watchdog == Watchdog::kWide) {
    c.egm_missed_cycles = capstan::testing::kWideEgmMissedCycles;
    c.ft_timeout_s = capstan::testing::kWideFtTimeout_s;
  }
  return c;
}

// Two arms, two sensors, and the backend connected to them.
struct Cell {
  FakeNetFtBox ft_right{"127.0.0.1", kCpf, kCpt}, ft_left{"127.0.0.1", kCpf, kCpt};
  HardwareBackend backend;
  std::unique_ptr<FakeEgmController> egm_right, egm_left;

  explicit Cell(Watchdog watchdog = Watchdog::kWide, bool start_streams = true)
      : backend(loopbackConfig(ft_right.port(), ft_left.port(), watchdog), robot()) {
    ft_right.start();
    ft_left.start();
    std::string error;
    const bool ok = backend.connect(error);
    EXPECT_TRUE(ok) << error;
    egm_right = std::make_unique<FakeEgmController>("127.0.0.1", backend.egmPort(engine::Arm::kRight));
    egm_left = std::make_unique<FakeEgmController>("127.0.0.1", backend.egmPort(engine::Arm::kLeft));
    egm_right->setJointsDeg({10, -20, 30, 40, 50, 60}, -70);
    egm_left->setJointsDeg({-10, -25, 35, 45, 55, 65}, 75);
    if (start_streams) {
      egm_right->start();
      egm_left->start();
    }
  }
  // Ticks read/write with zero velocity until the backend reports ok.
  bool waitOk(double timeout_s = 2.0) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    while (Clock::now() < end) {
      const auto m = backend.read();
      backend.write(engine::Command::zero());
      if (m.status == engine::BackendStatus::kOk) return true;
    }
    return false;
  }
};

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(HardwareLoopback, TenSecondsAt250HzWithBothArmsAndTheJointMapping) {
  Cell cell;
  ASSERT_TRUE(cell.waitOk());
  cell.ft_right.setWrench({1.5, -2.0, 3.0, 0.1, -0.05, 0.02});
  const auto first = cell.backend.read();
  // The joint mapping: URDF order 1 2 7 3 4 5 6, the arm angle from the external axis, degrees to radians.
  const double expect_right[7] = {10, -20, -70, 30, 40, 50, 60};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(first.right.q_rad[i], expect_right[i] * kDeg, 1e-9) << "joint " << i;
  EXPECT_NEAR(first.left.q_rad[2], 75 * kDeg, 1e-9);

  // 10 s: the right arm's joint 7 (URDF index 2) moves at 0.02 rad/s, everything else holds.
  engine::Command cmd;
  cmd.qdot_right_rad_s = Eigen::VectorXd::Zero(7);
  cmd.qdot_right_rad_s[2] = 0.02;
  cmd.qdot_left_rad_s = Eigen::VectorXd::Zero(7);
  const auto t0 = Clock::now();
  long ticks = 0, not_ok = 0;
  const std::uint64_t replies0 = cell.egm_right->replies();
  const std::uint64_t sent0 = cell.egm_right->sent();
  engine::Measurement m;
  while (Clock::now() - t0 < std::chrono::seconds(10)) {
    m = cell.backend.read();
    if (m.status != engine::BackendStatus::kOk) ++not_ok;
    cell.backend.write(cmd);
    ++ticks;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double rate = ticks / wall;
  std::printf("loopback: %ld ticks in %.2f s = %.1f Hz, %ld not ok\n", ticks, wall, rate, not_ok);
  // The controller is the clock: read() waits for its next cycle, so there
  // are never more ticks than cycles (a read() that did not wait would tick
  // thousands of times a second). Fewer is the scheduler's doing: a test
  // thread stalled past a 4 ms cycle finds two messages and takes the newer
  // (1916 to 2394 ticks for 2500 cycles on this 2-core VM, idle or loaded,
  // which is why this is no longer within 3 %); the rate is printed, not
  // asserted, and timing bars belong in bench/ (capstan-run rt-check). The
  // lower bound still catches a read() that waits for every other cycle.
  const double cycles = static_cast<double>(cell.egm_right->sent() - sent0);
  EXPECT_LE(static_cast<double>(ticks), 1.03 * cycles) << "read() does not wait for the controller's cycle";
  EXPECT_GE(static_cast<double>(ticks), 0.6 * cycles) << "read() waits past the next cycle";
  EXPECT_GT(cycles, 2000.0) << "10 s at 250 Hz";
  EXPECT_EQ(not_ok, 0) << m.status_text;
  EXPECT_GE(cell.egm_right->replies() - replies0, static_cast<std::uint64_t>(ticks * 0.97)) << "a reply for every tick";
  EXPECT_EQ(cell.egm_right->badReplies(), 0u);
  EXPECT_EQ(cell.egm_left->badReplies(), 0u);
  // The arm angle moved by 0.02 rad/s over the ticks' control periods (the
  // backend plans one 4 ms period a tick: the fake's own pace, 218 to 250
  // cycles a second here, is not the arm's), the other joints did not.
  const auto j = cell.egm_right->jointsDeg();
  EXPECT_NEAR(j[6], -70.0 + 0.02 * static_cast<double>(ticks) * 0.004 / kDeg, 0.6);
  EXPECT_NEAR(j[0], 10.0, 1e-6);
  EXPECT_NEAR(j[5], 60.0, 1e-6);
  EXPECT_NEAR(cell.egm_right->lastSpeedDegS()[6], 0.02 / kDeg, 1e-6);
  EXPECT_NEAR(m.right.q_rad[2], j[6] * kDeg, 0.01);
  const auto left = cell.egm_left->jointsDeg();
  EXPECT_NEAR(left[6], 75.0, 1e-6);
  // Scaling: counts back to N and N m (torque at its own counts per unit).
  EXPECT_NEAR(m.right.wrench_S.force_N.x(), 1.5, 1e-6);
  EXPECT_NEAR(m.right.wrench_S.force_N.y(), -2.0, 1e-6);
  EXPECT_NEAR(m.right.wrench_S.torque_Nm.x(), 0.1, 1e-6);
  EXPECT_NEAR(m.right.wrench_S.torque_Nm.z(), 0.02, 1e-6);
  // Poses from the URDF's FK of the measured joints.
  EXPECT_TRUE(m.right.X_BT.isApprox(robot().arm(engine::Arm::kRight).tcpPose(m.right.q_rad)));
  for (const StreamStats& s : cell.backend.streamStats()) {
    EXPECT_EQ(s.gaps, 0u) << s.name;
    EXPECT_EQ(s.malformed, 0u) << s.name;
    EXPECT_EQ(s.foreign, 0u) << s.name;
  }
}

TEST(HardwareLoopback, SoftwareBiasZeroesTheReading) {
  Cell cell;
  cell.ft_left.setWrench({0.5, 0.25, -4.0, 0.0, 0.01, 0.0});
  ASSERT_TRUE(cell.waitOk());
  for (int i = 0; i < 20; ++i) cell.backend.read();
  EXPECT_NEAR(cell.backend.read().left.wrench_S.force_N.z(), -4.0, 1e-6);
  ASSERT_TRUE(cell.backend.biasSensors());
  for (int i = 0; i < 30; ++i) cell.backend.read();
  const auto m = cell.backend.read();
  EXPECT_NEAR(m.left.wrench_S.force_N.norm(), 0.0, 1e-6);
  EXPECT_EQ(cell.ft_left.biasRequests(), 1u);
}

TEST(HardwareLoopback, SequenceGapsAndOutOfOrderAreCounted) {
  Cell cell;
  ASSERT_TRUE(cell.waitOk());
  cell.egm_right->skipSequence(5);
  cell.ft_left.skipSequence(10);
  for (int i = 0; i < 50; ++i) cell.backend.read();
  cell.egm_left->repeatSequence();
  for (int i = 0; i < 50; ++i) cell.backend.read();
  const auto stats = cell.backend.streamStats();
  EXPECT_EQ(stats[0].gaps, 5u) << stats[0].name;
  EXPECT_EQ(stats[3].gaps, 10u) << stats[3].name;
  EXPECT_EQ(stats[1].out_of_order, 1u) << stats[1].name;
  EXPECT_GT(stats[0].lossRatio(), 0.0);
}

TEST(HardwareLoopback, EgmWatchdogFiresWithinThreeCyclesAndHoldsTheArms) {
  Cell cell(Watchdog::kTemplate);
  ASSERT_TRUE(cell.waitOk());
  cell.egm_left->stopSending();
  const auto silent_since = cell.egm_left->lastSend();
  engine::Measurement m;
  Clock::time_point last_ok_start = silent_since;
  do {
    const auto start = Clock::now();
    m = cell.backend.read();
    if (m.status == engine::BackendStatus::kOk) last_ok_start = start;
  } while (m.status == engine::BackendStatus::kOk && Clock::now() - silent_since < std::chrono::seconds(1));
  const double detected_s = std::chrono::duration<double>(Clock::now() - silent_since).count();
  const double last_ok_s = std::chrono::duration<double>(last_ok_start - silent_since).count();
  std::printf("egm watchdog: fault %.1f ms after the last message (last ok read began at %.1f ms): %s\n",
              detected_s * 1e3, last_ok_s * 1e3, m.status_text.c_str());
  ASSERT_EQ(m.status, engine::BackendStatus::kFault);
  EXPECT_NE(m.status_text.find("egm left"), std::string::npos) << m.status_text;
  // Not before three cycles of silence, and no read that began after them
  // (with one cycle of slack for the message's way to the backend) said ok.
  // That bound is the scheduler's no matter how late it wakes the test
  // thread: the wall time of detection was asserted before, and a loaded VM
  // that woke the thread 4 to 6 ms late (17.2 and 18.4 ms seen) or stalled it
  // 84 ms failed it for no fault of the watchdog; the product's deadline is
  // rt-check's.
  EXPECT_GE(detected_s, 3 * 0.004 - 0.001) << "the watchdog fired before three cycles of silence";
  EXPECT_LE(last_ok_s, 3 * 0.004 + 0.004) << "a read after three cycles of silence said ok";
  // The right arm is held where it was, whatever the engine asks.
  const auto held = cell.egm_right->jointsDeg();
  engine::Command cmd;
  cmd.qdot_right_rad_s = Eigen::VectorXd::Constant(7, 0.5);
  cmd.qdot_left_rad_s = Eigen::VectorXd::Constant(7, 0.5);
  for (int i = 0; i < 25; ++i) {
    cell.backend.read();
    cell.backend.write(cmd);
  }
  const auto after = cell.egm_right->jointsDeg();
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(after[i], held[i], 1e-9) << "joint " << i;
  EXPECT_NEAR(cell.egm_right->lastSpeedDegS()[0], 0.0, 1e-12);
}

TEST(HardwareLoopback, FtWatchdogFiresWithin20ms) {
  Cell cell(Watchdog::kTemplate);
  ASSERT_TRUE(cell.waitOk());
  cell.ft_right.pause(true);
  const auto t_pause = Clock::now();
  engine::Measurement m;
  Clock::time_point last_ok_start = t_pause;
  do {
    const auto start = Clock::now();
    m = cell.backend.read();
    if (m.status == engine::BackendStatus::kOk) last_ok_start = start;
    cell.backend.write(engine::Command::zero());
  } while (m.status == engine::BackendStatus::kOk && Clock::now() - t_pause < std::chrono::seconds(1));
  const auto last_record = cell.ft_right.lastSend();
  const double detected_s = std::chrono::duration<double>(Clock::now() - last_record).count();
  const double last_ok_s = std::chrono::duration<double>(last_ok_start - last_record).count();
  std::printf("ft watchdog: fault %.1f ms after the last record (last ok read began at %.1f ms): %s\n",
              detected_s * 1e3, last_ok_s * 1e3, m.status_text.c_str());
  ASSERT_EQ(m.status, engine::BackendStatus::kFault);
  EXPECT_NE(m.status_text.find("ft right"), std::string::npos) << m.status_text;
  // Not before 20 ms of silence, and no read that began after them (with a
  // cycle's slack for the record's way) said ok: the scheduler's lateness
  // in waking the test thread (30.8 ms seen) no longer counts against it.
  EXPECT_GE(detected_s, 0.020 - 0.001) << "the watchdog fired before 20 ms of silence";
  EXPECT_LE(last_ok_s, 0.020 + 0.004) << "a read after 20 ms of silence said ok";
  // Latched until released, then healthy again once the sensor streams.
  cell.ft_right.pause(false);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cell.backend.read().status, engine::BackendStatus::kFault);
  cell.backend.clearFault();
  EXPECT_EQ(cell.backend.read().status, engine::BackendStatus::kOk);
}

TEST(HardwareLoopback, ForcesAboveTheLimitAndDeviceErrorsFault) {
  Cell cell;
  ASSERT_TRUE(cell.waitOk());
  cell.ft_left.setWrench({0, 0, 25.0, 0, 0, 0});  // limit 20 N in the template
  engine::Measurement m;
  for (int i = 0; i < 20 && m.status != engine::BackendStatus::kFault; ++i) m = cell.backend.read();
  EXPECT_EQ(m.status, engine::BackendStatus::kFault);
  EXPECT_NE(m.status_text.find("ft left: force"), std::string::npos) << m.status_text;
  cell.ft_left.setWrench({0, 0, 1.0, 0, 0, 0});
  cell.ft_right.setStatus(0x80000000u);
  for (int i = 0; i < 5; ++i) cell.backend.read();
  cell.backend.clearFault();
  m = {};
  for (int i = 0; i < 20 && m.status != engine::BackendStatus::kFault; ++i) m = cell.backend.read();
  EXPECT_NE(m.status_text.find("ft right: status word 0x80000000"), std::string::npos) << m.status_text;
}

TEST(HardwareLoopback, ForeignPeersAndGarbageAreDroppedNeverUsed) {
  Cell cell;
  ASSERT_TRUE(cell.waitOk());
  // Another host (127.0.0.2 is loopback too, but not the configured peer).
  capstan::testing::RawUdp intruder("127.0.0.2", 0);
  ASSERT_TRUE(intruder.ok());
  const std::string foreign = FakeEgmController::encodeRobot(999999, {90, 90, 90, 90, 90, 90}, 90);
  for (int i = 0; i < 100; ++i) {
    intruder.sendTo("127.0.0.1", cell.backend.egmPort(engine::Arm::kRight), foreign.data(), foreign.size());
    intruder.sendTo("127.0.0.1", cell.backend.egmPort(engine::Arm::kLeft), foreign.data(), foreign.size());
    const auto m = cell.backend.read();
    cell.backend.write(engine::Command::zero());
    ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
    EXPECT_NEAR(m.right.q_rad[0], 10 * kDeg, 1e-9);
  }
  // Garbage from the right peer: malformed, counted, dropped.
  cell.egm_right->sendRaw({0x0A, 0x05, 0x08});                     // a header claiming 5 bytes, with 1
  cell.egm_right->sendRaw({0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});  // endless varint
  cell.egm_right->sendRaw({0x08, 0x01});                           // a field 1 that is a varint, not a header
  const std::string no_joints = [] {
    abb::egm::EgmRobot r;
    r.mutable_header()->set_seqno(1);
    return r.SerializeAsString();
  }();
  cell.egm_right->sendRaw(std::vector<std::uint8_t>(no_joints.begin(), no_joints.end()));  // incomplete
  for (int i = 0; i < 25; ++i) {
    const auto m = cell.backend.read();
    cell.backend.write(engine::Command::zero());
    EXPECT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
  }
  const auto stats = cell.backend.streamStats();
  EXPECT_GE(stats[0].foreign, 100u);
  EXPECT_GE(stats[1].foreign, 100u);
  EXPECT_EQ(stats[0].malformed, 4u);
}

TEST(HardwareLoopback, ForeignShortAndOutOfOrderFtRecordsAreDropped) {
  Cell cell;
  cell.ft_right.setWrench({0.2, 0, 0, 0, 0, 0});
  ASSERT_TRUE(cell.waitOk());
  capstan::testing::RawUdp intruder("127.0.0.2", 0);
  const std::uint16_t port = cell.backend.ftPort(engine::Arm::kRight);
  const auto big = FakeNetFtBox::record(999999, 1, 0, {50000000, 0, 0, 0, 0, 0});  // 50 N
  for (int i = 0; i < 50; ++i) {
    intruder.sendTo("127.0.0.1", port, big.data(), big.size());
    if (i % 10 == 0) {
      cell.ft_right.sendRaw(std::vector<std::uint8_t>(big.begin(), big.begin() + 35), port);  // short
      cell.ft_right.sendRaw(FakeNetFtBox::record(1, 1, 0, {50000000, 0, 0, 0, 0, 0}), port);  // old sequence
    }
    const auto m = cell.backend.read();
    cell.backend.write(engine::Command::zero());
    ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
    EXPECT_NEAR(m.right.wrench_S.force_N.x(), 0.2, 1e-6);
  }
  const auto stats = cell.backend.streamStats();
  EXPECT_GE(stats[2].foreign, 50u);
  EXPECT_EQ(stats[2].malformed, 5u);
  EXPECT_EQ(stats[2].out_of_order, 5u);
}

// A controller that restarts its EGM session counts from 1 again: after the
// silence, the new count is taken (a restart), not dropped as out of order.
TEST(HardwareLoopback, AControllerRestartIsFollowedAfterTheFault) {
  Cell cell;
  ASSERT_TRUE(cell.waitOk());
  for (int i = 0; i < 50; ++i) cell.backend.read();
  cell.egm_left->stopSending();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // past the wide watchdog's 1 s
  EXPECT_EQ(cell.backend.read().status, engine::BackendStatus::kFault);
  // The new session: another sender port, its sequence from 1.
  FakeEgmController again("127.0.0.1", cell.backend.egmPort(engine::Arm::kLeft));
  again.setJointsDeg({-10, -25, 35, 45, 55, 65}, 75);
  again.start();
  cell.backend.clearFault();
  ASSERT_TRUE(cell.waitOk());
  for (int i = 0; i < 50; ++i) {
    const auto m = cell.backend.read();
    cell.backend.write(engine::Command::zero());
    ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
  }
  EXPECT_GT(again.replies(), 40u) << "the answers go to the new session's port";
  const auto stats = cell.backend.streamStats();
  EXPECT_EQ(stats[1].restarts, 1u);
  EXPECT_EQ(stats[1].out_of_order, 0u);
}

// Time alignment of a 1 kHz sensor with a 250 Hz tick: the latest record,
// or the mean of every record since the previous tick.
TEST(NetFtClientAlignment, LatestOrMeanSinceTheLastTick) {
  for (FtAlignment mode : {FtAlignment::kLatest, FtAlignment::kMeanSinceLastTick}) {
    FakeNetFtBox box("127.0.0.1", kCpf, kCpt);
    box.setRamp(true);
    box.start();
    NetFtConfig c;
    c.name = "ft test";
    Endpoint::parse("127.0.0.1", box.port(), c.sensor);
    Endpoint::parse("127.0.0.1", 0, c.local);
    c.counts_per_force = kCpf;
    c.counts_per_torque = kCpt;
    c.alignment = mode;
    NetFtClient client(c);
    std::string error;
    ASSERT_TRUE(client.start(error)) << error;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    FtSample prev = client.take();
    ASSERT_TRUE(prev.valid);
    int checked = 0;
    for (int k = 0; k < 25; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
      const FtSample s = client.take();
      if (s.records == 0) continue;
      const double latest = 0.001 * s.rdt_sequence;
      const double mean = 0.001 * (prev.rdt_sequence + 1 + s.rdt_sequence) / 2.0;  // consecutive records
      EXPECT_EQ(static_cast<std::uint32_t>(s.records), s.rdt_sequence - prev.rdt_sequence);
      EXPECT_NEAR(s.wrench.force_N.x(), mode == FtAlignment::kLatest ? latest : mean, 1e-6);
      prev = s;
      ++checked;
    }
    EXPECT_GT(checked, 15);
    client.stop();
    box.shutdown();
  }
}

}  // namespace
}  // namespace capstan::hardware
