// AO_CHECK failure reporting.
#include "ao/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace ao {

void CheckFailed(const char* file, int line, const char* expr) {
  std::fprintf(stderr, "%s:%d: check failed: %s\n", file, line, expr);
  std::fflush(stderr);
  std::abort();
}

}  // namespace ao
