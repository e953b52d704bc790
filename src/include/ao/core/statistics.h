// Distribution functions for error bars and their tests: the chi-square quantile behind the
// reference's stopping rule and Student's t distribution behind its coverage claims.
#pragma once

namespace ao {

// Regularised lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a), a > 0, x >= 0; accurate to
// ~1e-14 (series for x < a + 1, Lentz's continued fraction otherwise). Pure, thread-safe.
double RegularizedGammaP(double a, double x);

// The p-quantile of the chi-square distribution with nu > 0 degrees of freedom, p in (0, 1):
// the x with P(nu/2, x/2) = p, found by bisection to ~1e-12 relative. Exact, unlike Wilson and
// Hilferty's approximation (off by a factor of ~400 for nu = 1, p = 0.01).
double ChiSquareQuantile(double nu, double p);

// CDF of Student's t distribution with nu > 0 degrees of freedom at t, through the regularised
// incomplete beta function (continued fraction, ~1e-13).
double StudentTCdf(double t, double nu);

}  // namespace ao
