#pragma once

#include <chrono>
#include <thread>

namespace hsc::test {

/// Polls `condition` until it returns true or `timeout` has passed; returns its last value.
/// Always bounded: tests never wait forever on another process or thread.
template <class Condition>
bool WaitUntil(Condition&& condition, std::chrono::milliseconds timeout,
               std::chrono::milliseconds poll = std::chrono::milliseconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return condition();
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace hsc::test
