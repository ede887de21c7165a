#include "hsc/ui/operator_intent.hpp"

#include <cstddef>
#include <iterator>

namespace hsc::ui {

namespace {

// In the order of the enumerators (operator_intent_test checks every name).
constexpr const char* kIntentNames[] = {
    "none",         "start_or_continue", "pause", "abort_trial",        "emergency_stop",
    "reset_device", "confirm_enable",    "quit",  "confirm_setup_step", "add_note"};
static_assert(static_cast<std::size_t>(OperatorIntent::kAddNote) + 1 == std::size(kIntentNames),
              "one name per operator intent");

}  // namespace

const char* ToString(OperatorIntent intent) {
  const auto index = static_cast<std::size_t>(intent);
  if (index >= std::size(kIntentNames)) return "unknown";
  return kIntentNames[index];
}

}  // namespace hsc::ui
