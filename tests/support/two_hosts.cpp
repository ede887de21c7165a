#include "hsc/tests/support/two_hosts.hpp"

#include <filesystem>

#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::test {
namespace {

using std::chrono::milliseconds;

std::vector<std::string> In(const std::string& ns, const std::vector<std::string>& argv) {
  std::vector<std::string> wrapped = {TwoHosts::IpProgram(), "netns", "exec", ns};
  wrapped.insert(wrapped.end(), argv.begin(), argv.end());
  return wrapped;
}

}  // namespace

bool RunToEnd(const std::vector<std::string>& argv, std::string* output) {
  auto child = ChildProcess::Start(argv);
  auto status = child->WaitForExit(milliseconds(20000));
  if (!status) status = child->Stop();
  if (output != nullptr) *output = child->Output();
  return status->Succeeded();
}

const std::string& TwoHosts::IpProgram() {
  static const std::string ip = "/usr/sbin/ip";
  return ip;
}

TwoHosts::TwoHosts(int x)
    : robot_ns_("hsc-site-r" + std::to_string(x)),
      station_ns_("hsc-site-s" + std::to_string(x)),
      robot_if_("hscr" + std::to_string(x)),
      station_if_("hscs" + std::to_string(x)),
      robot_address_("10.213." + std::to_string(x) + ".1"),
      station_address_("10.213." + std::to_string(x) + ".2") {
  if (x < 0 || x > 255) {
    error_ = "TwoHosts(" + std::to_string(x) + "): expected 0..255 (the subnet 10.213.X.0/30)";
    return;
  }
  if (!std::filesystem::exists(IpProgram())) {
    error_ = IpProgram() + " is missing (package iproute2)";
    return;
  }
  Remove();
  const std::string& r = robot_ns_;
  const std::string& s = station_ns_;
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"netns", "add", r},
           {"netns", "add", s},
           {"link", "add", robot_if_, "netns", r, "type", "veth", "peer", "name", station_if_,
            "netns", s},
           {"-n", r, "addr", "add", robot_address_ + "/30", "dev", robot_if_},
           {"-n", s, "addr", "add", station_address_ + "/30", "dev", station_if_},
           {"-n", r, "link", "set", "lo", "up"},
           {"-n", s, "link", "set", "lo", "up"},
           {"-n", r, "link", "set", robot_if_, "up"},
           {"-n", s, "link", "set", station_if_, "up"}}) {
    std::vector<std::string> argv = {IpProgram()};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string output;
    if (!RunToEnd(argv, &output)) {
      error_ = "ip " + args[0] + " " + args[1] + ": " + output;
      return;
    }
  }
  // The kernel marks a link running a moment after it is up (its link watch, up to a second).
  if (!WaitUntil([&] { return Running(r, robot_if_) && Running(s, station_if_); },
                 milliseconds(5000), milliseconds(20))) {
    error_ = "the veth pair " + robot_if_ + "/" + station_if_ + " was not running within 5 s";
    return;
  }
  ok_ = true;
}

TwoHosts::~TwoHosts() {
  Remove();
}

std::vector<std::string> TwoHosts::OnRobot(const std::vector<std::string>& argv) const {
  return In(robot_ns_, argv);
}

std::vector<std::string> TwoHosts::OnStation(const std::vector<std::string>& argv) const {
  return In(station_ns_, argv);
}

bool TwoHosts::SetLink(bool up) const {
  return RunToEnd({IpProgram(), "-n", robot_ns_, "link", "set", robot_if_, up ? "up" : "down"});
}

bool TwoHosts::Running(const std::string& ns, const std::string& interface) {
  std::string output;
  if (!RunToEnd({IpProgram(), "-n", ns, "-o", "link", "show", "dev", interface}, &output)) {
    return false;
  }
  return output.find(" state UP ") != std::string::npos;
}

void TwoHosts::Remove() const {
  for (const std::string& ns : {robot_ns_, station_ns_}) {
    if (std::filesystem::exists("/run/netns/" + ns)) RunToEnd({IpProgram(), "netns", "del", ns});
  }
}

}  // namespace hsc::test
