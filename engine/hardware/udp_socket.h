#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>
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

}  // namespace capstan::hardware
