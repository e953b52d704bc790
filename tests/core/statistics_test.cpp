// Distribution functions against published table values (Abramowitz & Stegun tables 26.8 and
// 26.10; NIST/SEMATECH e-Handbook §1.3.6.7): the chi-square quantile behind the reference's stopping
// rule and the t distribution behind its coverage tests.
#include "ao/core/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ao {
namespace {

TEST(Statistics, ChiSquareQuantileMatchesTables) {
  // Tables give 5-6 significant digits; 1e-4 relative is their rounding.
  struct Row {
    double nu, p, x;
  } rows[] = {{1, 0.01, 0.000157088}, {3, 0.01, 0.114832}, {7, 0.10, 2.83311},   {7, 0.05, 2.16735},
              {10, 0.05, 3.94030},    {30, 0.01, 14.9535}, {100, 0.10, 82.3581}, {2, 0.99, 9.21034}};
  for (const Row& r : rows) EXPECT_NEAR(ChiSquareQuantile(r.nu, r.p), r.x, 1e-4 * r.x) << r.nu << " " << r.p;
  // The factors the issue quotes: sqrt(nu / chi2_nu(0.01)) = 79.8 for K = 2 and 5.11 for K = 4
  // (Wilson and Hilferty's approximation gave 31623 and 6.31).
  EXPECT_NEAR(std::sqrt(1.0 / ChiSquareQuantile(1, 0.01)), 79.8, 0.05);
  EXPECT_NEAR(std::sqrt(3.0 / ChiSquareQuantile(3, 0.01)), 5.11, 0.005);
}

TEST(Statistics, GammaPIsTheChiSquareCdf) {
  // nu = 2: P(1, x/2) = 1 - exp(-x/2) in closed form; nu = 1: erf(sqrt(x/2)).
  for (double x : {0.01, 0.37, 1.0, 4.2, 17.0}) {
    EXPECT_NEAR(RegularizedGammaP(1.0, 0.5 * x), 1.0 - std::exp(-0.5 * x), 1e-13);
    EXPECT_NEAR(RegularizedGammaP(0.5, 0.5 * x), std::erf(std::sqrt(0.5 * x)), 1e-12);
  }
}

TEST(Statistics, StudentTCdfMatchesTables) {
  EXPECT_NEAR(StudentTCdf(2.36462, 7), 0.975, 1e-5);
  EXPECT_NEAR(StudentTCdf(6.31375, 1), 0.95, 1e-5);
  EXPECT_NEAR(StudentTCdf(1.37218, 10), 0.90, 1e-5);
  EXPECT_NEAR(StudentTCdf(-2.36462, 7), 0.025, 1e-5);
  EXPECT_DOUBLE_EQ(StudentTCdf(0.0, 3), 0.5);
  // nu = 1 is Cauchy: 1/2 + atan(t)/pi.
  for (double t : {-3.0, -0.4, 0.7, 12.0})
    EXPECT_NEAR(StudentTCdf(t, 1), 0.5 + std::atan(t) / 3.14159265358979323846, 1e-12);
}

}  // namespace
}  // namespace ao
