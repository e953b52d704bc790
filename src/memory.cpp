// Memory budget (see memory.h).
#include "ao/core/memory.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>

#include "ao/core/error.h"

namespace ao {

namespace {
double DefaultLimit() {
  if (const char* env = std::getenv("AOVAL_MEMORY_LIMIT_MB")) {
    const double mb = std::atof(env);
    if (mb > 0) return mb * 1024.0 * 1024.0;
  }
  const double pages = double(sysconf(_SC_PHYS_PAGES)), pageSize = double(sysconf(_SC_PAGESIZE));
  return pages > 0 && pageSize > 0 ? 0.5 * pages * pageSize : 4.0 * 1024 * 1024 * 1024;
}
std::atomic<double>& Limit() {
  static std::atomic<double> limit{DefaultLimit()};
  return limit;
}
}  // namespace

double MemoryLimitBytes() { return Limit().load(); }
void SetMemoryLimitBytes(double bytes) {
  AO_CHECK(bytes > 0);
  Limit().store(bytes);
}

void CheckMemory(double bytes, const std::string& what) {
  const double limit = MemoryLimitBytes();
  if (bytes > limit)
    throw Error(fmt::format("{}: needs {:.0f} MiB, more than the {:.0f} MiB budget (AOVAL_MEMORY_LIMIT_MB)", what,
                            bytes / 1048576.0, limit / 1048576.0));
}

}  // namespace ao
