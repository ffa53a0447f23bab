#pragma once

#include <netinet/in.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace capstan::hardware {

/// An IPv4 address and port.
struct Endpoint {
  std::uint32_t address_be = 0;  ///< network byte order.
  std::uint16_t port = 0;        ///< host byte order.
  /// Parses dotted-quad "a.b.c.d"; false when it is not one.
  static bool parse(const std::string& text, std::uint16_t port, Endpoint& out);
  std::string toString() const;          ///< "a.b.c.d:port"
  std::string addressString() const;     ///< "a.b.c.d"
  bool sameAddress(const Endpoint& o) const { return address_be == o.address_be; }
};

/// A bound, non-blocking POSIX UDP socket (RAII). Nothing here throws:
/// open() reports why it failed.
class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  UdpSocket(UdpSocket&& o) noexcept;
  UdpSocket& operator=(UdpSocket&& o) noexcept;

  /// Binds to local (port 0 = an ephemeral port). False with `error` set.
  bool open(const Endpoint& local, std::string& error);
  bool isOpen() const { return fd_ >= 0; }
  void close();
  /// The bound port (after open()).
  std::uint16_t localPort() const;
  /// Waits up to timeout_ms for one datagram; false on timeout or error.
  /// The datagram is truncated to max_size (the length returned tells).
  bool receive(std::vector<std::uint8_t>& buf, Endpoint& from, int timeout_ms, std::size_t max_size = 2048);
  bool sendTo(const Endpoint& to, const std::uint8_t* data, std::size_t size);

 private:
  int fd_ = -1;
};

/// A UDP socket with a receiving thread of its own that hands every
/// datagram to a handler (the EGM and the Net F/T clients).
class UdpReceiver {
 public:
  using Handler = std::function<void(const std::vector<std::uint8_t>& datagram, const Endpoint& from)>;
  UdpReceiver() = default;
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  ~UdpReceiver() { stop(); }
  /// Binds `local` and starts the thread; true when already running. On
  /// failure, error is "name: why".
  bool start(const Endpoint& local, const std::string& name, Handler handler, std::string& error);
  /// Joins the thread and closes the socket; false when it was not running.
  bool stop();
  bool running() const { return running_; }
  bool sendTo(const Endpoint& to, const std::uint8_t* data, std::size_t size) { return socket_.sendTo(to, data, size); }
  std::uint16_t localPort() const { return socket_.localPort(); }

 private:
  UdpSocket socket_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace capstan::hardware
