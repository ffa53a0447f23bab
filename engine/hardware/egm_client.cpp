#include "engine/hardware/egm_client.h"

#include <cmath>

namespace capstan::hardware {
namespace {

bool allFinite(const std::vector<double>& v) {
  for (double d : v) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}
}  // namespace

EgmClient::EgmClient(EgmConfig config) : config_(std::move(config)) { stats_.name = config_.name; }

EgmClient::~EgmClient() { stop(); }

bool EgmClient::start(std::string& error) {
  return receiver_.start(config_.local, config_.name,
                         [this](const std::vector<std::uint8_t>& buf, const Endpoint& from) { onDatagram(buf, from); }, error);
}

void EgmClient::stop() {
  if (receiver_.stop()) cv_.notify_all();
}

void EgmClient::onDatagram(const std::vector<std::uint8_t>& buf, const Endpoint& from) {
  const auto now = SteadyClock::now();
  EgmRobotMessage msg;
  std::string error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!from.sameAddress(config_.controller)) {
      ++stats_.foreign;
      return;
    }
    Eigen::VectorXd q;
    if (!decodeEgmRobot(buf.data(), buf.size(), msg, error) || !msg.has_header ||
        !YumiJointMap::toUrdf(msg.feedback_joints_deg, msg.feedback_external_deg, q) ||
        !allFinite(msg.feedback_joints_deg) || !allFinite(msg.feedback_external_deg)) {
      ++stats_.malformed;  // incomplete counts as malformed: a YuMi arm always sends 6 + 1 joints
      return;
    }
    if (!sequence_.accept(msg.seqno, stats_, now)) return;
    ++stats_.received;
    rate_.tick(now);
    state_.valid = true;
    ++state_.count;
    state_.seqno = msg.seqno;
    state_.tm_ms = msg.tm_ms;
    state_.q_rad = q;
    if (!YumiJointMap::toUrdf(msg.planned_joints_deg, msg.planned_external_deg, state_.q_planned_rad)) {
      state_.q_planned_rad.resize(0);
    }
    state_.motor = msg.motor_state;
    state_.mci = msg.mci_state;
    state_.rapid = msg.rapid_state;
    state_.received = now;
    reply_to_ = from;
    have_peer_ = true;
  }
  cv_.notify_all();
}

EgmState EgmClient::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

bool EgmClient::waitNewer(std::uint64_t after_count, SteadyClock::time_point deadline) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_until(lock, deadline, [&] { return state_.count > after_count || !receiver_.running(); }) &&
         state_.count > after_count;
}

bool EgmClient::sendJoints(const Eigen::VectorXd& q_ref_rad, const Eigen::VectorXd& qdot_ref_rad_s) {
  EgmSensorMessage m;
  Endpoint to;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_peer_) return false;
    to = reply_to_;
    m.seqno = ++out_seq_;
    m.tm_ms = state_.tm_ms;
  }
  YumiJointMap::fromUrdf(q_ref_rad, m.planned_joints_deg, m.planned_external_deg);
  YumiJointMap::fromUrdf(qdot_ref_rad_s, m.speed_joints_deg_s, m.speed_external_deg_s);
  const auto bytes = encodeEgmSensor(m);
  return receiver_.sendTo(to, bytes.data(), bytes.size());
}

StreamStats EgmClient::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  StreamStats s = stats_;
  s.rate_hz = rate_.rate();
  s.age_s = state_.valid ? std::chrono::duration<double>(SteadyClock::now() - state_.received).count() : -1.0;
  return s;
}

}  // namespace capstan::hardware
