#pragma once
// Loopback fakes of the real cell's devices, for the hardware backend's
// tests: an ABB controller speaking EGM (through libprotobuf and the
// schema in egm_fake.proto) and an ATI Net F/T box speaking RDT (its own
// big-endian packing). Neither uses Capstan's client code.

#include "egm_fake.pb.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace capstan::testing {

using Clock = std::chrono::steady_clock;

/// The wide watchdog of every test that is not about the watchdog: 250 EGM
/// cycles (1 s at 250 Hz) and 1 s of Net F/T. A virtual machine can stall a
/// fake's thread (20 ms seen in CI, then 84 ms under a loaded CI, which
/// latched a 40-ms watchdog and failed the 10-s loopback); the bounds
/// themselves are the loopback tests' business.
inline constexpr int kWideEgmMissedCycles = 250;
inline constexpr double kWideFtTimeout_s = 1.0;

/// A raw non-blocking UDP socket bound to addr:port (port 0: ephemeral).
class RawUdp {
 public:
  RawUdp(const char* addr, std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(port);
    inet_pton(AF_INET, addr, &sa.sin_addr);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) == 0;
  }
  ~RawUdp() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawUdp(const RawUdp&) = delete;
  RawUdp& operator=(const RawUdp&) = delete;
  bool ok() const { return ok_; }
  std::uint16_t port() const {
    sockaddr_in sa{};
    socklen_t len = sizeof(sa);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len);
    return ntohs(sa.sin_port);
  }
  void sendTo(const char* addr, std::uint16_t port, const void* data, std::size_t n) const {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(port);
    inet_pton(AF_INET, addr, &sa.sin_addr);
    ::sendto(fd_, data, n, 0, reinterpret_cast<sockaddr*>(&sa), sizeof(sa));
  }
  /// One datagram, waiting up to timeout_ms; empty when none.
  std::vector<std::uint8_t> receive(int timeout_ms, sockaddr_in* from = nullptr) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return {};
    std::vector<std::uint8_t> buf(2048);
    sockaddr_in sa{};
    socklen_t len = sizeof(sa);
    const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&sa), &len);
    if (n <= 0) return {};
    buf.resize(static_cast<std::size_t>(n));
    if (from) *from = sa;
    return buf;
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

/// An ABB robot controller's EGM side for one arm: sends EgmRobot at
/// rate_hz to the client's port, with the feedback joints following the
/// last joint reference it got back (ideal tracking).
class FakeEgmController {
 public:
  FakeEgmController(const char* bind_addr, std::uint16_t client_port, double rate_hz = 250.0)
      : socket_(bind_addr, 0), client_port_(client_port), rate_hz_(rate_hz) {
    robot_deg_.fill(0.0);
  }
  ~FakeEgmController() { stopSending(); }

  void setJointsDeg(const std::array<double, 6>& robot, double external) {
    std::lock_guard<std::mutex> lock(m_);
    robot_deg_ = robot;
    external_deg_ = external;
  }
  void start() {
    running_ = true;
    thread_ = std::thread([this] { run(); });
  }
  void stopSending() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  /// Skips `n` sequence numbers at the next message.
  void skipSequence(std::uint32_t n) { skip_ += n; }
  /// Sends the previous sequence number again once (out of order).
  void repeatSequence() { repeat_ = true; }
  void setMotorsOff(bool off) { motors_off_ = off; }
  /// false: EGM position streaming (the joints move only when set here; the
  /// references are received and counted, not followed).
  void setFollowReferences(bool on) { follow_ = on; }
  /// Sends raw bytes from this controller's address (garbage tests).
  void sendRaw(const std::vector<std::uint8_t>& bytes) { socket_.sendTo("127.0.0.1", client_port_, bytes.data(), bytes.size()); }
  /// An encoded EgmRobot with these joints, for foreign senders.
  static std::string encodeRobot(std::uint32_t seq, const std::array<double, 6>& robot, double external,
                                 bool motors_off = false) {
    abb::egm::EgmRobot msg;
    msg.mutable_header()->set_seqno(seq);
    msg.mutable_header()->set_tm(seq * 4);
    msg.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
    auto* fb = msg.mutable_feedback();
    for (double d : robot) fb->mutable_joints()->add_joints(d);
    fb->mutable_externaljoints()->add_joints(external);
    auto* pose = fb->mutable_cartesian();
    pose->mutable_pos()->set_x(300.0);
    pose->mutable_pos()->set_y(-100.0);
    pose->mutable_pos()->set_z(200.0);
    pose->mutable_orient()->set_u0(1.0);
    pose->mutable_orient()->set_u1(0.0);
    pose->mutable_orient()->set_u2(0.0);
    pose->mutable_orient()->set_u3(0.0);
    fb->mutable_time()->set_sec(1700000000);
    fb->mutable_time()->set_usec(seq);
    msg.mutable_motorstate()->set_state(motors_off ? abb::egm::EgmMotorState::MOTORS_OFF
                                                   : abb::egm::EgmMotorState::MOTORS_ON);
    msg.mutable_mcistate()->set_state(abb::egm::EgmMCIState::MCI_RUNNING);
    msg.set_mciconvergencemet(true);
    msg.mutable_rapidexecstate()->set_state(abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING);
    msg.set_utilizationrate(12.5);
    return msg.SerializeAsString();
  }

  std::uint64_t sent() const { return sent_; }
  std::uint64_t replies() const { return replies_; }
  std::uint64_t badReplies() const { return bad_replies_; }
  Clock::time_point lastSend() const {
    std::lock_guard<std::mutex> lock(m_);
    return last_send_;
  }
  /// The last reference received: 6 robot joints + external [deg], and the speed refs.
  std::array<double, 7> lastReferenceDeg() const {
    std::lock_guard<std::mutex> lock(m_);
    return last_ref_;
  }
  std::array<double, 7> lastSpeedDegS() const {
    std::lock_guard<std::mutex> lock(m_);
    return last_speed_;
  }
  std::array<double, 7> jointsDeg() const {
    std::lock_guard<std::mutex> lock(m_);
    std::array<double, 7> j{};
    for (int i = 0; i < 6; ++i) j[i] = robot_deg_[i];
    j[6] = external_deg_;
    return j;
  }

 private:
  void run() {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_));
    auto next = Clock::now();
    while (running_) {
      std::string bytes;
      {
        std::lock_guard<std::mutex> lock(m_);
        seq_ += 1 + skip_.exchange(0);
        const std::uint32_t s = repeat_.exchange(false) ? seq_ - 2 : seq_;
        bytes = encodeRobot(s, robot_deg_, external_deg_, motors_off_);
      }
      socket_.sendTo("127.0.0.1", client_port_, bytes.data(), bytes.size());
      {
        std::lock_guard<std::mutex> lock(m_);
        last_send_ = Clock::now();
      }
      ++sent_;
      next += period;
      // Collect replies until the next cycle.
      while (running_) {
        const auto now = Clock::now();
        if (now >= next) break;
        const int wait_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count());
        const auto reply = socket_.receive(std::max(wait_ms, 0));
        if (reply.empty()) continue;
        abb::egm::EgmSensor in;
        if (!in.ParseFromArray(reply.data(), static_cast<int>(reply.size())) || in.planned().joints().joints_size() != 6 ||
            in.planned().externaljoints().joints_size() < 1) {
          ++bad_replies_;
          continue;
        }
        ++replies_;
        std::lock_guard<std::mutex> lock(m_);
        if (!follow_) continue;
        for (int i = 0; i < 6; ++i) {
          robot_deg_[i] = in.planned().joints().joints(i);
          last_ref_[i] = robot_deg_[i];
          last_speed_[i] = in.speedref().joints().joints_size() == 6 ? in.speedref().joints().joints(i) : 0.0;
        }
        external_deg_ = in.planned().externaljoints().joints(0);
        last_ref_[6] = external_deg_;
        last_speed_[6] = in.speedref().externaljoints().joints_size() > 0 ? in.speedref().externaljoints().joints(0) : 0.0;
      }
    }
  }

  RawUdp socket_;
  std::uint16_t client_port_;
  double rate_hz_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint32_t> skip_{0};
  std::atomic<bool> repeat_{false};
  std::atomic<bool> motors_off_{false};
  std::atomic<bool> follow_{true};
  std::atomic<std::uint64_t> sent_{0}, replies_{0}, bad_replies_{0};
  mutable std::mutex m_;
  std::uint32_t seq_ = 0;
  std::array<double, 6> robot_deg_{};
  double external_deg_ = 0.0;
  std::array<double, 7> last_ref_{};
  std::array<double, 7> last_speed_{};
  Clock::time_point last_send_{};
};

/// An ATI Net F/T box: answers RDT requests on its port, streams records
/// at rate_hz after "start", zeroes its reading on "set software bias".
class FakeNetFtBox {
 public:
  FakeNetFtBox(const char* bind_addr, double counts_per_force, double counts_per_torque, double rate_hz = 1000.0)
      : socket_(bind_addr, 0), cpf_(counts_per_force), cpt_(counts_per_torque), rate_hz_(rate_hz) {}
  ~FakeNetFtBox() { shutdown(); }

  std::uint16_t port() const { return socket_.port(); }
  void setWrench(const std::array<double, 6>& w) {
    std::lock_guard<std::mutex> lock(m_);
    wrench_ = w;
  }
  void start() {
    running_ = true;
    thread_ = std::thread([this] { run(); });
  }
  void shutdown() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  /// Stops streaming on its own (a cable pulled out).
  void pause(bool p) { paused_ = p; }
  void skipSequence(std::uint32_t n) { skip_ += n; }
  /// Fx = 0.001 N x rdt_sequence on every record (time-alignment tests).
  void setRamp(bool on) { ramp_ = on; }
  void setStatus(std::uint32_t s) { status_ = s; }
  /// Sends raw bytes to the client from the box's own address and port.
  void sendRaw(const std::vector<std::uint8_t>& bytes, std::uint16_t client_port) {
    socket_.sendTo("127.0.0.1", client_port, bytes.data(), bytes.size());
  }
  std::uint64_t requests() const { return requests_; }
  std::uint64_t biasRequests() const { return bias_requests_; }
  bool streaming() const { return streaming_; }
  Clock::time_point lastSend() const {
    std::lock_guard<std::mutex> lock(m_);
    return last_send_;
  }

  /// The 36-byte record, packed big-endian by hand.
  static std::vector<std::uint8_t> record(std::uint32_t rdt_seq, std::uint32_t ft_seq, std::uint32_t status,
                                          const std::array<std::int32_t, 6>& counts) {
    std::vector<std::uint8_t> b;
    auto put = [&b](std::uint32_t v) {
      b.push_back(static_cast<std::uint8_t>((v >> 24) & 0xFF));
      b.push_back(static_cast<std::uint8_t>((v >> 16) & 0xFF));
      b.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
      b.push_back(static_cast<std::uint8_t>(v & 0xFF));
    };
    put(rdt_seq);
    put(ft_seq);
    put(status);
    for (std::int32_t c : counts) put(static_cast<std::uint32_t>(c));
    return b;
  }

 private:
  void run() {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_));
    auto next = Clock::now();
    sockaddr_in client{};
    std::array<double, 6> bias{};
    while (running_) {
      sockaddr_in from{};
      const auto req = socket_.receive(0, &from);
      if (req.size() == 8 && req[0] == 0x12 && req[1] == 0x34) {
        ++requests_;
        const int cmd = (req[2] << 8) | req[3];
        if (cmd == 0x0002) {
          client = from;
          streaming_ = true;
        } else if (cmd == 0x0000) {
          streaming_ = false;
        } else if (cmd == 0x0042) {
          ++bias_requests_;
          std::lock_guard<std::mutex> lock(m_);
          bias = wrench_;
        }
      }
      if (streaming_ && !paused_ && Clock::now() >= next) {
        std::array<std::int32_t, 6> counts{};
        {
          std::lock_guard<std::mutex> lock(m_);
          for (int i = 0; i < 6; ++i) {
            const double scale = i < 3 ? cpf_ : cpt_;
            counts[i] = static_cast<std::int32_t>(std::lround((wrench_[i] - bias[i]) * scale));
          }
        }
        rdt_seq_ += 1 + skip_.exchange(0);
        if (ramp_) counts[0] = static_cast<std::int32_t>(rdt_seq_ * 0.001 * cpf_);
        const auto rec = record(rdt_seq_, rdt_seq_ * 7, status_, counts);
        char addr[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &client.sin_addr, addr, sizeof(addr));
        socket_.sendTo(addr, ntohs(client.sin_port), rec.data(), rec.size());
        std::lock_guard<std::mutex> lock(m_);
        last_send_ = Clock::now();
      }
      if (Clock::now() >= next) next += period;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  RawUdp socket_;
  double cpf_, cpt_, rate_hz_;
  std::thread thread_;
  std::atomic<bool> running_{false}, streaming_{false}, paused_{false}, ramp_{false};
  std::atomic<std::uint32_t> skip_{0}, status_{0};
  std::atomic<std::uint64_t> requests_{0}, bias_requests_{0};
  std::uint32_t rdt_seq_ = 0;
  mutable std::mutex m_;
  std::array<double, 6> wrench_{};
  Clock::time_point last_send_{};
};

}  // namespace capstan::testing
