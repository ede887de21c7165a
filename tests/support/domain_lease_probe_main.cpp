// hsc_domain_lease_probe: takes a DomainLease, prints "domain <id>", and holds it until
// SIGTERM (exit 0) or 60 s (exit 3). Lets tests check that leases are unique across processes.

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "hsc/tests/support/dds_domain.hpp"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) {
  g_stop = true;
}
}  // namespace

int main() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  const hsc::test::DomainLease lease;
  std::printf("domain %d\n", lease.id());
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return g_stop ? 0 : 3;
}
