#include "hsc/tests/support/process_sockets.hpp"

#include <arpa/inet.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace hsc::test {
namespace {

std::set<unsigned long> SocketInodes(pid_t pid) {
  namespace fs = std::filesystem;
  const fs::path dir = "/proc/" + std::to_string(pid) + "/fd";
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw std::runtime_error("cannot list '" + dir.string() + "': " + ec.message());
  std::set<unsigned long> inodes;
  for (const auto& entry : it) {
    const std::string target = fs::read_symlink(entry.path(), ec).string();
    if (ec) continue;  // the descriptor closed meanwhile
    if (target.rfind("socket:[", 0) == 0) {
      inodes.insert(std::stoul(target.substr(8, target.size() - 9)));
    }
  }
  return inodes;
}

// "0100007F:1F90" (IPv4, host byte order words) or 32 hex digits (IPv6) → text and port.
UdpSocket ParseLocal(const std::string& field, bool ipv6) {
  const auto colon = field.find(':');
  const std::string hex = field.substr(0, colon);
  UdpSocket s;
  s.ipv6 = ipv6;
  s.local_port = static_cast<std::uint16_t>(std::stoul(field.substr(colon + 1), nullptr, 16));
  char text[INET6_ADDRSTRLEN] = {};
  if (!ipv6) {
    in_addr addr{};
    addr.s_addr = static_cast<in_addr_t>(std::stoul(hex, nullptr, 16));
    inet_ntop(AF_INET, &addr, text, sizeof text);
  } else {
    in6_addr addr{};
    for (int word = 0; word < 4; ++word) {
      const auto value =
          static_cast<std::uint32_t>(std::stoul(hex.substr(word * 8, 8), nullptr, 16));
      std::memcpy(&addr.s6_addr[word * 4], &value, 4);
    }
    inet_ntop(AF_INET6, &addr, text, sizeof text);
  }
  s.local_address = text;
  return s;
}

}  // namespace

std::vector<UdpSocket> UdpSocketsOfProcess(pid_t pid) {
  const std::set<unsigned long> inodes = SocketInodes(pid);
  std::vector<UdpSocket> sockets;
  for (const bool ipv6 : {false, true}) {
    const std::string table = "/proc/" + std::to_string(pid) + "/net/" + (ipv6 ? "udp6" : "udp");
    std::ifstream in(table);
    if (!in) {
      if (ipv6) continue;  // a kernel without IPv6
      throw std::runtime_error("cannot read '" + table + "'");
    }
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout;
      unsigned long inode = 0;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
          timeout >> inode;
      if (fields && inodes.count(inode) != 0) sockets.push_back(ParseLocal(local, ipv6));
    }
  }
  return sockets;
}

}  // namespace hsc::test
