// Chi-square and Student-t distribution functions (Abramowitz & Stegun 6.5 and 26.5; continued
// fractions evaluated by the modified Lentz method, Press et al., Numerical Recipes §5.2).
#include "ao/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ao/core/error.h"

namespace ao {

namespace {

constexpr double kEps = 1e-15;
constexpr double kTiny = 1e-300;  // Lentz: stands in for a zero denominator
constexpr int kMaxIterations = 10000;

// A&S 6.5.29: gamma(a,x) = e^-x x^a sum_n x^n / (a (a+1) ... (a+n)).
double GammaSeries(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxIterations; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kEps) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// A&S 6.5.31: Gamma(a,x) as a continued fraction, for x >= a + 1.
double GammaContinuedFraction(double a, double x) {
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxIterations; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEps) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

// A&S 26.5.8: continued fraction of the incomplete beta function I_x(a, b) (without its prefactor).
double BetaContinuedFraction(double a, double b, double x) {
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < kMaxIterations; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEps) break;
  }
  return h;
}

double RegularizedBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  // The fraction converges fast for x < (a+1)/(a+b+2); use the symmetry I_x(a,b) = 1 - I_1-x(b,a).
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

}  // namespace

double RegularizedGammaP(double a, double x) {
  AO_CHECK(a > 0.0 && x >= 0.0);
  if (x == 0.0) return 0.0;
  if (x < a + 1.0) return GammaSeries(a, x);
  return 1.0 - GammaContinuedFraction(a, x);
}

double ChiSquareQuantile(double nu, double p) {
  AO_CHECK(nu > 0.0 && p > 0.0 && p < 1.0);
  double lo = 0.0, hi = std::max(1.0, nu);
  while (RegularizedGammaP(0.5 * nu, 0.5 * hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (RegularizedGammaP(0.5 * nu, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double StudentTCdf(double t, double nu) {
  AO_CHECK(nu > 0.0);
  if (!std::isfinite(t)) return t > 0.0 ? 1.0 : 0.0;
  const double tail = 0.5 * RegularizedBeta(0.5 * nu, 0.5, nu / (nu + t * t));  // P(T > |t|)
  return t >= 0.0 ? 1.0 - tail : tail;
}

}  // namespace ao
