#include "robots/drivers/udp_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace gnm {
namespace {

constexpr std::size_t kMaxDatagram = 2048;  // the Tello's answers and state strings are short

sockaddr_in addressOf(const std::string& host, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    throw std::runtime_error("'" + host + "' is not an IPv4 address");
  return a;
}

}  // namespace

bool UdpSocket::isIpv4(const std::string& host) {
  in_addr a{};
  return ::inet_pton(AF_INET, host.c_str(), &a) == 1;
}

UdpSocket::UdpSocket(const std::string& host, std::uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  // No SO_REUSEADDR: on Linux it lets two UDP sockets share a port (bind to port 0 may even hand
  // out one in use), and the datagrams then go to only one of them. A second program listening
  // on the Tello's state port must be a clear error, not a robot that silently stops hearing it.
  const sockaddr_in a = addressOf(host, port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error("cannot listen on UDP " + host + ":" + std::to_string(port) + ": " +
                             std::strerror(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  local_port_ = ntohs(bound.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::sendTo(const std::string& host, std::uint16_t port, const std::string& text) {
  const sockaddr_in a = addressOf(host, port);
  if (::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a) <
      0)
    throw std::runtime_error("cannot send to UDP " + host + ":" + std::to_string(port) + ": " +
                             std::strerror(errno));
}

std::optional<UdpSocket::Datagram> UdpSocket::receive(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(timeout_s * 1000 + 0.5);
  int r;
  do {
    r = ::poll(&p, 1, ms);
  } while (r < 0 && errno == EINTR);
  if (r <= 0) return std::nullopt;
  char buf[kMaxDatagram];
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return std::nullopt;
  Datagram d;
  d.text.assign(buf, static_cast<std::size_t>(n));
  char host[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &from.sin_addr, host, sizeof host);
  d.host = host;
  d.port = ntohs(from.sin_port);
  return d;
}

}  // namespace gnm
