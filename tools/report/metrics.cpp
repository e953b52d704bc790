// Error metrics over a pixel mask and the SSIM map (Wang, Bovik, Sheikh, Simoncelli 2004).
#include "ao/report/metrics.h"

#include <algorithm>
#include <cmath>

#include "ao/core/parallel.h"

namespace ao::report {

SsimMap ComputeSsimMap(const Plane& test, const Plane& reference, const SsimSettings& s) {
  AO_CHECK(test.SameSize(reference));
  AO_CHECK(s.windowRadius >= 1 && s.sigma > 0);
  const int r = s.windowRadius;
  const int w = test.width;
  const int h = test.height;
  SsimMap map;
  map.radius = r;
  map.value = Image2D<double>(w, h, 0.0);
  if (w < 2 * r + 1 || h < 2 * r + 1) return map;

  // Wang et al. 2004 §III.C: circular-symmetric Gaussian weights w_i, sum 1. The 2-D kernel is
  // separable: g(dx) g(dy) with g normalised to sum 1 equals the normalised 2-D Gaussian.
  std::vector<double> g(std::size_t(2 * r + 1));
  double gSum = 0;
  for (int k = -r; k <= r; ++k) gSum += g[std::size_t(k + r)] = std::exp(-double(k * k) / (2.0 * s.sigma * s.sigma));
  for (double& v : g) v /= gSum;
  const double c1 = (s.k1 * s.dynamicRange) * (s.k1 * s.dynamicRange);
  const double c2 = (s.k2 * s.dynamicRange) * (s.k2 * s.dynamicRange);

  // One output row per item: vertical weighted sums into five row buffers, then horizontal ones.
  ParallelFor(r, h - r, 4, [&](std::int64_t y0, std::int64_t y1) {
    const std::size_t n = std::size_t(w);
    std::vector<double> vx(n), vy(n), vxx(n), vyy(n), vxy(n);
    for (int y = int(y0); y < int(y1); ++y) {
      std::fill(vx.begin(), vx.end(), 0.0);
      std::fill(vy.begin(), vy.end(), 0.0);
      std::fill(vxx.begin(), vxx.end(), 0.0);
      std::fill(vyy.begin(), vyy.end(), 0.0);
      std::fill(vxy.begin(), vxy.end(), 0.0);
      for (int k = -r; k <= r; ++k) {
        const double gk = g[std::size_t(k + r)];
        for (int x = 0; x < w; ++x) {
          const double a = test(x, y + k);
          const double b = reference(x, y + k);
          vx[std::size_t(x)] += gk * a;
          vy[std::size_t(x)] += gk * b;
          vxx[std::size_t(x)] += gk * (a * a);
          vyy[std::size_t(x)] += gk * (b * b);
          vxy[std::size_t(x)] += gk * (a * b);
        }
      }
      for (int x = r; x < w - r; ++x) {
        double mx = 0, my = 0, exx = 0, eyy = 0, exy = 0;
        for (int k = -r; k <= r; ++k) {
          const double gk = g[std::size_t(k + r)];
          const std::size_t i = std::size_t(x + k);
          mx += gk * vx[i];
          my += gk * vy[i];
          exx += gk * vxx[i];
          eyy += gk * vyy[i];
          exy += gk * vxy[i];
        }
        // Wang et al. 2004 eqs. 14-15 (weighted moments) and eq. 13 (SSIM index). Written so that
        // test == reference gives numerator == denominator bit for bit (2ab == a*a + b*b, etc.).
        const double sxx = exx - mx * mx;
        const double syy = eyy - my * my;
        const double sxy = exy - mx * my;
        const double num = (2.0 * mx * my + c1) * (2.0 * sxy + c2);
        const double den = (mx * mx + my * my + c1) * (sxx + syy + c2);
        map.value(x, y) = num / den;
      }
    }
  });
  return map;
}

double NearestRankPercentile(std::vector<double>& values, double p) {
  AO_CHECK(p > 0 && p <= 100);
  if (values.empty()) return 0.0;
  const double n = double(values.size());
  std::size_t rank = std::size_t(std::ceil(p / 100.0 * n));  // 1-based
  rank = std::clamp<std::size_t>(rank, 1, values.size());
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(rank - 1), values.end());
  return values[rank - 1];
}

ErrorStats ComputeStats(const MetricInputs& in, const Mask& mask, const SsimMap* ssim) {
  AO_CHECK(in.test && in.reference);
  const Plane& t = *in.test;
  const Plane& r = *in.reference;
  AO_CHECK(t.SameSize(r) && mask.SameSize(t));
  AO_CHECK(!in.referenceStdError || in.referenceStdError->SameSize(t));
  AO_CHECK(!in.testStdError || in.testStdError->SameSize(t));
  AO_CHECK(!ssim || ssim->value.SameSize(t));
  ErrorStats st;
  st.hasNoise = in.referenceStdError != nullptr || in.testStdError != nullptr;

  // Sums in raster order in double: deterministic and exact enough (n <= 2^26 terms of <= 1).
  std::vector<double> absErr;
  double sumAbs = 0, sumSq = 0, sum = 0, sumVar = 0, sumVarRef = 0;
  double ssimSum = 0;
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      if (!mask(x, y)) continue;
      const double e = double(t(x, y)) - double(r(x, y));
      const double a = std::abs(e);
      ++st.pixels;
      sum += e;
      sumAbs += a;
      sumSq += e * e;
      absErr.push_back(a);
      if (a > st.maxAbs || st.maxX < 0) {
        st.maxAbs = a;
        st.maxX = x;
        st.maxY = y;
      }
      const double sr = in.referenceStdError ? double((*in.referenceStdError)(x, y)) : 0.0;
      const double stt = in.testStdError ? double((*in.testStdError)(x, y)) : 0.0;
      sumVarRef += sr * sr;
      sumVar += sr * sr + stt * stt;
      if (ssim && ssim->HasWindow(x, y)) {
        ssimSum += ssim->value(x, y);
        ++st.ssimWindows;
      }
    }
  }
  if (st.pixels == 0) return ErrorStats{};
  const double n = double(st.pixels);
  st.mae = sumAbs / n;
  st.mse = sumSq / n;
  st.rmse = std::sqrt(st.mse);
  st.bias = sum / n;
  st.psnrDb = st.mse > 0 ? std::min(kPsnrCapDb, -10.0 * std::log10(st.mse)) : kPsnrCapDb;
  st.p95Abs = NearestRankPercentile(absErr, 95.0);
  st.p99Abs = NearestRankPercentile(absErr, 99.0);
  if (st.ssimWindows > 0) {
    st.hasSsim = true;
    st.ssim = ssimSum / double(st.ssimWindows);
  }
  if (st.hasNoise) {
    // Noise-aware MSE. With truth a_i, reference r_i = a_i + eps_i (E eps_i = 0, Var eps_i =
    // sr_i^2) and a test t_i = b_i + eta_i independent of it (Var eta_i = st_i^2; 0 for HBAO):
    //   E[(t_i - r_i)^2] = (b_i - a_i)^2 + sr_i^2 + st_i^2,
    // so d_i = e_i^2 - sr_i^2 - st_i^2 has E d_i = (b_i - a_i)^2, and mean(d_i) is an unbiased
    // estimate of the MSE of the test's expectation against the truth (0 for two independent
    // estimates of the same image). The noise is independent between pixels (counter-based
    // samples), so Var(mean d) = sum Var(d_i) / n^2, estimated by s_d^2 / n with s_d^2 the sample
    // variance of the d_i (n-1 denominator). Since the d_i have different means, s_d^2 also
    // holds their spread, which makes the estimate conservative (too large, never too small).
    st.noiseAwareMse = (sumSq - sumVar) / n;
    double dev = 0;
    for (int y = 0; y < t.height; ++y) {
      for (int x = 0; x < t.width; ++x) {
        if (!mask(x, y)) continue;
        const double e = double(t(x, y)) - double(r(x, y));
        const double sr = in.referenceStdError ? double((*in.referenceStdError)(x, y)) : 0.0;
        const double stt = in.testStdError ? double((*in.testStdError)(x, y)) : 0.0;
        const double d = e * e - sr * sr - stt * stt - st.noiseAwareMse;
        dev += d * d;
      }
    }
    // One pixel gives no spread estimate: fall back to |d| itself, the only scale available.
    st.noiseAwareMseSe = st.pixels > 1 ? std::sqrt(dev / (n - 1.0) / n) : std::abs(st.noiseAwareMse);
    st.referenceNoiseRms = std::sqrt(sumVarRef / n);
    // Var(mean e) from the noise alone = sum (sr^2 + st^2) / n^2.
    st.biasSe = std::sqrt(sumVar) / n;
  }
  return st;
}

}  // namespace ao::report
