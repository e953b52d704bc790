// Convergence of the Owen-scrambled Sobol estimator against closed forms: RMSE over many pixels
// vs N = 16..4096 falls at least as fast as N^-0.7; independent random points do measurably worse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ao/core/constants.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

// Least-squares slope of log(rmse) against log(n).
double Slope(const std::vector<double>& n, const std::vector<double>& rmse) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = double(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(rmse[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

// Wall at x = 0 on the floor x >= 0, R = 1, cosine weighting: the occluded set is a half-cap, its
// boundary a curve in both sample dimensions (a genuinely 2-D discontinuity, where scrambled nets
// give RMSE ~ N^-3/4; Owen 1997). 32x24 pixels: the RMSE over ~300 pixels is known to ~4%.
struct Curve {
  std::vector<double> n, rmse;
};
Curve Measure(SamplerKind sampler) {
  Scene s;
  s.source = "test:wall";
  Mesh floor;
  test::AddQuad(floor, {0, 0, 3}, {3, 0, 3}, {3, 0, -3}, {0, 0, -3}, 6);
  test::AddMesh(s, std::move(floor));
  Mesh wall;
  test::AddQuad(wall, {0, 0, 3}, {0, 0, -3}, {0, 3, -3}, {0, 3, 3}, 6);
  test::AddMesh(s, std::move(wall));
  const Camera cam = test::LookCamera({2.2, 2.4, 0.3}, {0.7, 0.0, 0.0}, 32, 24, 60.0);
  Curve c;
  for (std::int64_t n : {16, 64, 256, 1024, 4096}) {
    ReferenceSettings rs;
    rs.definition.weighting = Weighting::kCosine;
    rs.definition.radiusWorld = 1.0;
    rs.spp = n;
    rs.batchSpp = 256;
    rs.sampler = sampler;
    rs.seed = 977;
    const auto run = test::RunReference(s, cam, rs);
    const auto cmp = test::Compare(run, [](const PrimaryHit& h) -> std::optional<test::Truth> {
      const double x = h.position.x;
      if (h.instance != 0 || x < 0.05 || x > 1.5 || std::abs(h.position.z) > 1.5) return std::nullopt;
      const double k = std::min(x, 1.0);
      return test::Truth{1.0 - (std::acos(k) - k * std::sqrt(1 - k * k)) / kPi};
    });
    EXPECT_GT(cmp.pixels, 200);
    c.n.push_back(double(n));
    c.rmse.push_back(cmp.rmse);
    std::printf("%s N=%5lld rmse %.3e\n", sampler == SamplerKind::kOwenSobol ? "owen-sobol " : "independent",
                static_cast<long long>(n), cmp.rmse);
  }
  return c;
}

TEST(Convergence, OwenSobolBeatsNToTheMinus07AndIndependentSampling) {
  const Curve sobol = Measure(SamplerKind::kOwenSobol);
  const Curve indep = Measure(SamplerKind::kIndependent);
  const double ss = Slope(sobol.n, sobol.rmse), si = Slope(indep.n, indep.rmse);
  std::printf("slopes: owen-sobol %.3f, independent %.3f\n", ss, si);
  EXPECT_LE(ss, -0.7);
  // Independent points converge as N^-1/2 (slope -0.5 +- ~0.03 from the 4% RMSE noise): "measurably
  // worse" = a slope shallower than -0.6 and, at N = 4096, an RMSE at least twice Sobol's (the rates
  // predict a ratio of about (4096/8)^(1/4) ~ 4.8 with 8 replicates of 512 points).
  EXPECT_GT(si, -0.6);
  EXPECT_GT(indep.rmse.back(), 2.0 * sobol.rmse.back());
}

}  // namespace
}  // namespace ao
