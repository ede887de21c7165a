#pragma once

// What the check-timing tests share: two DDS domains, and a measurement of one figure.

#include <optional>
#include <stdexcept>
#include <utility>

#include "hsc/app/cli/check_timing_measurements.hpp"
#include "hsc/tests/support/dds_domain.hpp"

namespace hsc::app::check_timing {

/// Two consecutive DDS domains held by this process (the device's and the bare echo's).
struct DomainPair {
  DomainPair() {
    for (int id = hsc::test::DomainLease::kFirstTestDomain;
         id < hsc::test::DomainLease::kLastTestDomain; ++id) {
      std::optional<hsc::test::DomainLease> a = hsc::test::DomainLease::TryTake(id);
      if (!a) continue;
      std::optional<hsc::test::DomainLease> b = hsc::test::DomainLease::TryTake(id + 1);
      if (!b) continue;
      first.emplace(std::move(*a));
      second.emplace(std::move(*b));
      return;
    }
    throw std::runtime_error("no two consecutive free test DDS domains");
  }
  std::optional<hsc::test::DomainLease> first;
  std::optional<hsc::test::DomainLease> second;
};

/// The one figure `measure` appends, with the default budgets.
template <typename Measure>
Figure OnlyFigure(Measure measure, const CheckTimingOptions& o) {
  std::vector<Figure> figures;
  measure(o, ParseTimingBudgets({}), &figures);
  if (figures.size() != 1) throw std::runtime_error("expected one figure");
  return figures.front();
}

}  // namespace hsc::app::check_timing
