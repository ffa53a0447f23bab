// libFuzzer target: the EGM decoder on arbitrary datagrams. Every input
// must be decoded or rejected without a crash, a hang or a read outside it;
// a decoded message must survive the YuMi joint mapping.
#include "engine/hardware/egm_messages.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  capstan::hardware::EgmRobotMessage m;
  std::string error;
  if (capstan::hardware::decodeEgmRobot(data, size, m, error)) {
    Eigen::VectorXd q;
    capstan::hardware::YumiJointMap::toUrdf(m.feedback_joints_deg, m.feedback_external_deg, q);
    capstan::hardware::EgmSensorMessage reply;
    reply.seqno = m.seqno;
    reply.planned_joints_deg = m.feedback_joints_deg;
    reply.planned_external_deg = m.feedback_external_deg;
    (void)capstan::hardware::encodeEgmSensor(reply);
  }
  return 0;
}
