#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hsc::test {

/// A UDP socket a process has open, as the kernel reports it.
struct UdpSocket {
  std::string local_address;  ///< dotted IPv4 ("127.0.0.1", "0.0.0.0", "239.255.0.1") or IPv6
  std::uint16_t local_port = 0;
  bool ipv6 = false;
};

/// The UDP sockets (IPv4 and IPv6) that process `pid` holds, read from /proc: the sockets in
/// /proc/<pid>/fd matched by inode against /proc/<pid>/net/udp and udp6. It is how tests check
/// that a DDS participant listens on loopback only (a multicast or 0.0.0.0 bind shows here).
/// @throws std::runtime_error if /proc cannot be read for that process.
std::vector<UdpSocket> UdpSocketsOfProcess(pid_t pid);

}  // namespace hsc::test
