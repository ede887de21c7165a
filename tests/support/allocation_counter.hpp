#pragma once

// The tests' name for the product's allocation counter (app/timing/allocation_counter.hpp,
// also used by `hsc check-timing`): one implementation, one malloc interposer per executable.

#include "hsc/app/timing/allocation_counter.hpp"

namespace hsc::test {

using hsc::timing::AllocationStats;
using hsc::timing::ScopedAllocationCounter;
using hsc::timing::ThreadAllocationStats;

}  // namespace hsc::test
