#pragma once

// Two hosts on one machine for the site tests (README.md, "Deploying at a site"): two network
// namespaces joined by a veth pair in a private test subnet, nothing else reachable. Needs root.

#include <chrono>
#include <string>
#include <vector>

namespace hsc::test {

/// Runs `argv` to its end (at most 20 s); whether it succeeded, its output in `output`.
bool RunToEnd(const std::vector<std::string>& argv, std::string* output = nullptr);

/// The robot's and the station's network namespaces (`hsc-site-rX`, `hsc-site-sX`) and the veth
/// pair between them (`hscrX` 10.213.X.1/30, `hscsX` 10.213.X.2/30), X in 0..255 (the tests
/// use their leased DDS domain, so parallel tests never share one). Removed on destruction
/// (deleting a namespace deletes its end of the link, and with it the other end), and first
/// what a killed earlier run with the same X left.
class TwoHosts {
 public:
  /// Makes both namespaces and the link and waits until both ends are running (IFF_RUNNING, up
  /// to 5 s): a Fast DDS participant made before drops its address from its interface
  /// whitelist ("All whitelist interfaces were filtered out") and reaches nothing.
  explicit TwoHosts(int x);
  ~TwoHosts();
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  /// Whether everything was made; error() says what failed otherwise.
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  const std::string& robot_ns() const { return robot_ns_; }
  const std::string& station_ns() const { return station_ns_; }
  const std::string& robot_if() const { return robot_if_; }
  const std::string& station_if() const { return station_if_; }
  const std::string& robot_address() const { return robot_address_; }
  const std::string& station_address() const { return station_address_; }

  /// `argv` run in the robot's / the station's namespace (`ip netns exec`).
  std::vector<std::string> OnRobot(const std::vector<std::string>& argv) const;
  std::vector<std::string> OnStation(const std::vector<std::string>& argv) const;

  /// Cuts the link (the robot's end down) or brings it back.
  bool SetLink(bool up) const;

  /// Whether `interface` in namespace `ns` is running (`ip` reports its state UP).
  static bool Running(const std::string& ns, const std::string& interface);

  /// The `ip` program (iproute2).
  static const std::string& IpProgram();

 private:
  void Remove() const;

  std::string robot_ns_, station_ns_, robot_if_, station_if_, robot_address_, station_address_;
  bool ok_ = false;
  std::string error_;
};

}  // namespace hsc::test
