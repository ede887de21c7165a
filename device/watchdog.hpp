#pragma once

// The command watchdog's lease (ARCHITECTURE §4): fed by every valid command, expired when no feed
// came for a whole lease. It runs on whichever clock it is given: device time for the 100 ms
// lease, the wall clock for lockstep's longer lease. Real-time safe.

#include <cstdint>

namespace hsc::device {

class Watchdog {
 public:
  explicit Watchdog(std::int64_t lease_ns) : lease_ns_(lease_ns) {}
  void Feed(std::int64_t now_ns) { last_feed_ns_ = now_ns; }
  /// True once now − last feed ≥ lease: it trips at the lease, not before.
  bool Expired(std::int64_t now_ns) const { return now_ns - last_feed_ns_ >= lease_ns_; }
  std::int64_t lease_ns() const { return lease_ns_; }
  std::int64_t last_feed_ns() const { return last_feed_ns_; }

 private:
  std::int64_t lease_ns_;
  std::int64_t last_feed_ns_ = 0;
};

}  // namespace hsc::device
