#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace gnm {

// A UDP socket for text datagrams (the Tello's SDK), IPv4.
class UdpSocket {
 public:
  struct Datagram {
    std::string text;
    std::string host;
    std::uint16_t port = 0;
  };

  // Binds to `host`:`port` (port 0: any free port). std::runtime_error naming the address when
  // it cannot (the port is taken).
  UdpSocket(const std::string& host, std::uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  static bool isIpv4(const std::string& host);

  void sendTo(const std::string& host, std::uint16_t port, const std::string& text);
  // The next datagram within timeout_s seconds, or nullopt.
  std::optional<Datagram> receive(double timeout_s);
  std::uint16_t localPort() const { return local_port_; }

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
};

}  // namespace gnm
