#include "engine/hardware/egm_messages.h"

#include "engine/hardware/protobuf_wire.h"

#include <cmath>

namespace capstan::hardware {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Each decoder reads one nested message; false with `error` set on malformed input.
using Bytes = const std::uint8_t*;

bool fail(std::string& error, const std::string& what, const WireReader& r) {
  error = what + (r.error().empty() ? "" : ": " + r.error());
  return false;
}

bool expect(const WireField& f, WireType t, const char* name, std::string& error) {
  if (f.type == t) return true;
  error = std::string("field ") + name + " has wire type " + std::to_string(static_cast<int>(f.type));
  return false;
}

bool decodeJoints(const WireField& outer, std::vector<double>& joints, const char* name, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, name, error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.number != 1) continue;
    if (!appendDoubles(f, joints)) {
      error = std::string(name) + ".joints is not a double";
      return false;
    }
  }
  return r.error().empty() || fail(error, name, r);
}

bool decodeVector(const WireField& outer, double* v, int n, const char* name, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, name, error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.number < 1 || static_cast<int>(f.number) > n) continue;
    if (!expect(f, WireType::kFixed64, name, error)) return false;
    v[f.number - 1] = f.asDouble();
  }
  return r.error().empty() || fail(error, name, r);
}

bool decodePose(const WireField& outer, EgmRobotMessage& m, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, "feedBack.cartesian", error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.number == 1 && !decodeVector(f, m.feedback_pos_mm.data(), 3, "feedBack.cartesian.pos", error)) return false;
    if (f.number == 2 && !decodeVector(f, m.feedback_quat.data(), 4, "feedBack.cartesian.orient", error)) return false;
  }
  if (!r.error().empty()) return fail(error, "feedBack.cartesian", r);
  m.has_feedback_pose = true;
  return true;
}

bool decodeClock(const WireField& outer, EgmRobotMessage& m, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, "feedBack.time", error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.type != WireType::kVarint) continue;
    if (f.number == 1) m.feedback_sec = f.varint;
    if (f.number == 2) m.feedback_usec = f.varint;
  }
  if (!r.error().empty()) return fail(error, "feedBack.time", r);
  m.has_feedback_time = true;
  return true;
}

// EgmFeedBack and EgmPlanned share their layout: joints = 1, cartesian = 2,
// externalJoints = 3, time = 4.
bool decodeFeedback(const WireField& outer, EgmRobotMessage& m, bool planned, std::string& error) {
  const char* name = planned ? "planned" : "feedBack";
  if (!expect(outer, WireType::kLengthDelimited, name, error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    bool ok = true;
    if (f.number == 1) {
      ok = decodeJoints(f, planned ? m.planned_joints_deg : m.feedback_joints_deg, name, error);
    } else if (f.number == 3) {
      ok = decodeJoints(f, planned ? m.planned_external_deg : m.feedback_external_deg, name, error);
    } else if (!planned && f.number == 2) {
      ok = decodePose(f, m, error);
    } else if (!planned && f.number == 4) {
      ok = decodeClock(f, m, error);
    }
    if (!ok) return false;
  }
  return r.error().empty() || fail(error, name, r);
}

// The state messages: one enum at field 1.
bool decodeState(const WireField& outer, int& state, const char* name, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, name, error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.number == 1 && f.type == WireType::kVarint) state = static_cast<int>(f.varint & 0xFF);
  }
  return r.error().empty() || fail(error, name, r);
}

bool decodeHeader(const WireField& outer, EgmRobotMessage& m, std::string& error) {
  if (!expect(outer, WireType::kLengthDelimited, "header", error)) return false;
  WireReader r(outer.data, outer.size);
  WireField f;
  while (r.next(f)) {
    if (f.type != WireType::kVarint) continue;
    if (f.number == 1) m.seqno = static_cast<std::uint32_t>(f.varint);
    if (f.number == 2) m.tm_ms = static_cast<std::uint32_t>(f.varint);
    if (f.number == 3) m.mtype = f.varint <= 4 ? static_cast<EgmMessageType>(f.varint) : EgmMessageType::kUndefined;
  }
  if (!r.error().empty()) return fail(error, "header", r);
  m.has_header = true;
  return true;
}

template <typename E>
E enumOr(int v, int max) {
  return (v >= 0 && v <= max) ? static_cast<E>(v) : E::kUndefined;
}

std::vector<std::uint8_t> jointsMessage(const std::vector<double>& joints) {
  WireWriter w;
  for (double d : joints) w.fixed64Double(1, d);
  return w.buffer();
}

}  // namespace

bool decodeEgmRobot(const std::uint8_t* data, std::size_t size, EgmRobotMessage& out, std::string& error) {
  out = EgmRobotMessage{};
  error.clear();
  WireReader r(data, size);
  WireField f;
  while (r.next(f)) {
    bool ok = true;
    int state = 0;
    switch (f.number) {
      case 1: ok = decodeHeader(f, out, error); break;
      case 2: ok = decodeFeedback(f, out, false, error); break;
      case 3: ok = decodeFeedback(f, out, true, error); break;
      case 4:
        ok = decodeState(f, state, "motorState", error);
        out.motor_state = enumOr<EgmMotorState>(state, 2);
        break;
      case 5:
        ok = decodeState(f, state, "mciState", error);
        out.mci_state = enumOr<EgmMciState>(state, 3);
        break;
      case 6: out.mci_convergence_met = f.type == WireType::kVarint && f.varint != 0; break;
      case 8:
        ok = decodeState(f, state, "rapidExecState", error);
        out.rapid_state = enumOr<EgmRapidState>(state, 2);
        break;
      case 10:
        if (f.type == WireType::kFixed64) {
          out.utilization_rate = f.asDouble();
          out.has_utilization = true;
        }
        break;
      default: break;  // testSignals, measuredForce and anything newer: skipped
    }
    if (!ok) return false;
  }
  if (!r.error().empty()) return fail(error, "EgmRobot", r);
  return true;
}

std::vector<std::uint8_t> encodeEgmSensor(const EgmSensorMessage& msg) {
  WireWriter header;
  header.varint(1, msg.seqno);
  header.varint(2, msg.tm_ms);
  header.varint(3, static_cast<std::uint64_t>(msg.mtype));
  WireWriter planned;
  if (!msg.planned_joints_deg.empty()) planned.bytes(1, jointsMessage(msg.planned_joints_deg));
  if (!msg.planned_external_deg.empty()) planned.bytes(3, jointsMessage(msg.planned_external_deg));
  WireWriter speed;
  if (!msg.speed_joints_deg_s.empty()) speed.bytes(1, jointsMessage(msg.speed_joints_deg_s));
  if (!msg.speed_external_deg_s.empty()) speed.bytes(3, jointsMessage(msg.speed_external_deg_s));
  WireWriter w;
  w.bytes(1, header.buffer());
  w.bytes(2, planned.buffer());
  if (!speed.buffer().empty()) w.bytes(3, speed.buffer());
  return w.buffer();
}

bool YumiJointMap::toUrdf(const std::vector<double>& robot_deg, const std::vector<double>& external_deg,
                          Eigen::VectorXd& q_rad) {
  if (robot_deg.size() < 6 || external_deg.empty()) return false;
  q_rad.resize(7);
  int k = 0;
  for (int i = 0; i < 7; ++i) {
    const double deg = i == kUrdfIndexOfExternal ? external_deg[0] : robot_deg[k++];
    q_rad[i] = deg * kPi / 180.0;
  }
  return true;
}

void YumiJointMap::fromUrdf(const Eigen::VectorXd& q_rad, std::vector<double>& robot_deg,
                            std::vector<double>& external_deg) {
  robot_deg.clear();
  external_deg.assign(1, 0.0);
  for (int i = 0; i < 7 && i < q_rad.size(); ++i) {
    const double deg = q_rad[i] * 180.0 / kPi;
    if (i == kUrdfIndexOfExternal) {
      external_deg[0] = deg;
    } else {
      robot_deg.push_back(deg);
    }
  }
}

}  // namespace capstan::hardware
