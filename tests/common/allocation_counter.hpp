// A count of the heap allocations made through operator new, for tests that assert "none happened
// here": linking allocation_counter.cpp into a test executable replaces the global operator new.
#pragma once

namespace fdem::testing {

// Allocations through any form of operator new (plain, array, aligned, nothrow) since start-up.
long allocationCount();

}  // namespace fdem::testing
