// Test helper: G-buffer + reference for an ao::Scene, and per-pixel comparison with a closed form.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"

namespace ao::test {

struct RefRun {
  PrimaryHits hits;
  ReferenceResult ref;
};

inline RefRun RunReference(const Scene& scene, const Camera& cam, const ReferenceSettings& s,
                           const EffectsSpec& fx = EffectsSpec{}) {
  RayScene rs(scene, fx, ViewFrameCentre(scene, cam));
  RefRun out;
  RenderGBuffer(rs, cam, GBufferOptions{}, &out.hits);
  out.ref = ComputeReference(rs, out.hits, cam, s);
  return out;
}

// Truth for one pixel's primary hit: nullopt to skip the pixel; else {value, allowance}
// (the allowance bounds a known deterministic deviation, e.g. tessellation).
struct Truth {
  double accessibility;
  double allowance = 0.0;
};
using TruthFn = std::function<std::optional<Truth>(const PrimaryHit&)>;

// Floor pixels (instance 0) whose AO reach stays on planes of half-size 3: |x|, |z| <= 1.5 with
// R <= 1.3 (a ray reaching the ceiling within R travels sqrt(R^2 - h^2) < R sideways), so no
// tessellation allowance; their truth is `value`.
inline std::optional<Truth> OnFloorNearCentre(const PrimaryHit& h, double value) {
  if (h.instance != 0 || std::abs(h.position.x) > 1.5 || std::abs(h.position.z) > 1.5) return std::nullopt;
  return Truth{value};
}

struct Comparison {
  int pixels = 0;
  double meanError = 0.0;   // mean of (A - truth) over compared pixels
  double meanStderr = 0.0;  // standard error of that mean: sqrt(sum se^2) / pixels
  double meanAllowance = 0.0;
  double meanZ2 = 0.0;  // mean of ((A - truth)/se)^2 over pixels with se > 0
  double rmse = 0.0;
};

inline Comparison Compare(const RefRun& run, const TruthFn& truth) {
  Comparison c;
  double se2 = 0.0, z2 = 0.0, sq = 0.0;
  int zn = 0;
  for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
    const PrimaryHit& h = run.hits.hits[i];
    if (h.IsSky()) continue;
    const std::optional<Truth> t = truth(h);
    if (!t) continue;
    const double a = run.ref.image.accessibility.data[i];
    const double se = run.ref.image.stdError.data[i];
    const double e = a - t->accessibility;
    ++c.pixels;
    c.meanError += e;
    se2 += se * se;
    sq += e * e;
    c.meanAllowance += t->allowance;
    if (se > 0.0) {
      z2 += (e / se) * (e / se);
      ++zn;
    }
  }
  if (c.pixels == 0) return c;
  c.meanError /= c.pixels;
  c.meanAllowance /= c.pixels;
  c.meanStderr = std::sqrt(se2) / c.pixels;
  c.meanZ2 = zn > 0 ? z2 / zn : 0.0;
  c.rmse = std::sqrt(sq / c.pixels);
  return c;
}

// The closed-form check: the image-mean error within 4 of its standard errors plus the allowance
// (4 sigma: a false failure has probability ~6e-5 for a correct estimator), and the error bars
// honest: per-pixel (error/stderr)^2 averages nu/(nu-2) = 1.4 for a t statistic with nu = K-1 = 7
// degrees of freedom (normal replicate means); the upper bound 2.6 leaves room for the t tails over
// ~10^3 pixels (sd of the mean ~0.1) and catches a stderr too small by sqrt(K) (z^2 ~ 11). The lower
// bound is 0.3, not ~1.2: when the integrand is a step in one sample dimension only (parallel plane,
// uniform), each stratified replicate mean takes just two neighbouring values, a light-tailed
// distribution whose t statistic averages ~0.5 (observed); 0.3 still catches a stderr too large by
// sqrt(K) (z^2 ~ 0.17).
inline void ExpectMatches(const Comparison& c, const char* what, int minPixels = 200) {
  ASSERT_GE(c.pixels, minPixels) << what << ": too few pixels compared";
  std::printf("%-28s %5d px  mean err %+.2e  stderr of mean %.2e  allowance %.1e  mean z^2 %.2f\n", what, c.pixels,
              c.meanError, c.meanStderr, c.meanAllowance, c.meanZ2);
  EXPECT_LE(std::abs(c.meanError), 4.0 * c.meanStderr + c.meanAllowance)
      << what << ": mean error " << c.meanError << ", stderr of the mean " << c.meanStderr << ", allowance "
      << c.meanAllowance << " over " << c.pixels << " pixels";
  EXPECT_GT(c.meanZ2, 0.3) << what << ": error bars too wide (mean z^2 " << c.meanZ2 << ")";
  EXPECT_LT(c.meanZ2, 2.6) << what << ": error bars too narrow (mean z^2 " << c.meanZ2 << ")";
}

}  // namespace ao::test
