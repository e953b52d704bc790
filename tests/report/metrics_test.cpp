// Metrics against hand-computed values on tiny images; SSIM against an independent computation.
#include "ao/report/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "support.h"

namespace ao::report {
namespace {

// ref = 0.5 everywhere, test = ref + e with e (in 1/16ths, raster order) =
//    2 -4  0
//    6  1 -2
//    0  4 -1
// Dyadic values keep test - ref exact in float, so the expectations below are exact up to the
// double rounding of the sums (1e-12 tolerance).
struct Tiny {
  Plane test{3, 3, 0.5f}, ref{3, 3, 0.5f}, sigma{3, 3, 0.125f};
  Mask all{3, 3, 1};
  Tiny() {
    const int e[9] = {2, -4, 0, 6, 1, -2, 0, 4, -1};
    for (int i = 0; i < 9; ++i) test.data[std::size_t(i)] = 0.5f + float(e[i]) / 16.0f;
  }
};

TEST(Metrics, HandComputedThreeByThree) {
  Tiny t;
  MetricInputs in{&t.test, &t.ref, nullptr, nullptr};
  const ErrorStats s = ComputeStats(in, t.all, nullptr);
  EXPECT_EQ(s.pixels, 9);
  // MAE = (2+4+0+6+1+2+0+4+1)/16 / 9 = 20/144
  EXPECT_NEAR(s.mae, 20.0 / 144.0, 1e-12);
  // MSE = (4+16+0+36+1+4+0+16+1)/256 / 9 = 78/2304 = 0.0338541667; RMSE = 0.1839950180
  EXPECT_NEAR(s.mse, 78.0 / 2304.0, 1e-12);
  EXPECT_NEAR(s.rmse, 0.1839950180484968, 1e-12);
  // bias = (2-4+0+6+1-2+0+4-1)/16 / 9 = 6/144
  EXPECT_NEAR(s.bias, 6.0 / 144.0, 1e-12);
  // max |e| = 6/16 at (x=0, y=1)
  EXPECT_DOUBLE_EQ(s.maxAbs, 0.375);
  EXPECT_EQ(s.maxX, 0);
  EXPECT_EQ(s.maxY, 1);
  // nearest rank: n = 9, ceil(0.95*9) = ceil(0.99*9) = 9 -> the largest, 6/16
  EXPECT_DOUBLE_EQ(s.p95Abs, 0.375);
  EXPECT_DOUBLE_EQ(s.p99Abs, 0.375);
  // PSNR = -10 log10(78/2304) = 14.70387872 dB
  EXPECT_NEAR(s.psnrDb, 14.70387872060694, 1e-9);
  EXPECT_FALSE(s.hasSsim);
  EXPECT_FALSE(s.hasNoise);
}

TEST(Metrics, MaskExcludesPixelsAndTiesGoToRasterOrder) {
  Tiny t;
  t.all(0, 1) = 0;  // drop the 6/16 pixel
  MetricInputs in{&t.test, &t.ref, nullptr, nullptr};
  const ErrorStats s = ComputeStats(in, t.all, nullptr);
  EXPECT_EQ(s.pixels, 8);
  // MAE = 14/16/8 = 0.109375; MSE = 42/256/8 = 0.0205078125; bias = 0/16/8 = 0
  EXPECT_DOUBLE_EQ(s.mae, 0.109375);
  EXPECT_DOUBLE_EQ(s.mse, 0.0205078125);
  EXPECT_DOUBLE_EQ(s.bias, 0.0);
  // |e| = 4/16 at (1,0) and at (1,2): the first in raster order wins
  EXPECT_DOUBLE_EQ(s.maxAbs, 0.25);
  EXPECT_EQ(s.maxX, 1);
  EXPECT_EQ(s.maxY, 0);
}

TEST(Metrics, NoiseAwareHandComputed) {
  Tiny t;
  MetricInputs in{&t.test, &t.ref, &t.sigma, nullptr};
  const ErrorStats s = ComputeStats(in, t.all, nullptr);
  ASSERT_TRUE(s.hasNoise);
  // d_i = e_i^2 - (1/8)^2 = (0, 12, -4, 32, -3, 0, -4, 12, -3)/256; mean = 42/2304 = 0.0182291667
  EXPECT_NEAR(s.noiseAwareMse, 42.0 / 2304.0, 1e-12);
  // sample sd of d (n-1) / sqrt(9): deviations from 42/9/256 = 4.667/256 give
  // sum dev^2 = (1362 - 42^2/9)/256^2 = 1166/256^2; sqrt(1166/8/9)/256 = 0.0157196569
  EXPECT_NEAR(s.noiseAwareMseSe, 0.0157196568589188, 1e-12);
  EXPECT_DOUBLE_EQ(s.referenceNoiseRms, 0.125);
  // sqrt(9 * 1/64) / 9 = 0.375/9
  EXPECT_NEAR(s.biasSe, 0.375 / 9.0, 1e-12);
  // A test image with its own stderr subtracts that variance too: here another 1/64 per pixel.
  MetricInputs both{&t.test, &t.ref, &t.sigma, &t.sigma};
  EXPECT_NEAR(ComputeStats(both, t.all, nullptr).noiseAwareMse, (78.0 - 9 * 8.0) / 2304.0, 1e-12);
}

TEST(Metrics, IdenticalImagesGivePsnrCap) {
  Plane a(4, 4, 0.3f);
  Mask m(4, 4, 1);
  MetricInputs in{&a, &a, nullptr, nullptr};
  const ErrorStats s = ComputeStats(in, m, nullptr);
  EXPECT_EQ(s.mse, 0.0);
  EXPECT_EQ(s.psnrDb, kPsnrCapDb);
}

TEST(Metrics, EmptyMaskGivesZeroPixels) {
  Tiny t;
  Mask none(3, 3, 0);
  MetricInputs in{&t.test, &t.ref, &t.sigma, nullptr};
  const ErrorStats s = ComputeStats(in, none, nullptr);
  EXPECT_EQ(s.pixels, 0);
  EXPECT_EQ(s.mae, 0.0);
  EXPECT_FALSE(s.hasNoise);
}

TEST(Metrics, NearestRankPercentile) {
  // 1..20: nearest rank p95 -> rank ceil(19) = 19, p99 -> ceil(19.8) = 20, p50 -> 10, p5 -> 1.
  // (Linear interpolation would give 19.05 for p95: this pins the definition.)
  std::vector<double> v;
  for (int i = 20; i >= 1; --i) v.push_back(i);
  EXPECT_EQ(NearestRankPercentile(v, 95), 19);
  EXPECT_EQ(NearestRankPercentile(v, 99), 20);
  EXPECT_EQ(NearestRankPercentile(v, 50), 10);
  EXPECT_EQ(NearestRankPercentile(v, 5), 1);
  EXPECT_EQ(NearestRankPercentile(v, 100), 20);
  std::vector<double> empty;
  EXPECT_EQ(NearestRankPercentile(empty, 50), 0);
}

using test::Lcg;

Plane Pattern(int w, int h, std::uint64_t seed) {
  Plane p(w, h);
  Lcg rng{seed};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      p(x, y) = float(0.25 + 0.5 * (0.5 + 0.5 * std::sin(0.37 * x + 0.21 * y)) * 0.8 + 0.1 * rng.Next());
  return p;
}

double MeanSsim(const Plane& a, const Plane& b) {
  const SsimMap m = ComputeSsimMap(a, b);
  Mask all(a.width, a.height, 1);
  MetricInputs in{&a, &b, nullptr, nullptr};
  const ErrorStats s = ComputeStats(in, all, &m);
  EXPECT_TRUE(s.hasSsim);
  return s.ssim;
}

TEST(Ssim, ImageWithItselfIsExactlyOne) {
  const Plane a = Pattern(32, 24, 7);
  EXPECT_EQ(MeanSsim(a, a), 1.0);
}

TEST(Ssim, ConstantImagesHandComputed) {
  // sigma = 0 everywhere: SSIM = (2 mx my + C1)/(mx^2 + my^2 + C1) * C2/C2 with C1 = 1e-4:
  // (0.25 + 1e-4)/(0.3125 + 1e-4) = 0.2501/0.3126 = 0.80006398
  Plane a(13, 12, 0.5f), b(13, 12, 0.25f);
  EXPECT_NEAR(MeanSsim(a, b), 0.8000639795265515, 1e-12);
}

TEST(Ssim, ValidWindowsOnly) {
  // 13x12: window centres x in [5, 7], y in [5, 6] -> 3 * 2 = 6 windows; 10x10 has none.
  Plane a(13, 12, 0.5f);
  Mask all(13, 12, 1);
  const SsimMap m = ComputeSsimMap(a, a);
  MetricInputs in{&a, &a, nullptr, nullptr};
  EXPECT_EQ(ComputeStats(in, all, &m).ssimWindows, 6);
  Plane small(10, 10, 0.5f);
  Mask sm(10, 10, 1);
  const SsimMap ms = ComputeSsimMap(small, small);
  MetricInputs ins{&small, &small, nullptr, nullptr};
  EXPECT_FALSE(ComputeStats(ins, sm, &ms).hasSsim);
}

// Independent straightforward implementation of Wang et al. 2004 eq. 13-15, deliberately
// different from the library's: the 2-D Gaussian weights are built directly (not as a product
// of normalised 1-D ones), and the variances and covariance are two-pass central sums
// sum w (x - mu_x)(y - mu_y) rather than E[xy] - mu_x mu_y with separable filtering.
double ReferenceSsim(const Plane& x, const Plane& y) {
  const int r = 5;
  const double sigma = 1.5, c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  double wsum = 0;
  double wk[11][11];
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) wsum += wk[j + r][i + r] = std::exp(-(i * i + j * j) / (2 * sigma * sigma));
  double total = 0;
  int count = 0;
  for (int cy = r; cy < x.height - r; ++cy) {
    for (int cx = r; cx < x.width - r; ++cx) {
      double mx = 0, my = 0;
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) {
          const double w = wk[j + r][i + r] / wsum;
          mx += w * x(cx + i, cy + j);
          my += w * y(cx + i, cy + j);
        }
      double vx = 0, vy = 0, cxy = 0;
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) {
          const double w = wk[j + r][i + r] / wsum;
          const double dx = x(cx + i, cy + j) - mx, dy = y(cx + i, cy + j) - my;
          vx += w * dx * dx;
          vy += w * dy * dy;
          cxy += w * dx * dy;
        }
      total += ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
      ++count;
    }
  }
  return total / count;
}

TEST(Ssim, DocumentedPairMatchesIndependentComputation) {
  // The pair: a 40x30 sinusoid + noise pattern (seed 11) and a darker, lower-contrast, noisier
  // version of it (0.8 a + 0.05 + noise of seed 12). Tolerance 1e-4 as issue 5 asks; the two
  // computations differ only by double rounding (~1e-15), so this cannot pass by accident.
  const Plane a = Pattern(40, 30, 11);
  Plane b = a;
  Lcg rng{12};
  for (float& v : b.data) v = float(0.8 * v + 0.05 + 0.15 * (rng.Next() - 0.5));
  const double expected = ReferenceSsim(a, b);
  const double got = MeanSsim(a, b);
  EXPECT_NEAR(got, expected, 1e-4);
  EXPECT_LT(got, 0.95);  // a genuinely dissimilar pair, not a trivial 1
  EXPECT_GT(got, 0.1);
}

}  // namespace
}  // namespace ao::report
