#include "engine/hardware/udp_socket.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace capstan::hardware {

bool Endpoint::parse(const std::string& text, std::uint16_t port, Endpoint& out) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) return false;
  out.address_be = a.s_addr;
  out.port = port;
  return true;
}

std::string Endpoint::addressString() const {
  char buf[INET_ADDRSTRLEN] = {};
  in_addr a{};
  a.s_addr = address_be;
  inet_ntop(AF_INET, &a, buf, sizeof(buf));
  return buf;
}

std::string Endpoint::toString() const { return addressString() + ":" + std::to_string(port); }

UdpSocket::~UdpSocket() { close(); }

UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpSocket::open(const Endpoint& local, std::string& error) {
  close();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    error = std::string("socket(): ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = local.address_be;
  sa.sin_port = htons(local.port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) != 0) {
    error = "bind(" + local.toString() + "): " + std::strerror(errno);
    close();
    return false;
  }
  return true;
}

std::uint16_t UdpSocket::localPort() const {
  sockaddr_in sa{};
  socklen_t len = sizeof(sa);
  if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return 0;
  return ntohs(sa.sin_port);
}

bool UdpSocket::receive(std::vector<std::uint8_t>& buf, Endpoint& from, int timeout_ms, std::size_t max_size) {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0 || (p.revents & POLLIN) == 0) return false;
  buf.resize(max_size);
  sockaddr_in sa{};
  socklen_t len = sizeof(sa);
  const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&sa), &len);
  if (n < 0) {
    buf.clear();
    return false;
  }
  buf.resize(static_cast<std::size_t>(n));
  from.address_be = sa.sin_addr.s_addr;
  from.port = ntohs(sa.sin_port);
  return true;
}

bool UdpSocket::sendTo(const Endpoint& to, const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0) return false;
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = to.address_be;
  sa.sin_port = htons(to.port);
  return ::sendto(fd_, data, size, 0, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) == static_cast<ssize_t>(size);
}

bool UdpReceiver::start(const Endpoint& local, const std::string& name, Handler handler, std::string& error) {
  if (running_) return true;
  if (!socket_.open(local, error)) {
    error = name + ": " + error;
    return false;
  }
  running_ = true;
  thread_ = std::thread([this, handler = std::move(handler)] {
    std::vector<std::uint8_t> buf;
    Endpoint from;
    while (running_) {
      if (socket_.receive(buf, from, 5)) handler(buf, from);  // 5 ms: stop() is seen within it
    }
  });
  return true;
}

bool UdpReceiver::stop() {
  if (!running_.exchange(false)) return false;
  if (thread_.joinable()) thread_.join();
  socket_.close();
  return true;
}

}  // namespace capstan::hardware
