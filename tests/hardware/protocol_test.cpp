// Capstan's own EGM and RDT codecs against independent encodings: EGM
// through libprotobuf (egm_fake.proto), RDT through hand-packed bytes.
#include "cell_fakes.h"

#include "engine/hardware/egm_messages.h"
#include "engine/hardware/rdt_protocol.h"

#include <gtest/gtest.h>

namespace capstan::hardware {
namespace {

std::vector<std::uint8_t> bytesOf(const std::string& s) { return {s.begin(), s.end()}; }

// Appends a double's 8 bytes as the wire has them (little-endian, as x86).
void appendDouble(std::vector<std::uint8_t>& v, double d) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &d, 8);
  for (int i = 0; i < 8; ++i) v.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

TEST(EgmCodec, DecodesWhatLibprotobufEncodes) {
  const auto bytes = bytesOf(capstan::testing::FakeEgmController::encodeRobot(42, {1, 2, 3, 4, 5, 6}, 7.5));
  EgmRobotMessage m;
  std::string error;
  ASSERT_TRUE(decodeEgmRobot(bytes.data(), bytes.size(), m, error)) << error;
  EXPECT_TRUE(m.has_header);
  EXPECT_EQ(m.seqno, 42u);
  EXPECT_EQ(m.tm_ms, 168u);
  EXPECT_EQ(m.mtype, EgmMessageType::kData);
  ASSERT_EQ(m.feedback_joints_deg.size(), 6u);
  EXPECT_DOUBLE_EQ(m.feedback_joints_deg[5], 6.0);
  ASSERT_EQ(m.feedback_external_deg.size(), 1u);
  EXPECT_DOUBLE_EQ(m.feedback_external_deg[0], 7.5);
  EXPECT_TRUE(m.has_feedback_pose);
  EXPECT_DOUBLE_EQ(m.feedback_pos_mm.y(), -100.0);
  EXPECT_DOUBLE_EQ(m.feedback_quat[0], 1.0);
  EXPECT_TRUE(m.has_feedback_time);
  EXPECT_EQ(m.feedback_sec, 1700000000u);
  EXPECT_EQ(m.motor_state, EgmMotorState::kOn);
  EXPECT_EQ(m.mci_state, EgmMciState::kRunning);
  EXPECT_TRUE(m.mci_convergence_met);
  EXPECT_EQ(m.rapid_state, EgmRapidState::kRunning);
  EXPECT_DOUBLE_EQ(m.utilization_rate, 12.5);
}

TEST(EgmCodec, AcceptsPackedRepeatedDoublesAndSkipsUnknownFields) {
  // A packed joints field (what a proto3 peer would send) and an unknown field 15.
  abb::egm::EgmJoints j;
  for (double d : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) j.add_joints(d);
  std::vector<std::uint8_t> joints_packed = {0x0A, 48};
  for (double d : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) appendDouble(joints_packed, d);
  std::vector<std::uint8_t> ext = {0x0A, 8};
  appendDouble(ext, -3.0);
  std::vector<std::uint8_t> fb;
  fb.push_back(0x0A);
  fb.push_back(static_cast<std::uint8_t>(joints_packed.size()));
  fb.insert(fb.end(), joints_packed.begin(), joints_packed.end());
  fb.push_back(0x1A);
  fb.push_back(static_cast<std::uint8_t>(ext.size()));
  fb.insert(fb.end(), ext.begin(), ext.end());
  std::vector<std::uint8_t> msg = {0x0A, 0x02, 0x08, 0x07};  // header {seqno: 7}
  msg.push_back(0x12);
  msg.push_back(static_cast<std::uint8_t>(fb.size()));
  msg.insert(msg.end(), fb.begin(), fb.end());
  msg.insert(msg.end(), {0x78, 0x2A});  // field 15, varint 42: unknown
  EgmRobotMessage m;
  std::string error;
  ASSERT_TRUE(decodeEgmRobot(msg.data(), msg.size(), m, error)) << error;
  EXPECT_EQ(m.seqno, 7u);
  ASSERT_EQ(m.feedback_joints_deg.size(), 6u);
  EXPECT_DOUBLE_EQ(m.feedback_joints_deg[3], 4.0);
  EXPECT_DOUBLE_EQ(m.feedback_external_deg.at(0), -3.0);
  // The libprotobuf reading of the same bytes agrees.
  abb::egm::EgmRobot ref;
  ASSERT_TRUE(ref.ParseFromArray(msg.data(), static_cast<int>(msg.size())));
  EXPECT_DOUBLE_EQ(ref.feedback().joints().joints(3), 4.0);
}

TEST(EgmCodec, EverySliceOfAMessageIsRejectedOrDecodedNeverOverread) {
  const auto bytes = bytesOf(capstan::testing::FakeEgmController::encodeRobot(9, {1, 2, 3, 4, 5, 6}, 7));
  int rejected = 0;
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    // A copy of exactly n bytes: AddressSanitizer builds catch any read past it.
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(n));
    EgmRobotMessage m;
    std::string error;
    if (!decodeEgmRobot(cut.data(), cut.size(), m, error)) {
      ++rejected;
      EXPECT_FALSE(error.empty());
    }
  }
  EXPECT_GT(rejected, static_cast<int>(bytes.size()) / 2);
}

TEST(EgmCodec, OurSensorMessageIsWhatLibprotobufReads) {
  EgmSensorMessage s;
  s.seqno = 77;
  s.tm_ms = 1234;
  s.planned_joints_deg = {1, 2, 3, 4, 5, 6};
  s.planned_external_deg = {-45};
  s.speed_joints_deg_s = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  s.speed_external_deg_s = {-0.7};
  const auto bytes = encodeEgmSensor(s);
  abb::egm::EgmSensor ref;
  ASSERT_TRUE(ref.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())));
  EXPECT_EQ(ref.header().seqno(), 77u);
  EXPECT_EQ(ref.header().tm(), 1234u);
  EXPECT_EQ(ref.header().mtype(), abb::egm::EgmHeader::MSGTYPE_CORRECTION);
  ASSERT_EQ(ref.planned().joints().joints_size(), 6);
  EXPECT_DOUBLE_EQ(ref.planned().joints().joints(2), 3.0);
  EXPECT_DOUBLE_EQ(ref.planned().externaljoints().joints(0), -45.0);
  EXPECT_DOUBLE_EQ(ref.speedref().joints().joints(5), 0.6);
  EXPECT_DOUBLE_EQ(ref.speedref().externaljoints().joints(0), -0.7);
}

TEST(YumiJoints, TheArmAngleTravelsAsTheFirstExternalJoint) {
  Eigen::VectorXd q(7);
  q << 0.1, 0.2, 0.7, 0.3, 0.4, 0.5, 0.6;  // URDF order: joint 1 2 7 3 4 5 6
  std::vector<double> robot, external;
  YumiJointMap::fromUrdf(q, robot, external);
  ASSERT_EQ(robot.size(), 6u);
  ASSERT_EQ(external.size(), 1u);
  EXPECT_NEAR(external[0], 0.7 * 180 / 3.14159265358979323846, 1e-9);
  EXPECT_NEAR(robot[2], 0.3 * 180 / 3.14159265358979323846, 1e-9);
  Eigen::VectorXd back;
  ASSERT_TRUE(YumiJointMap::toUrdf(robot, external, back));
  EXPECT_TRUE(back.isApprox(q, 1e-12));
  EXPECT_FALSE(YumiJointMap::toUrdf({1, 2, 3, 4, 5}, {1}, back));
  EXPECT_FALSE(YumiJointMap::toUrdf({1, 2, 3, 4, 5, 6}, {}, back));
}

TEST(RdtCodec, RequestAndRecordMatchHandPackedBigEndianBytes) {
  const auto req = encodeRdtRequest({rdt::kHeader, rdt::kStartRealtime, 0});
  const std::array<std::uint8_t, 8> want = {0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0};
  EXPECT_EQ(req, want);
  RdtRequest back;
  EXPECT_TRUE(decodeRdtRequest(req.data(), req.size(), back));
  EXPECT_EQ(back.command, rdt::kStartRealtime);
  const auto bias = encodeRdtRequest({rdt::kHeader, rdt::kSetSoftwareBias, 0});
  EXPECT_EQ(bias[3], 0x42);

  const auto hand = capstan::testing::FakeNetFtBox::record(0x01020304, 5, 0x80000000u, {1000000, -2, 3, -4000, 5, -6});
  ASSERT_EQ(hand.size(), rdt::kRecordSize);
  const RdtRecord r = decodeRdtRecord(hand.data());
  EXPECT_EQ(r.rdt_sequence, 0x01020304u);
  EXPECT_EQ(r.ft_sequence, 5u);
  EXPECT_EQ(r.status, 0x80000000u);
  EXPECT_EQ(r.counts[0], 1000000);
  EXPECT_EQ(r.counts[1], -2);
  EXPECT_EQ(r.counts[3], -4000);
  const auto again = encodeRdtRecord(r);
  EXPECT_TRUE(std::equal(again.begin(), again.end(), hand.begin()));
  EXPECT_EQ(rdtRecordCount(36), 1u);
  EXPECT_EQ(rdtRecordCount(72), 2u);
  EXPECT_EQ(rdtRecordCount(35), 0u);
  EXPECT_EQ(rdtRecordCount(0), 0u);
}

}  // namespace
}  // namespace capstan::hardware
