// GTAO's closed forms as the scalar twin evaluates them (gtao_scalar.cpp); gtao_simd.cpp repeats
// every expression lane by lane in the same operation order. Plain +, -, *, / and sqrt only, so
// both give bit-identical floats on every target (no libm acos, whose results vary by library).
#pragma once

#include <cmath>

#include "ao/core/constants.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail::gtao {

constexpr float kPi = static_cast<float>(ao::kPi);  // float twin of the core constant
// acos x = sqrt(1 - x) (a0 + a1 x + ... + a7 x^7) for x in [0, 1], |error| <= 2e-8 (Abramowitz &
// Stegun 4.4.46, Hastings' approximation); acos(-x) = pi - acos x. Below float's resolution of
// angles near pi (1.2e-7), so it adds nothing measurable to the AO.
constexpr float kAcos0 = 1.5707963050f, kAcos1 = -0.2145988016f, kAcos2 = 0.0889789874f, kAcos3 = -0.0501743046f;
constexpr float kAcos4 = 0.0308918810f, kAcos5 = -0.0170881256f, kAcos6 = 0.0066700901f, kAcos7 = -0.0012624911f;
// Floor of the unoccluded slice weight before N / u (the bitmask's sector scale): u = 0 only when
// the normal is perpendicular to the slice plane, and then the slice contributes 0 to both sums.
constexpr float kMinWeight = 1e-30f;

// x in [-1, 1].
inline float Acos(float x) {
  const float ax = std::fabs(x);
  float p = kAcos7;
  p = p * ax + kAcos6;
  p = p * ax + kAcos5;
  p = p * ax + kAcos4;
  p = p * ax + kAcos3;
  p = p * ax + kAcos2;
  p = p * ax + kAcos1;
  p = p * ax + kAcos0;
  const float r = std::sqrt(1.0f - ax) * p;
  return x < 0.0f ? kPi - r : r;
}

// f(c) = acos c - c sqrt(1 - c^2), c = cos h in [-1, 1]: the part of GTAO's inner integral that
// needs the angle h itself (Jimenez et al. 2016, eq. 10, rewritten in c; see GtaoRowsScalar).
inline float HorizonF(float c) { return Acos(c) - c * std::sqrt(MaxF((1.0f - c) * (1.0f + c), 0.0f)); }

// 2 |n_p| (a(h0) + a(h1)) with a(h) = (cos g + 2 h sin g - cos(2h - g)) / 4, nu = |n_p| sin g,
// nv = |n_p| cos g, c0 = cos h0 (h0 <= 0), c1 = cos h1 (h1 >= 0).
inline float SliceWeight(float nu, float nv, float c0, float c1) {
  return nv * ((2.0f - c0 * c0) - c1 * c1) + nu * (HorizonF(c1) - HorizonF(c0));
}

// 2 |n_p| times the cosine-weighted measure of one side's arc between the view vector and the
// angle whose cosine is c: nv (1 - c^2) + nu f(c) on the + side (h >= 0), nv (1 - c^2) - nu f(c)
// on the - side.
inline float SideMeasure(float nu, float nv, float c, bool minusSide) {
  const float t = nv * (1.0f - c * c);
  const float f = nu * HorizonF(c);
  return minusSide ? t - f : t + f;
}

}  // namespace ao::hbao_detail::gtao
