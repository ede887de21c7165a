#pragma once

// Shared by the protocols tests: paths of shipped and broken protocol files, and small
// protocols built in code.

#include <string>
#include <vector>

#include "hsc/protocols/protocol.hpp"
#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::protocols::test {

inline std::string SourcePath(const std::string& relative) {
  return std::string(HSC_SOURCE_DIR) + "/" + relative;
}

inline Protocol LoadShipped(const std::string& name) {
  return LoadProtocolFile(SourcePath("assets/protocols/" + name + ".json"));
}

/// Groups "g0", "g1", ... with the given ratio weights; one session of one set.
inline Protocol MakeProtocol(const std::vector<int>& ratios,
                             const std::vector<StratificationFactor>& factors = {}) {
  Protocol p;
  p.id = "test-protocol";
  p.name = "Test";
  p.version = "1";
  p.consent_form_version = "form-1";
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    p.groups.push_back(Group{"g" + std::to_string(i), "Group " + std::to_string(i), ratios[i], 10});
  }
  p.sessions.push_back(SessionSpec{"s1", 0, 0, 0, {SetSpec{"set1", 3}}});
  p.stratification = factors;
  return p;
}

}  // namespace hsc::protocols::test
