#pragma once

#include "engine/backend/backend.h"
#include "engine/hardware/stream_stats.h"
#include "engine/hardware/udp_socket.h"

#include <mutex>
#include <string>

namespace capstan::hardware {

/// How a 250 Hz tick takes a sensor streaming at up to 7 kHz.
enum class FtAlignment { kLatest, kMeanSinceLastTick };

struct NetFtConfig {
  std::string name = "ft";               ///< for messages: "ft right".
  Endpoint sensor;                       ///< the box's address and RDT port (49152).
  Endpoint local;                        ///< where we bind (port 0: ephemeral).
  double counts_per_force = 1e6;         ///< from the box's configuration page [counts/N].
  double counts_per_torque = 1e6;        ///< [counts/(N m)].
  FtAlignment alignment = FtAlignment::kMeanSinceLastTick;
};

/// One sample as the engine tick takes it.
struct FtSample {
  bool valid = false;                    ///< at least one record received.
  engine::Wrench wrench;                 ///< [N, N m] in {S}.
  int records = 0;                       ///< records since the previous take.
  std::uint32_t rdt_sequence = 0;
  std::uint32_t status = 0;              ///< last non-zero status word seen since the previous take.
  SteadyClock::time_point received{};    ///< arrival of the latest record.
};

/// A Net F/T RDT client: asks the box to stream, receives the 36-byte
/// records on its own thread (dropping malformed, foreign and out-of-order
/// datagrams, counting gaps), scales counts to N and N m.
class NetFtClient {
 public:
  explicit NetFtClient(NetFtConfig config);
  ~NetFtClient();
  NetFtClient(const NetFtClient&) = delete;
  NetFtClient& operator=(const NetFtClient&) = delete;

  /// Binds, starts the receive thread and sends "start streaming". False with error.
  bool start(std::string& error);
  /// Sends "stop streaming" and joins the thread.
  void stop();
  /// Sends "set software bias" (the box zeroes its current reading).
  bool bias();
  /// The sample for this tick (latest, or the mean since the last take).
  FtSample take();
  StreamStats stats() const;
  const NetFtConfig& config() const { return config_; }
  std::uint16_t localPort() const { return receiver_.localPort(); }

 private:
  void onDatagram(const std::vector<std::uint8_t>& buf, const Endpoint& from);  // the receiver's thread
  bool sendCommand(std::uint16_t command, std::uint32_t count);

  NetFtConfig config_;
  mutable std::mutex mutex_;
  StreamStats stats_;
  SequenceTracker sequence_;
  RateMeter rate_;
  engine::Wrench latest_;
  Eigen::Matrix<double, 6, 1> sum_ = Eigen::Matrix<double, 6, 1>::Zero();
  int pending_ = 0;
  bool have_any_ = false;
  std::uint32_t latest_seq_ = 0;
  std::uint32_t status_ = 0;
  SteadyClock::time_point last_rx_{};
  UdpReceiver receiver_;  // last: its thread is joined before the state above goes
};

}  // namespace capstan::hardware
