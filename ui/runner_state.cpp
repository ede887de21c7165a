#include "hsc/ui/runner_state.hpp"

#include <cstddef>
#include <iterator>

namespace hsc::ui {

namespace {

// In the order of the enumerators (runner_state_test checks every name).
constexpr const char* kStateNames[] = {"ready",  "countdown", "trial", "rest", "set break",
                                       "paused", "faulted",   "done",  "quit"};
static_assert(static_cast<std::size_t>(RunnerState::kQuit) + 1 == std::size(kStateNames),
              "one name per runner state");

}  // namespace

const char* RunnerStateName(RunnerState state) {
  const auto index = static_cast<std::size_t>(state);
  if (index >= std::size(kStateNames)) return "unknown";
  return kStateNames[index];
}

}  // namespace hsc::ui
