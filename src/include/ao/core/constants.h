// Mathematical constants shared by every module, defined once so that the kernels, the reference
// and the tests build their angles from the same double.
#pragma once

#include <numbers>

namespace ao {

inline constexpr double kPi = std::numbers::pi;  // the double nearest to pi, 3.14159265358979323846

}  // namespace ao
