#include "hsc/core/filter/offline_reevaluation.hpp"

#include <stdexcept>
#include <string>

namespace hsc::core {

std::vector<Decision> ReEvaluateTrial(const SharedControlParams& params,
                                      std::span<const State> states,
                                      std::span<const double> u_user) {
  if (states.size() != u_user.size()) {
    throw std::invalid_argument("recorded trial: " + std::to_string(states.size()) +
                                " states but " + std::to_string(u_user.size()) +
                                " user inputs; expected one input per state");
  }
  SharedControl filter(params);
  filter.Reset();
  std::vector<Decision> decisions;
  decisions.reserve(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    decisions.push_back(filter.Decide(states[i], u_user[i]));
  }
  return decisions;
}

}  // namespace hsc::core
