#include "hsc/tests/support/process_sockets.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>

namespace hsc::test {
namespace {

// A UDP socket bound to `address` on a kernel-chosen port; returns the port.
struct BoundSocket {
  explicit BoundSocket(const char* address) {
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    inet_pton(AF_INET, address, &addr.sin_addr);
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("bind failed");
    }
    socklen_t len = sizeof addr;
    getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  }
  ~BoundSocket() { close(fd); }
  int fd = -1;
  std::uint16_t port = 0;
};

bool Has(const std::vector<UdpSocket>& sockets, const std::string& address, std::uint16_t port) {
  for (const auto& s : sockets) {
    if (s.local_address == address && s.local_port == port) return true;
  }
  return false;
}

TEST(UdpSocketsOfProcess, FindsALoopbackSocketOfThisProcess) {
  const BoundSocket loopback("127.0.0.1");
  EXPECT_TRUE(Has(UdpSocketsOfProcess(getpid()), "127.0.0.1", loopback.port));
}

TEST(UdpSocketsOfProcess, ReportsAWildcardBindAsSuch) {
  const BoundSocket any("0.0.0.0");
  EXPECT_TRUE(Has(UdpSocketsOfProcess(getpid()), "0.0.0.0", any.port));
}

TEST(UdpSocketsOfProcess, ForgetsAClosedSocket) {
  std::uint16_t port = 0;
  {
    const BoundSocket loopback("127.0.0.1");
    port = loopback.port;
  }
  EXPECT_FALSE(Has(UdpSocketsOfProcess(getpid()), "127.0.0.1", port));
}

TEST(UdpSocketsOfProcess, UnknownProcessIsAnError) {
  EXPECT_THROW(UdpSocketsOfProcess(-1), std::runtime_error);
}

}  // namespace
}  // namespace hsc::test
