// Statistical test of the noise-aware MSE: two independent noisy estimates of one image give 0
// within the reported uncertainty, and a known bias is recovered (fixed seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ao/report/compare.h"

namespace ao::report {
namespace {

constexpr int kW = 64, kH = 64;

// Standard normal deviates by Box-Muller on std::mt19937_64 (whose output sequence the C++
// standard fixes), so the test is the same on every standard library.
struct Gauss {
  std::mt19937_64 rng;
  explicit Gauss(std::uint64_t seed) : rng(seed) {}
  double Uniform() { return (double(rng() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double Next() { return std::sqrt(-2.0 * std::log(Uniform())) * std::cos(6.283185307179586 * Uniform()); }
};

double Truth(int x, int y) { return 0.6 + 0.3 * std::sin(0.13 * x) * std::cos(0.17 * y); }
double Sigma(int x, int y) { return 0.01 + 0.04 * double((x * 7 + y * 13) % 17) / 16.0; }  // 0.01..0.05

AoImage Noisy(std::uint64_t seed, double offset, bool withNoise) {
  AoImage img;
  img.accessibility = Plane(kW, kH);
  img.stdError = Plane(kW, kH);
  Gauss g(seed);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double s = withNoise ? Sigma(x, y) : 0.0;
      img.accessibility(x, y) = float(Truth(x, y) + offset + s * g.Next());
      img.stdError(x, y) = float(s);
    }
  if (!withNoise) img.stdError = Plane();
  return img;
}

ErrorStats All(const AoImage& test, const AoImage& ref) { return Compare(test, ref, nullptr, {}, {}).All().stats; }

TEST(NoiseAwareMse, TwoIndependentReferencesAgreeWithinUncertainty) {
  const ErrorStats s = All(Noisy(1, 0.0, true), Noisy(2, 0.0, true));
  ASSERT_TRUE(s.hasNoise);
  // Zero within 4 standard errors: a correct implementation fails with probability 6e-5, and
  // the seeds are fixed, so it either always passes or reveals a bias.
  EXPECT_LT(std::abs(s.noiseAwareMse), 4.0 * s.noiseAwareMseSe) << s.noiseAwareMse << " +- " << s.noiseAwareMseSe;
  // The plain MSE is far from 0 (it holds both images' variance: mean 2 sigma^2 ~ 1.9e-3).
  EXPECT_GT(s.mse, 20.0 * s.noiseAwareMseSe);
  // The reported SE matches the true one, sqrt(sum 2 s_i^4)/n with s_i^2 = 2 sigma_i^2 (e is
  // Gaussian with variance s_i^2, Var(e^2 - s^2) = 2 s^4), within 15%: the relative standard
  // error of an SD estimated from n = 4096 values of kurtosis 15 is sqrt(14/4096)/2 = 3%, so 15%
  // is 5 of those.
  double sum = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) sum += 2.0 * std::pow(2.0 * Sigma(x, y) * Sigma(x, y), 2);
  const double trueSe = std::sqrt(sum) / (kW * kH);
  EXPECT_NEAR(s.noiseAwareMseSe / trueSe, 1.0, 0.15);
}

TEST(NoiseAwareMse, RecoversKnownSquaredBiasAgainstNoisyReference) {
  // A deterministic test image 0.03 too open against a noisy reference: the true MSE is 9e-4.
  const ErrorStats s = All(Noisy(0, 0.03, false), Noisy(3, 0.0, true));
  EXPECT_LT(std::abs(s.noiseAwareMse - 9e-4), 4.0 * s.noiseAwareMseSe)
      << s.noiseAwareMse << " +- " << s.noiseAwareMseSe;
  // Without the correction the estimate is off by mean sigma^2 (~9.6e-4), many SEs away.
  EXPECT_GT(s.mse - 9e-4, 10.0 * s.noiseAwareMseSe);
  EXPECT_NEAR(s.bias, 0.03, 4.0 * s.biasSe);
}

}  // namespace
}  // namespace ao::report
