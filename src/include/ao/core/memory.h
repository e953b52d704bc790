// Memory budget: estimate what a request needs and refuse what cannot fit before allocating, so
// an absurd resolution or a corrupt header gives a clear error instead of an out-of-memory kill.
#pragma once

#include <string>

namespace ao {

// The budget in bytes: half the physical memory by default, or AOVAL_MEMORY_LIMIT_MB if set.
double MemoryLimitBytes();
// Overrides the budget for this process (tests, fuzzers). bytes > 0.
void SetMemoryLimitBytes(double bytes);
// Throws ao::Error "<what>: needs X MiB, more than the Y MiB budget" when bytes > the budget.
void CheckMemory(double bytes, const std::string& what);

}  // namespace ao
