// Built-in procedural scenes: placeholder until implemented.
#include "ao/core/builtin.h"

namespace ao {
const std::vector<BuiltinInfo>& Builtins() {
  static const std::vector<BuiltinInfo> kNone;
  return kNone;
}
}  // namespace ao
