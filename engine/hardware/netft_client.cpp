#include "engine/hardware/netft_client.h"

#include "engine/hardware/rdt_protocol.h"

namespace capstan::hardware {

NetFtClient::NetFtClient(NetFtConfig config) : config_(std::move(config)) { stats_.name = config_.name; }

NetFtClient::~NetFtClient() { stop(); }

bool NetFtClient::sendCommand(std::uint16_t command, std::uint32_t count) {
  const auto req = encodeRdtRequest(RdtRequest{rdt::kHeader, command, count});
  return receiver_.sendTo(config_.sensor, req.data(), req.size());
}

bool NetFtClient::start(std::string& error) {
  if (receiver_.running()) return true;
  if (!receiver_.start(config_.local, config_.name,
                       [this](const std::vector<std::uint8_t>& buf, const Endpoint& from) { onDatagram(buf, from); },
                       error)) {
    return false;
  }
  if (!sendCommand(rdt::kStartRealtime, 0)) {
    error = config_.name + ": cannot send the start request to " + config_.sensor.toString();
    stop();
    return false;
  }
  return true;
}

void NetFtClient::stop() {
  if (!receiver_.running()) return;
  sendCommand(rdt::kStopStreaming, 0);
  receiver_.stop();
}

bool NetFtClient::bias() { return receiver_.running() && sendCommand(rdt::kSetSoftwareBias, 0); }

void NetFtClient::onDatagram(const std::vector<std::uint8_t>& buf, const Endpoint& from) {
  const auto now = SteadyClock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!from.sameAddress(config_.sensor) || from.port != config_.sensor.port) {
    ++stats_.foreign;
    return;
  }
  const std::size_t n = rdtRecordCount(buf.size());
  if (n == 0) {
    ++stats_.malformed;
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const RdtRecord r = decodeRdtRecord(buf.data() + i * rdt::kRecordSize);
    if (!sequence_.accept(r.rdt_sequence, stats_, now)) continue;
    ++stats_.received;
    rate_.tick(now);
    if (r.status != 0) {
      ++stats_.status_errors;
      status_ = r.status;
    }
    Eigen::Matrix<double, 6, 1> w;
    for (int k = 0; k < 3; ++k) w[k] = r.counts[k] / config_.counts_per_force;
    for (int k = 3; k < 6; ++k) w[k] = r.counts[k] / config_.counts_per_torque;
    latest_.force_N = w.head<3>();
    latest_.torque_Nm = w.tail<3>();
    sum_ += w;
    ++pending_;
    have_any_ = true;
    latest_seq_ = r.rdt_sequence;
    last_rx_ = now;
  }
}

FtSample NetFtClient::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  FtSample s;
  s.valid = have_any_;
  s.records = pending_;
  s.rdt_sequence = latest_seq_;
  s.status = status_;
  s.received = last_rx_;
  if (config_.alignment == FtAlignment::kMeanSinceLastTick && pending_ > 0) {
    const Eigen::Matrix<double, 6, 1> mean = sum_ / pending_;
    s.wrench.force_N = mean.head<3>();
    s.wrench.torque_Nm = mean.tail<3>();
  } else {
    s.wrench = latest_;
  }
  sum_.setZero();
  pending_ = 0;
  status_ = 0;
  return s;
}

StreamStats NetFtClient::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  StreamStats s = stats_;
  s.rate_hz = rate_.rate();
  s.age_s = have_any_ ? std::chrono::duration<double>(SteadyClock::now() - last_rx_).count() : -1.0;
  return s;
}

}  // namespace capstan::hardware
