// Two hosts on a private link, DDS Security on (README.md, "Deploying at a site"): the robot PC
// and the operator station are two network namespaces joined by a veth pair in a private test
// subnet (10.213.X.0/30, X the test's leased DDS domain, so parallel tests never share one),
// with nothing else reachable. nact3d-device runs in one, hsc (and the intruders) in the other.
// Needs root (the namespaces); skipped otherwise. The namespaces and the link are removed by a
// guard, on failure too.

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sched.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hsc/app/site/site_credentials.hpp"
#include "hsc/device/dds/site_profile.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/two_hosts.hpp"

namespace hsc::app {
namespace {

namespace fs = std::filesystem;
using hsc::test::ChildProcess;
using hsc::test::RunToEnd;
using hsc::test::TwoHosts;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kHsc = HSC_BIN;
const std::string kDevice = HSC_DEVICE_BIN;
const std::string kProbe = HSC_DEVICE_APP_PROBE;
const std::string kStatusWatch = HSC_SITE_STATUS_WATCH;
const std::string kDemoProtocol = std::string(HSC_SOURCE_DIR) + "/assets/protocols/demo.json";
const std::string kParticipantModel = "synthetic:skill=0.5,seed=9";

// Every UDP payload seen on the station's end of the link, captured by a thread that enters the
// station's namespace (setns changes only the calling thread's) with an AF_PACKET socket.
class LinkCapture {
 public:
  LinkCapture(const std::string& ns, const std::string& interface) {
    std::atomic<int> state{0};
    thread_ = std::thread([this, ns, interface, &state] {
      const int ns_fd = ::open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
      const bool entered = ns_fd >= 0 && ::setns(ns_fd, CLONE_NEWNET) == 0;
      if (ns_fd >= 0) ::close(ns_fd);
      const int fd = entered ? ::socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_ALL)) : -1;
      sockaddr_ll where{};
      where.sll_family = AF_PACKET;
      where.sll_protocol = htons(ETH_P_ALL);
      where.sll_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
      if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
        if (fd >= 0) ::close(fd);
        state = -1;
        return;
      }
      state = 1;
      std::vector<unsigned char> frame(65536);
      while (!stop_) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        const ssize_t n = ::recv(fd, frame.data(), frame.size(), 0);
        if (n > 0) Keep(frame.data(), static_cast<std::size_t>(n));
      }
      ::close(fd);
    });
    while (state == 0) std::this_thread::sleep_for(milliseconds(1));
    ok_ = state == 1;
  }
  ~LinkCapture() {
    stop_ = true;
    thread_.join();
  }
  LinkCapture(const LinkCapture&) = delete;
  LinkCapture& operator=(const LinkCapture&) = delete;

  bool ok() const { return ok_; }
  std::vector<std::string> Payloads() const {
    const std::lock_guard lock(mutex_);
    return payloads_;
  }

 private:
  void Keep(const unsigned char* frame, std::size_t size) {
    if (size < sizeof(ether_header) + sizeof(iphdr) + sizeof(udphdr)) return;
    // Copied out: a captured frame's headers need not be aligned for their structs.
    ether_header ether{};
    std::memcpy(&ether, frame, sizeof ether);
    if (ntohs(ether.ether_type) != ETHERTYPE_IP) return;
    iphdr ip{};
    std::memcpy(&ip, frame + sizeof(ether_header), sizeof ip);
    if (ip.protocol != IPPROTO_UDP) return;
    const std::size_t udp_at = sizeof(ether_header) + ip.ihl * 4u;
    const std::size_t payload_at = udp_at + sizeof(udphdr);
    if (payload_at > size) return;
    const std::lock_guard lock(mutex_);
    payloads_.emplace_back(reinterpret_cast<const char*>(frame + payload_at), size - payload_at);
  }

  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool ok_ = false;
  mutable std::mutex mutex_;
  std::vector<std::string> payloads_;
};

// The RTPS submessage ids of the messages in `payloads` (RTPS 2.x: a 20-byte header, then
// submessages of id, flags, 16-bit length in the flags' endianness).
std::vector<int> SubmessageIds(const std::string& message) {
  std::vector<int> ids;
  if (message.size() < 20 || message.compare(0, 4, "RTPS") != 0) return ids;
  std::size_t at = 20;
  while (at + 4 <= message.size()) {
    const auto id = static_cast<unsigned char>(message[at]);
    const auto flags = static_cast<unsigned char>(message[at + 1]);
    const auto b0 = static_cast<unsigned char>(message[at + 2]);
    const auto b1 = static_cast<unsigned char>(message[at + 3]);
    const std::size_t length = (flags & 1) != 0 ? b0 | (b1 << 8) : (b0 << 8) | b1;
    ids.push_back(id);
    if (length == 0) break;  // the last submessage may extend to the end
    at += 4 + length;
  }
  return ids;
}

constexpr int kSecureRtpsPrefix = 0x33;  // SRTPS_PREFIX: a whole RTPS message encrypted

std::string Bytes(double value) {
  return std::string(reinterpret_cast<const char*>(&value), sizeof value);
}

// A one-set session of two 2-s trials (the demo protocol, shortened).
std::string ShortProtocol(const fs::path& dir) {
  std::ifstream in(kDemoProtocol);
  nlohmann::json protocol = nlohmann::json::parse(in);
  protocol["sessions"][0]["sets"] = nlohmann::json::array({{{"id", "set1"}, {"trials", 2}}});
  protocol["timing"] = {{"trial_duration_s", 2.0},
                        {"countdown_s", 1.0},
                        {"rest_between_trials_s", 1.0},
                        {"rest_between_sets_s", 1.0}};
  for (auto& rule : protocol["assistance"]) rule["set"] = "set1";
  const fs::path path = dir / "short.json";
  std::ofstream(path) << protocol.dump(1);
  return path.string();
}

struct TrialRow {
  int trial = 0;
  int attempt = 0;
  std::string status;
  std::string reason;
};

std::vector<TrialRow> ReadTrials(const std::string& db_path) {
  std::vector<TrialRow> rows;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db,
                       "SELECT trial_number, attempt, status, IFNULL(status_reason, '') FROM "
                       "trials ORDER BY trial_id",
                       -1, &stmt, nullptr);
    while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
      rows.push_back({sqlite3_column_int(stmt, 0), sqlite3_column_int(stmt, 1),
                      reinterpret_cast<const char*>(sqlite3_column_text(stmt, 2)),
                      reinterpret_cast<const char*>(sqlite3_column_text(stmt, 3))});
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return rows;
}

// Waits until `child` printed at least `count` lines containing `text`.
bool WaitForCount(const ChildProcess& child, const std::string& text, int count,
                  milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (child.CountLines(text) < count) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(milliseconds(2));
  }
  return true;
}

// The last complete line of `child`'s output containing `text` ("" if none).
std::string LastLineWith(const ChildProcess& child, const std::string& text) {
  const std::string output = child.Output();
  std::string last;
  std::size_t begin = 0;
  for (std::size_t end = output.find('\n'); end != std::string::npos;
       begin = end + 1, end = output.find('\n', begin)) {
    const std::string line = output.substr(begin, end - begin);
    if (line.find(text) != std::string::npos) last = line;
  }
  return last;
}

class SiteNetwork : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root for its network namespaces";
    if (!fs::exists(TwoHosts::IpProgram())) {
      GTEST_SKIP() << TwoHosts::IpProgram() << " is missing (package iproute2)";
    }
    hosts_ = std::make_unique<TwoHosts>(lease_.id());
    ASSERT_TRUE(hosts_->ok()) << hosts_->error();
    InitSite({.out_dir = site_.string(),
              .site_name = "net",
              .robot_address = hosts_->robot_address(),
              .station_address = hosts_->station_address(),
              .domain_id = lease_.id()});
  }
  void TearDown() override {
    if (device_) device_->Stop();
    device_.reset();
    hosts_.reset();
  }

  std::string Host(const std::string& name) const { return (site_ / name).string(); }

  void StartDevice() {
    device_ = ChildProcess::Start(hosts_->OnRobot(
        {kDevice, "--site", Host("robot"), "--mode", "realtime", "--liveliness-lease-ms", "500",
         "--command-deadline-ms", "500", "--participant", "none"}));
    ASSERT_TRUE(device_->WaitForLine("ready", seconds(20))) << device_->Output();
  }

  // A station database with the short protocol and one enrolled participant.
  std::string MakeStation() {
    const std::string db = (dir_ / "hsc.db").string();
    const std::string protocol = ShortProtocol(dir_.path());
    const std::string table = (dir_ / "table.csv").string();
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"init", "--db", db},
             {"allocation", "generate", "--protocol", protocol, "--seed", "5", "--size", "2",
              "--block-sizes", "2", "--out", table},
             {"study", "create", "--db", db, "--protocol", protocol, "--allocation", table},
             {"enroll", "--db", db, "--code", "P01", "--sex", "F", "--age", "30", "--handedness",
              "right", "--consent-version", "demo-consent-1.0"}}) {
      std::vector<std::string> argv = {kHsc};
      argv.insert(argv.end(), args.begin(), args.end());
      std::string output;
      EXPECT_TRUE(RunToEnd(argv, &output)) << args[0] << ": " << output;
    }
    return db;
  }

  std::unique_ptr<ChildProcess> StartSession(const std::string& db) {
    return ChildProcess::Start(hosts_->OnStation({kHsc,
                                                  "session",
                                                  "run",
                                                  "--db",
                                                  db,
                                                  "--code",
                                                  "P01",
                                                  "--device",
                                                  "dds",
                                                  "--site",
                                                  Host("station"),
                                                  "--display",
                                                  "none",
                                                  "--auto-start",
                                                  "--confirm-enable",
                                                  "--participant-model",
                                                  kParticipantModel,
                                                  "--arm-mass-kg",
                                                  "2.345678",
                                                  "--liveliness-lease-ms",
                                                  "500"}));
  }

  // The app probe with `host`'s identity in the station's namespace: its exit code and output.
  std::pair<int, std::string> Probe(const std::string& profile_file,
                                    const std::string& participant_profile) {
    auto probe = ChildProcess::Start(hosts_->OnStation(
        {kProbe, "--domain", std::to_string(lease_.id()), "--profile", profile_file,
         "--participant-profile", participant_profile, "--wait-ms", "4000", "--lifetime-s", "2"}));
    auto status = probe->WaitForExit(seconds(30));
    if (!status) status = probe->Stop();
    return {status->exited ? status->code : -1, probe->Output()};
  }

  hsc::test::DomainLease lease_;
  hsc::test::TempDir dir_{"hsc-site-net"};
  fs::path site_ = dir_ / "site";
  std::unique_ptr<TwoHosts> hosts_;
  std::unique_ptr<ChildProcess> device_;
};

TEST_F(SiteNetwork, AWholeSessionRunsOverTheLinkAndNothingKnownCrossesItInClear) {
  const std::string db = MakeStation();
  std::unique_ptr<LinkCapture> capture =
      std::make_unique<LinkCapture>(hosts_->station_ns(), hosts_->station_if());
  ASSERT_TRUE(capture->ok()) << "no AF_PACKET socket on the station's end of the link";
  StartDevice();
  auto hsc = StartSession(db);
  const auto status = hsc->WaitForExit(seconds(90));
  ASSERT_TRUE(status.has_value()) << hsc->Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << hsc->Output();
  int complete = 0;
  for (const TrialRow& row : ReadTrials(db)) complete += row.status == "complete" ? 1 : 0;
  EXPECT_EQ(complete, 2) << hsc->Output();
  const std::vector<std::string> payloads = capture->Payloads();
  capture.reset();

  int rtps = 0;
  int encrypted = 0;
  std::string everything;
  for (const std::string& payload : payloads) {
    everything += payload;
    const std::vector<int> ids = SubmessageIds(payload);
    if (ids.empty()) continue;
    ++rtps;
    if (ids.front() == kSecureRtpsPrefix) ++encrypted;
  }
  std::printf("[capture] %zu UDP payloads, %d RTPS messages, %d wholly encrypted\n",
              payloads.size(), rtps, encrypted);
  EXPECT_GT(rtps, 500) << "the session's traffic went over the link";
  // In clear by design: the participant announcements and the authentication handshake.
  EXPECT_GT(encrypted, rtps * 8 / 10) << "RTPS messages are encrypted (SRTPS_PREFIX)";
  // The handshake's certificates travel in clear by design: proof the search would find text.
  EXPECT_NE(everything.find("BEGIN CERTIFICATE"), std::string::npos);
  for (const std::string& known : {kParticipantModel, Bytes(2.345678)}) {
    EXPECT_EQ(everything.find(known), std::string::npos) << "in clear on the link: " << known;
  }
  // Topic names cross in clear only as the entries of the handshake's permissions documents
  // (DDS Security sends each participant's signed grant as it is); never in discovery or data.
  for (const std::string& topic :
       {std::string("hsc_FilterCommand"), std::string("hsc_DeviceSamples")}) {
    std::size_t named = 0;
    std::size_t in_grants = 0;
    for (std::size_t at = everything.find(topic); at != std::string::npos;
         at = everything.find(topic, at + 1)) {
      ++named;
      in_grants += at >= 7 && everything.compare(at - 7, 7, "<topic>") == 0 ? 1 : 0;
    }
    EXPECT_EQ(in_grants, named) << topic << " in clear outside a grant";
  }
}

TEST_F(SiteNetwork, IntrudersOnTheLinkHaveNoEffectAndAreRefused) {
  AddSiteHost({.site_dir = site_.string(),
               .host = "viewer",
               .role = device::SiteRole::kObserver,
               .address = hosts_->station_address()});
  AddSiteHost({.site_dir = site_.string(),
               .host = "expired",
               .role = device::SiteRole::kStation,
               .address = hosts_->station_address(),
               .valid_days = 1,
               .start_days = -3});
  InitSite({.out_dir = (dir_ / "other").string(),
            .site_name = "net",
            .robot_address = hosts_->robot_address(),
            .station_address = hosts_->station_address(),
            .domain_id = lease_.id()});
  StartDevice();

  // No security at all: the station's address, unicast to the robot PC. The device sees its
  // announcement and reports it (an unauthenticated try on the robot's log).
  const device::DdsProfile plain =
      device::WriteUnsecuredSiteProfile(Host("station"), (dir_ / "plain.xml").string());
  const auto [plain_code, plain_output] = Probe(plain.xml_file, plain.participant_profile);
  EXPECT_EQ(plain_code, 1) << "never matched: " << plain_output;
  EXPECT_EQ(plain_output.find("whitelist"), std::string::npos)
      << "the plain participant had its address: " << plain_output;
  EXPECT_TRUE(WaitForCount(*device_, "not authenticated for this site", 1, seconds(10)))
      << "the device's own report of the plain participant: " << device_->Output();

  // Another CA's station: the device reports it refused, whichever side began the handshake
  // (the certificate is checked only by the side that receives it, device/dds/README.md).
  const int refused_before = device_->CountLines("refused participant");
  const device::SiteProfile other = device::LoadSiteProfile((dir_ / "other" / "station").string());
  const auto [other_code, other_output] =
      Probe(other.profile.xml_file, other.profile.participant_profile);
  EXPECT_EQ(other_code, 1) << "another CA's certificate is never matched: " << other_output;
  EXPECT_TRUE(WaitForCount(*device_, "refused participant", refused_before + 1, seconds(10)))
      << "the device's own report of the refusal: " << device_->Output();

  const device::SiteProfile viewer = device::LoadSiteProfile(Host("viewer"));
  const auto [viewer_code, viewer_output] =
      Probe(viewer.profile.xml_file, viewer.profile.participant_profile);
  EXPECT_EQ(viewer_code, 4) << viewer_output;
  EXPECT_NE(viewer_output.find("hsc_FilterCommand topic not found in allow rule"),
            std::string::npos)
      << "Fast DDS's security log names the refused writer: " << viewer_output;

  const device::SiteProfile expired = device::LoadSiteProfile(Host("expired"));
  const auto [expired_code, expired_output] =
      Probe(expired.profile.xml_file, expired.profile.participant_profile);
  EXPECT_EQ(expired_code, 4) << expired_output;
  EXPECT_NE(expired_output.find("validate_local_identity"), std::string::npos)
      << "Fast DDS's security log refuses the expired certificate: " << expired_output;

  device_->Stop();
  const std::string out = device_->Output();
  EXPECT_EQ(device_->CountLines("commands=0 ignored=0 controls=0 "), 1)
      << "nothing an intruder sent reached the device: " << out;
  // The stop line's count is the refusals reported: nothing is refused after it.
  const std::string stopped = LastLineWith(*device_, "participants_refused=");
  ASSERT_FALSE(stopped.empty()) << "the device stopped cleanly: " << out;
  const int refused = std::stoi(stopped.substr(stopped.find("participants_refused=") + 21));
  EXPECT_EQ(refused, device_->CountLines("refused participant")) << out;
  std::printf(
      "[intruders] plain %d, other CA %d, no grant %d, expired %d; the device reported "
      "%d refused participants, its stop line %d\n",
      plain_code, other_code, viewer_code, expired_code, device_->CountLines("refused participant"),
      refused);
}

TEST_F(SiteNetwork, ALinkCutMidTrialHoldsTheArmAbortsTheTrialAndTheSessionResumesAfter) {
  const std::string db = MakeStation();
  StartDevice();
  auto hsc = StartSession(db);
  // The robot's own view of the device: an observer (reads status, writes nothing) on the robot PC.
  AddSiteHost({.site_dir = site_.string(),
               .host = "watch",
               .role = device::SiteRole::kObserver,
               .address = hosts_->robot_address()});
  auto watch = ChildProcess::Start(hosts_->OnRobot({kStatusWatch, "--site", Host("watch")}));
  ASSERT_TRUE(watch->WaitForLine("watching", seconds(20))) << watch->Output();
  // The cut falls 500 ms into a running attempt. This machine's host stops a virtual CPU for
  // about 100 ms at a time now and then (README.md, "Deploying at a site"); when that stalls the
  // command path the watchdog trips, as it must, and the attempt runs again: then the cut waits
  // for the next one.
  std::string cut_attempt;
  int attempts_seen = 1;
  for (int tries = 0; tries < 3 && cut_attempt.empty(); ++tries) {
    ASSERT_TRUE(WaitForCount(*hsc, ": running", attempts_seen, seconds(60))) << hsc->Output();
    const int faults = hsc->CountLines("runner: ");
    std::this_thread::sleep_for(milliseconds(500));
    if (hsc->CountLines("runner: ") == faults) cut_attempt = LastLineWith(*hsc, ": running");
    attempts_seen = hsc->CountLines(": running") + 1;
  }
  ASSERT_FALSE(cut_attempt.empty()) << hsc->Output();
  const int trips_before = watch->CountLines("watchdog");
  ASSERT_TRUE(hosts_->SetLink(false));
  const auto cut_at = std::chrono::steady_clock::now();
  // On the robot PC, while the link is down: the device's safe hold, by its watchdog.
  const bool tripped = WaitForCount(*watch, "watchdog", trips_before + 1, milliseconds(1500));
  const std::optional<std::string> held =
      tripped ? std::optional(LastLineWith(*watch, "watchdog")) : std::nullopt;
  const bool lost = hsc->WaitForLine("runner: device lost", seconds(10)).has_value();
  const double lost_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cut_at).count();
  std::this_thread::sleep_for(milliseconds(1000));
  ASSERT_TRUE(hosts_->SetLink(true));
  ASSERT_TRUE(held.has_value()) << watch->Output();
  EXPECT_NE(held->find("status mode=2 "), std::string::npos) << *held;
  EXPECT_NE(held->find("no valid command for 100 ms of device time"), std::string::npos) << *held;
  const long long held_at_ms = std::stoll(held->substr(held->find("at_ms=") + 6));
  const long long cut_at_ms =
      std::chrono::duration_cast<milliseconds>(cut_at.time_since_epoch()).count();
  std::printf("[link cut] the device held the arm %lld ms after the cut (watchdog 100 ms)\n",
              held_at_ms - cut_at_ms);
  EXPECT_TRUE(lost) << hsc->Output();
  std::printf("[link cut] the session reported the device lost after %.0f ms\n", lost_ms);
  const auto status = hsc->WaitForExit(seconds(90));
  ASSERT_TRUE(status.has_value()) << hsc->Output();
  EXPECT_TRUE(status->Succeeded()) << status->Describe() << "\n" << hsc->Output();
  watch->Stop();
  const std::vector<TrialRow> rows = ReadTrials(db);
  int complete = 0;
  int cut_rows = 0;
  for (const TrialRow& row : rows) {
    complete += row.status == "complete" ? 1 : 0;
    std::printf("[link cut] trial %d attempt %d: %s %s\n", row.trial, row.attempt,
                row.status.c_str(), row.reason.c_str());
    const std::string name =
        "trial " + std::to_string(row.trial) + " attempt " + std::to_string(row.attempt) + ":";
    if (cut_attempt.find(name) == std::string::npos) continue;
    ++cut_rows;
    EXPECT_EQ(row.status, "aborted") << cut_attempt;
    EXPECT_NE(row.reason.find("device lost"), std::string::npos) << row.reason;
  }
  EXPECT_EQ(cut_rows, 1) << "the attempt the cut fell in is stored: " << cut_attempt;
  EXPECT_EQ(complete, 2) << "the session resumed and ran every planned trial";
  device_->Stop();
}

}  // namespace
}  // namespace hsc::app
