// The AO reference: Monte Carlo hemisphere occlusion (DESIGN.md §1) over hash-based Owen-scrambled
// Sobol points (Burley 2020), K independent replicates per pixel for the error bars, adaptive rounds.
#include "ao/reference/reference.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ao/core/constants.h"
#include "ao/core/error.h"
#include "ao/core/parallel.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/core/sampling.h"
#include "ao/core/statistics.h"
#include "denormals.h"
#include "raw_rays.h"
#include "ray_scene_impl.h"

namespace ao {

namespace {

constexpr int kMaxReplicates = 64;
constexpr std::int64_t kPixelGrain = 16;  // pixels per ParallelFor chunk (fixed: results never depend on it)

// Per-pixel sampling state. Adaptive runs have two stages (see "Adaptive stopping" below): a pilot
// on replicates [0, K) that decides the sample count, then the estimate on fresh replicates
// [K, 2K) with that count; fixed-count runs have only the first stage.
struct PixelState {
  std::int64_t perReplicate = 0;       // samples taken by each replicate of the current stage
  std::int64_t finalPerReplicate = 0;  // the final stage's count per replicate (0: still piloting)
  std::int64_t pilotSamples = 0;       // samples the pilot took (all replicates)
  double pilotAccessibility = 1.0;     // the pilot's estimate, kept while the final stage is empty
  double pilotStdError = 0.0;
  bool finalStage = false;
  bool done = false;
  bool converged = false;
};

// Orthonormal basis around a unit normal (Duff et al., "Building an Orthonormal Basis, Revisited",
// JCGT 6(1), 2017, listing 3): branch-free apart from the sign, no normalisation.
void Basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  const double sign = n.z >= 0.0 ? 1.0 : -1.0;  // not copysign: -0 and +0 (winding) give one frame
  const double a = -1.0 / (sign + n.z);
  const double c = n.x * n.y * a;
  t = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = glm::dvec3(c, sign + n.y * n.y * a, -n.y);
}

// sin and cos of 2 pi u for u in [0,1), branch-free and inlinable (libm's sincosf was ~6% of the
// reference's time): the quarter turn q = floor(4u) is applied by a rotation, the remainder as
// t = (4u - q - 1/2) pi/2 in [-pi/4, pi/4] through Taylor series to degree 9 (sin) and 10 (cos),
// whose truncation error (<= (pi/4)^11/11! ~ 2e-9) is far below float rounding, and
// sin(t + pi/4) = (sin t + cos t)/sqrt 2, cos(t + pi/4) = (cos t - sin t)/sqrt 2.
inline void SinCosTurns(float u, float& sinOut, float& cosOut) {
  const float u4 = 4.0f * u;
  const int q = std::min(int(u4), 3);
  const float t = (u4 - float(q) - 0.5f) * 1.57079632679489662f;
  const float t2 = t * t;
  const float st = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
  const float ct =
      1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800)))));
  constexpr float kInvSqrt2 = 0.70710678118654752f;
  const float s0 = (st + ct) * kInvSqrt2, c0 = (ct - st) * kInvSqrt2;  // angle within the quarter turn
  // Selects instead of a table lookup, so that loops over samples vectorise.
  sinOut = q == 0 ? s0 : q == 1 ? c0 : q == 2 ? -s0 : -c0;
  cosOut = q == 0 ? c0 : q == 1 ? -s0 : q == 2 ? -c0 : s0;
}

// ReverseBits32 by shifts and masks only, which SSE2 vectorises (it has no byte shuffle); the same
// function. The five swaps commute; the byte swap is not next to the half swap so that GCC does
// not fold the two into a scalar-only bswap.
inline std::uint32_t Reverse(std::uint32_t x) {
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  return (x >> 16) | (x << 16);
}

// y -> rev(SobolSample(rev(y), 1)), one lookup per byte of y. The map is linear over GF(2) (a
// matrix product between two bit reversals), so it is the XOR of its values on the bytes of y.
struct SobolDim1Table {
  std::uint32_t t[4][256];
  std::uint32_t Apply(std::uint32_t y) const {
    return t[0][y & 0xffu] ^ t[1][(y >> 8) & 0xffu] ^ t[2][(y >> 16) & 0xffu] ^ t[3][y >> 24];
  }
};
const SobolDim1Table& ReversedSobolDim1() {
  static const SobolDim1Table table = [] {
    SobolDim1Table out{};
    for (unsigned byte = 0; byte < 4; ++byte)
      for (std::uint32_t v = 0; v < 256; ++v)
        out.t[byte][v] = ReverseBits32(SobolSample(ReverseBits32(v << (8 * byte)), 1));
    return out;
  }();
  return table;
}

constexpr int kBlock = 64;  // samples per structure-of-arrays block (one pixel's replicate at 512 spp)

// Dimension 2 of a sample (the falloff's random distance), padded as in Burley 2020 §4: its own
// shuffle of the index and its own scramble, i.e. an independent 1-D stratified sequence.
inline std::uint32_t PaddedDim2(std::uint32_t reversedIndex, std::uint32_t shuffleSeed, std::uint32_t dimSeed) {
  return OwenSobolDim0(Reverse(LaineKarrasPermutation(reversedIndex, shuffleSeed)), dimSeed);
}

// The block loops below are compiled for AVX-512, AVX2 and the baseline (SSE2) and picked at run
// time (GCC function multiversioning): 16 lanes instead of 4 for the scrambles and the direction
// maths. The results are bit-identical on every version: integer operations, and float ones
// without contraction (-ffp-contract=off) or reassociation, with IEEE square roots.
#define AO_SAMPLE_CLONES [[gnu::target_clones("avx512f", "avx2", "default")]]

// Owen-scrambled Sobol dimensions 0 (c) and 1 (a) of samples jb .. jb + m of one sequence, and the
// padded dimension 2 (g) when `dim2`: OwenSobolSample's operations, as loops over the block.
AO_SAMPLE_CLONES void OwenSobolBlock(std::uint32_t jb, int m, std::uint32_t seed, std::uint32_t seed0,
                                     std::uint32_t seed1, std::uint32_t seed2, std::uint32_t seed3, bool dim2,
                                     const SobolDim1Table& table, std::uint32_t* a, std::uint32_t* c,
                                     std::uint32_t* g) {
  // y = LK(rev(j)) is the bit-reversed shuffled index: idx = rev(y) (Burley 2020, listing 5).
  for (int e = 0; e < m; ++e) {
    const std::uint32_t y = LaineKarrasPermutation(Reverse(jb + std::uint32_t(e)), seed);
    a[e] = y;
    c[e] = Reverse(LaineKarrasPermutation(Reverse(y), seed0));  // OwenSobolDim0(idx, seed0)
  }
  for (int e = 0; e < m; ++e) a[e] = table.Apply(a[e]);  // rev(Sobol_1(idx)), table lookups
  for (int e = 0; e < m; ++e) a[e] = Reverse(LaineKarrasPermutation(a[e], seed1));
  if (dim2)
    for (int e = 0; e < m; ++e) g[e] = PaddedDim2(Reverse(jb + std::uint32_t(e)), seed2, seed3);
}

// Cone sampling for block entries [0, m): cos(theta) from the fixed-point dimension 0 in c
// (uniform in solid angle: cos(theta) uniform in [cos alpha, 1], k = 1 - cos alpha; cosine-weighted
// (Malley): sin^2(theta) uniform in [0, sin^2 alpha], k = sin^2 alpha), then sin(theta) and the
// direction in the frame f = (t, b, n) (9 floats) with phi from dimension 1 in a.
AO_SAMPLE_CLONES void DirectionBlock(const std::uint32_t* c, const std::uint32_t* a, int m, bool uniform, float k,
                                     const float* f, float* cosTh, float* ox, float* oy, float* oz) {
  if (uniform) {
    for (int e = 0; e < m; ++e) cosTh[e] = 1.0f - ToUnitFloat(c[e]) * k;
  } else {
    for (int e = 0; e < m; ++e) cosTh[e] = std::sqrt(std::max(0.0f, 1.0f - ToUnitFloat(c[e]) * k));
  }
  const float tx = f[0], ty = f[1], tz = f[2], bx = f[3], by = f[4], bz = f[5], nx = f[6], ny = f[7], nz = f[8];
  for (int e = 0; e < m; ++e) {
    const float cosTheta = cosTh[e];
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    float sinPhi, cosPhi;
    SinCosTurns(ToUnitFloat(a[e]), sinPhi, cosPhi);
    const float p = sinTheta * cosPhi, q = sinTheta * sinPhi;
    ox[e] = p * tx + q * bx + cosTheta * nx;
    oy[e] = p * ty + q * by + cosTheta * ny;
    oz[e] = p * tz + q * bz + cosTheta * nz;
  }
}

class Sampler {
 public:
  Sampler(const RayScene::Impl& impl, const ReferenceSettings& s) : impl_(impl), s_(s) {
    const AoDefinition& d = s.definition;
    cosCone_ = std::cos(d.coneHalfAngleRad);
    sin2Cone_ = std::sin(d.coneHalfAngleRad) * std::sin(d.coneHalfAngleRad);
    if (d.coneHalfAngleRad >= 0.5 * kPi) {  // exact hemisphere, no rounding of cos(pi/2)
      cosCone_ = 0.0;
      sin2Cone_ = 1.0;
    }
    sinBias_ = std::sin(d.angleBiasRad);
    finite_ = std::isfinite(d.radiusWorld);
    radiusLocal_ = finite_ ? d.radiusWorld * impl.frameScale : std::numeric_limits<double>::infinity();
    tfar_ = finite_ ? float(radiusLocal_) : std::numeric_limits<float>::infinity();
    const bool falloff = finite_ && d.falloff.kind != Falloff::Kind::kNone;
    needDistance_ = falloff && s.falloffQuery == FalloffQuery::kIntersect;
    randomDistance_ = falloff && s.falloffQuery == FalloffQuery::kOcclusion;
    uniform_ = d.weighting == Weighting::kUniform;
    shading_ = d.normals == NormalSource::kShading;
    oneMinusCosCone_ = float(1.0 - cosCone_);
    sin2ConeF_ = float(sin2Cone_);
    sinBiasF_ = float(sinBias_);
  }

  // Cone sampling for block entries [0, m) (DirectionBlock) in the frame (tf, bf, nf).
  void Directions(const std::uint32_t* c, const std::uint32_t* a, int m, const glm::vec3& tf, const glm::vec3& bf,
                  const glm::vec3& nf, float* cosTh, float* ox, float* oy, float* oz) const {
    const float frame[9] = {tf.x, tf.y, tf.z, bf.x, bf.y, bf.z, nf.x, nf.y, nf.z};
    DirectionBlock(c, a, m, uniform_, uniform_ ? oneMinusCosCone_ : sin2ConeF_, frame, cosTh, ox, oy, oz);
  }

  // Random far distance of the falloff as an occlusion query: with S = W^-1(u) for u uniform,
  // P(S > s) = W(s), so E[[t <= R S]] = W(t/R) -- the same expectation as the sample value
  // W(t/R) [t <= R] of the intersection query, at the cost of an occlusion ray.
  float RandomFar(std::uint32_t fixedPoint) const {
    const float u = ToUnitFloat(fixedPoint);
    switch (s_.definition.falloff.kind) {
      case Falloff::Kind::kQuadratic:
        return tfar_ * std::sqrt(u);  // W = 1 - s^2: s = sqrt(1 - u') ~ sqrt(u)
      case Falloff::Kind::kLinear:
        return tfar_ * u;  // W = 1 - s
      case Falloff::Kind::kPower:
        return tfar_ * float(std::pow(double(u), 1.0 / s_.definition.falloff.power));
      case Falloff::Kind::kNone:
        break;
    }
    return tfar_;
  }

  // Adds `count` samples (indices first.. of replicates replicateBase + [0, K)) to `sums`;
  // returns rays traced.
  std::int64_t Run(const PrimaryHit& hit, std::uint64_t pixelIndex, int replicateBase, std::int64_t first,
                   std::int64_t count, double* sums) const {
    return Generate(
        hit, pixelIndex, replicateBase, first, count,
        [&](const float* dx, const float* dy, const float* dz, const float* far, int lanes, const int* laneReplicate) {
          Trace(hit, dx, dy, dz, far, lanes, laneReplicate, sums);
        },
        [&](int r) { sums[r] += 1.0; });
  }

  // The directions Run traces, in the same packets, handed to `sink(dx, dy, dz, far, lanes,
  // replicate)`; samples that score as occluded without a ray (below the geometric plane with
  // shading normals) go to `blocked(replicate)`. Structure of arrays, kBlock samples of one
  // replicate at a time: the integer scrambles and the direction maths run as loops the compiler
  // vectorises; only the Sobol table lookups and the packing into packets stay scalar. Same
  // operations in the same order as the per-sample form (OwenSobolSample, then the cone formulas).
  template <class Sink, class Blocked>
  std::int64_t Generate(const PrimaryHit& hit, std::uint64_t pixelIndex, int replicateBase, std::int64_t first,
                        std::int64_t count, Sink&& sink, Blocked&& blocked) const {
    const glm::dvec3 n = shading_ ? hit.shadingNormal : hit.geometricNormal;
    glm::dvec3 t, b;
    Basis(n, t, b);
    const glm::vec3 tf(t), bf(b), nf(n), ng(hit.geometricNormal);
    const SobolDim1Table& table = ReversedSobolDim1();
    std::int64_t rays = 0;
    int lanes = 0;
    int laneReplicate[16];
    float dx[16], dy[16], dz[16], far[16];
    alignas(64) std::uint32_t a[kBlock], c[kBlock], g[kBlock];
    alignas(64) float ox[kBlock], oy[kBlock], oz[kBlock], cosTh[kBlock];
    for (int r = 0; r < s_.replicates; ++r) {
      const std::uint32_t seed = SequenceSeed(s_.seed, pixelIndex, std::uint32_t(replicateBase + r));
      const std::uint32_t seed0 = DimensionSeed(seed, 0), seed1 = DimensionSeed(seed, 1);
      const std::uint32_t seed2 = DimensionSeed(seed, 2), seed3 = DimensionSeed(seed, 3);
      for (std::int64_t j0 = first; j0 < first + count; j0 += kBlock) {
        const int m = int(std::min<std::int64_t>(kBlock, first + count - j0));
        if (s_.sampler == SamplerKind::kOwenSobol) {
          // j < 2^31 (ReferenceSettings::Validate)
          OwenSobolBlock(std::uint32_t(j0), m, seed, seed0, seed1, seed2, seed3, randomDistance_, table, a, c, g);
        } else {
          for (int e = 0; e < m; ++e) {
            c[e] = std::uint32_t(HashTuple(seed, std::uint64_t(j0 + e), 0));
            a[e] = std::uint32_t(HashTuple(seed, std::uint64_t(j0 + e), 1));
            g[e] = std::uint32_t(HashTuple(seed, std::uint64_t(j0 + e), 2));
          }
        }
        Directions(c, a, m, tf, bf, nf, cosTh, ox, oy, oz);  // c: dimension 0 (theta), a: dimension 1 (phi)
        for (int e = 0; e < m; ++e) {
          if (cosTh[e] < sinBiasF_) continue;  // theta > pi/2 - beta: counts as open (value 0)
          // Shading normals: a direction below the geometric tangent plane enters the surface it
          // leaves, which blocks it at distance 0 (value W(0) = 1) -- decided here, not by a ray,
          // because the ray would pass its own triangle (RejectOwnPrimitive) and see behind it.
          if (shading_ && ox[e] * ng.x + oy[e] * ng.y + oz[e] * ng.z <= 0.0f) {
            blocked(r);
            continue;
          }
          dx[lanes] = ox[e];
          dy[lanes] = oy[e];
          dz[lanes] = oz[e];
          far[lanes] = randomDistance_ ? RandomFar(g[e]) : tfar_;
          laneReplicate[lanes] = r;
          if (++lanes == 16) {
            sink(dx, dy, dz, far, lanes, laneReplicate);
            rays += lanes;
            lanes = 0;
          }
        }
      }
    }
    if (lanes > 0) {
      sink(dx, dy, dz, far, lanes, laneReplicate);
      rays += lanes;
    }
    return rays;
  }

  bool UsesIntersection() const { return needDistance_; }

 private:
  void Trace(const PrimaryHit& hit, const float* dx, const float* dy, const float* dz, const float* far, int lanes,
             const int* laneReplicate, double* sums) const {
    const glm::vec3& org = hit.aoOrigin;
    alignas(64) int valid[16];
    RayContext ctx;
    InitAoContext(ctx, hit.instance, hit.primitive);
    if (!needDistance_) {
      alignas(64) RTCRay16 ray;
      FillRays(ray, org, dx, dy, dz, far, lanes, valid);
      rtcOccluded16(valid, impl_.top, &ctx.embree, &ray);
      for (int i = 0; i < lanes; ++i)
        if (ray.tfar[i] == -std::numeric_limits<float>::infinity()) sums[laneReplicate[i]] += 1.0;
      return;
    }
    alignas(64) RTCRayHit16 rh;
    FillRays(rh.ray, org, dx, dy, dz, far, lanes, valid);
    for (int i = 0; i < 16; ++i) {
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_.top, &ctx.embree, &rh);
    for (int i = 0; i < lanes; ++i) {
      if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
      const double sNorm = std::clamp(double(rh.ray.tfar[i]) / radiusLocal_, 0.0, 1.0);
      sums[laneReplicate[i]] += std::clamp(s_.definition.falloff.Eval(sNorm), 0.0, 1.0);
    }
  }

  static void FillRays(RTCRay16& ray, const glm::vec3& org, const float* dx, const float* dy, const float* dz,
                       const float* far, int lanes, int* valid) {
    for (int i = 0; i < 16; ++i) {
      const bool on = i < lanes;
      valid[i] = on ? -1 : 0;
      ray.org_x[i] = org.x;
      ray.org_y[i] = org.y;
      ray.org_z[i] = org.z;
      ray.dir_x[i] = on ? dx[i] : 0.0f;
      ray.dir_y[i] = on ? dy[i] : 0.0f;
      ray.dir_z[i] = on ? dz[i] : 1.0f;
      ray.tnear[i] = 0.0f;
      ray.tfar[i] = on ? far[i] : 0.0f;
      ray.time[i] = 0.0f;
      ray.mask[i] = 0xffffffffu;
      ray.id[i] = unsigned(i);
      ray.flags[i] = 0;
    }
  }

  const RayScene::Impl& impl_;
  const ReferenceSettings& s_;
  double cosCone_ = 0.0, sin2Cone_ = 1.0, sinBias_ = 0.0, radiusLocal_ = 0.0;
  float tfar_ = 0.0f, oneMinusCosCone_ = 1.0f, sin2ConeF_ = 1.0f, sinBiasF_ = 0.0f;
  bool finite_ = false, needDistance_ = false, randomDistance_ = false, uniform_ = true, shading_ = false;
};

struct Estimate {
  double accessibility;
  double stdError;
};

// Mean of the replicate means and its standard error from their spread (independent scrambles:
// the K replicate means are i.i.d., so var(mean) = var(replicate mean)/K, estimated unbiasedly).
Estimate Estimate_(const double* sums, int k, std::int64_t perReplicate) {
  if (perReplicate == 0) return {1.0, 0.0};
  double mean = 0.0;
  for (int r = 0; r < k; ++r) mean += sums[r] / double(perReplicate);
  mean /= k;
  double ss = 0.0;
  for (int r = 0; r < k; ++r) {
    const double d = sums[r] / double(perReplicate) - mean;
    ss += d * d;
  }
  const double se = std::sqrt(ss / (double(k) * double(k - 1)));
  return {std::clamp(1.0 - mean, 0.0, 1.0), se};
}

std::int64_t RoundUp(std::int64_t v, std::int64_t m) { return (v + m - 1) / m * m; }

// Adaptive stopping (stderrTarget T > 0), two stages per pixel:
// 1. Pilot: rounds of batchSpp samples on replicates [0, K) until its standard error s <= sqrt(2)
//    c_K T (after at least EffectiveMinSpp() samples), or until the cap. A pilot whose replicates
//    show no variation at all (every sample hit, or every one missed) continues to FloorSpp()
//    instead: only then is its estimate final (see FloorSpp).
// 2. Final: the same number of samples on fresh, independent scrambles [K, 2K). The pixel's
//    estimate is the mean of both stages; its standard error is the final stage's alone, divided
//    by sqrt(2). The final stage's count depends only on the pilot, so its spread is an honest
//    K-replicate estimate (Student's t, K - 1 degrees of freedom), which the pilot's is not:
//    stopping on the pilot's own spread selects pilots whose spread happens to be small (with the
//    old one-stage rule, 80% of pixels were within 2 claimed standard errors where the t
//    distribution predicts 91%). The pilot's mean, though, is nearly independent of its spread
//    (exactly so for normal replicate means), so it still adds its samples to the estimate; the
//    bias that data-dependent stopping can give it is measured by the statistical tests
//    (adaptive_test.cpp: below 0.1 T).
// c_K = sqrt(chi2_{K-1}(0.05) / (K - 1)): the pilot stops where the one-sided 95% upper confidence
// bound of its true standard error is <= sqrt(2) T, so the two stages' mean (twice the samples)
// meets the target in ~95% of pixels (the pilot's first-passage selection lowers this a little;
// the tests measure it). sqrt(2) c_8 = 0.787.
double PilotStopFactor(int k) {
  const double nu = k - 1;
  return std::sqrt(2.0 * ChiSquareQuantile(nu, 0.05) / nu);
}

// Shared by the image and the single-pixel path so both give identical values.
struct RoundRule {
  std::int64_t sppCap;    // per stage
  std::int64_t minSpp;    // pilot minimum
  std::int64_t floorSpp;  // pilot minimum when it shows no variation
  double stopFactor;      // c_K
};

// One round for one pixel: the next batch of its current stage, then the stopping rule.
std::int64_t AdvancePixel(const Sampler& sampler, const ReferenceSettings& s, const RoundRule& rule,
                          const PrimaryHit& hit, std::uint64_t pixelIndex, PixelState& st, double* sums) {
  const int k = s.replicates;
  const bool adaptive = s.stderrTarget > 0.0;
  if (st.finalStage) {
    const std::int64_t add = std::min<std::int64_t>(s.batchSpp / k, st.finalPerReplicate - st.perReplicate);
    const std::int64_t rays = sampler.Run(hit, pixelIndex, k, st.perReplicate, add, sums);
    st.perReplicate += add;
    if (st.perReplicate >= st.finalPerReplicate) st.done = st.converged = true;
    return rays;
  }
  const std::int64_t have = st.perReplicate * k;
  const std::int64_t add = std::min<std::int64_t>(s.batchSpp, rule.sppCap - have) / k;
  const std::int64_t rays = sampler.Run(hit, pixelIndex, 0, st.perReplicate, add, sums);
  st.perReplicate += add;
  const std::int64_t n = st.perReplicate * k;
  if (adaptive && n >= rule.minSpp) {
    const Estimate e = Estimate_(sums, k, st.perReplicate);
    if (e.stdError == 0.0) {
      if (n >= rule.floorSpp) st.done = st.converged = true;  // no variation in FloorSpp samples
    } else if (e.stdError <= rule.stopFactor * s.stderrTarget) {
      st.pilotSamples = n;
      st.pilotAccessibility = e.accessibility;
      st.pilotStdError = e.stdError;
      st.finalStage = true;
      st.finalPerReplicate = st.perReplicate;
      st.perReplicate = 0;
      std::fill(sums, sums + k, 0.0);
      return rays;
    }
  }
  if (n >= rule.sppCap) st.done = true;
  return rays;
}

// The pixel's reported estimate (see "Adaptive stopping"): the pilot's alone while the final stage
// has no samples (a time budget ended the run, or the pilot ended the pixel); else both stages
// weighted by their sample counts, with the final stage's spread for both when it is complete
// (equal counts: SE = s_final / sqrt 2) and each stage's own spread after a time budget.
Estimate PixelResult(const PixelState& st, const double* sums, int k) {
  if (!st.finalStage) return Estimate_(sums, k, st.perReplicate);
  if (st.perReplicate == 0) return {st.pilotAccessibility, st.pilotStdError};
  const Estimate f = Estimate_(sums, k, st.perReplicate);
  const double nFinal = double(st.perReplicate * k), nPilot = double(st.pilotSamples);
  const double wf = nFinal / (nFinal + nPilot), wp = 1.0 - wf;
  const double a = wp * st.pilotAccessibility + wf * f.accessibility;
  const double pilotSe = st.perReplicate >= st.finalPerReplicate ? f.stdError : st.pilotStdError;
  return {std::clamp(a, 0.0, 1.0), std::sqrt(wp * wp * pilotSe * pilotSe + wf * wf * f.stdError * f.stdError)};
}

// Samples behind a pixel's reported estimate.
std::int64_t PixelSamples(const PixelState& st, int k) { return st.perReplicate * k + st.pilotSamples; }

// The sample-sequence index of pixel i of a w x h image traced with seedGuardBand g: the inner
// pixel's index in the unwidened (w - 2g) x (h - 2g) image, and past all of those for band pixels.
std::uint64_t SequenceIndex(int g, int w, int h, std::size_t i) {
  if (g == 0) return std::uint64_t(i);
  const auto wi = std::size_t(w);
  const int x = int(i % wi), y = int(i / wi);
  const int w0 = w - 2 * g, h0 = h - 2 * g;
  if (x >= g && y >= g && x < g + w0 && y < g + h0)
    return std::uint64_t(y - g) * std::uint64_t(w0) + std::uint64_t(x - g);
  return std::uint64_t(w0) * std::uint64_t(h0) + std::uint64_t(i);
}

RoundRule MakeRule(const ReferenceSettings& s) {
  return {RoundUp(s.spp, s.replicates), s.EffectiveMinSpp(), s.FloorSpp(), PilotStopFactor(s.replicates)};
}

}  // namespace

void ReferenceSettings::Validate() const {
  definition.Validate();
  if (replicates < 2 || replicates > kMaxReplicates)
    throw Error(fmt::format("reference: replicates {} must be in [2, {}]", replicates, kMaxReplicates));
  if (batchSpp < replicates || batchSpp % replicates != 0)
    throw Error(
        fmt::format("reference: batch {} must be a positive multiple of the replicates ({})", batchSpp, replicates));
  if (spp < 1 || spp >= (std::int64_t(1) << 31))
    throw Error(fmt::format("reference: spp {} must be in [1, 2^31)", spp));
  if (!(stderrTarget >= 0.0) || !std::isfinite(stderrTarget))
    throw Error(fmt::format("reference: stderr_target {} must be >= 0 and finite", stderrTarget));
  if (!(timeBudgetS >= 0.0) || !std::isfinite(timeBudgetS))
    throw Error(fmt::format("reference: time_budget {} s must be >= 0 and finite", timeBudgetS));
  if (minSpp < 0) throw Error(fmt::format("reference: min_spp {} must be >= 0", minSpp));
  if (seedGuardBand < 0) throw Error(fmt::format("reference: seed guard band {} must be >= 0", seedGuardBand));
}

std::int64_t ReferenceSettings::EffectiveMinSpp() const { return RoundUp(minSpp > 0 ? minSpp : batchSpp, replicates); }

// Why 2.15/target: a pilot whose rays all miss (or all hit) reports stderr 0 and would stop at
// once. With n independent samples, an occluder covering a fraction p of the (weighted) hemisphere
// is missed by all of them with probability (1-p)^n <= 1% as soon as p >= ln(100)/n = 4.6/n; below
// that, the pixel's true standard error is at most sqrt(p/n) <= sqrt(4.6)/n = 2.15/n (sample
// values lie in [0,1]). So n >= 2.15/target keeps such a false stop within the target in 99% of
// cases; stratified (Owen-scrambled) points miss small occluders less often, so this is
// conservative. Only pixels without variation pay it; the others stop by their spread.
std::int64_t ReferenceSettings::FloorSpp() const {
  if (!(stderrTarget > 0.0)) return EffectiveMinSpp();
  const double n = std::ceil(2.15 / stderrTarget);
  const std::int64_t derived = n < 1e12 ? std::int64_t(n) : std::int64_t(1e12);
  return std::max(EffectiveMinSpp(), RoundUp(derived, batchSpp));
}

namespace {

// The round log's entry: RMS standard error and mean samples of every non-sky pixel's estimate as
// it stands, summed per fixed chunk and then in chunk order (the same value for any thread count).
ReferenceStats::Round RoundSummary(const std::vector<PixelState>& state, const std::vector<double>& sums,
                                   const PrimaryHits& hits, int k, double timeMs, std::int64_t rays) {
  const auto count = std::int64_t(state.size());
  constexpr std::int64_t kGrain = 4096;
  const std::int64_t chunks = ChunkCount(0, count, kGrain);
  std::vector<double> var(std::size_t(chunks), 0.0), spp(std::size_t(chunks), 0.0);
  std::vector<std::int64_t> lit(std::size_t(chunks), 0);
  ParallelFor(0, count, kGrain, [&](std::int64_t b, std::int64_t e) {
    double v = 0.0, n = 0.0;
    std::int64_t l = 0;
    for (std::int64_t i = b; i < e; ++i) {
      if (hits.hits[std::size_t(i)].IsSky()) continue;
      const PixelState& ps = state[std::size_t(i)];
      const Estimate est = PixelResult(ps, &sums[std::size_t(i) * std::size_t(k)], k);
      v += est.stdError * est.stdError;
      n += double(PixelSamples(ps, k));
      ++l;
    }
    const auto c = std::size_t(b / kGrain);
    var[c] = v;
    spp[c] = n;
    lit[c] = l;
  });
  double v = 0.0, n = 0.0;
  std::int64_t l = 0;
  for (std::size_t c = 0; c < var.size(); ++c) {
    v += var[c];
    n += spp[c];
    l += lit[c];
  }
  ReferenceStats::Round r;
  r.timeMs = timeMs;
  r.raysTraced = rays;
  if (l > 0) {
    r.rmsStderr = std::sqrt(v / double(l));
    r.meanSpp = n / double(l);
  }
  return r;
}

}  // namespace

double EstimateReferenceBytes(int width, int height, const ReferenceSettings& settings) {
  const double pixels = double(width) * double(height);
  const double perPixel = double(sizeof(PrimaryHit)) + double(sizeof(PixelState)) +
                          double(settings.replicates) * double(sizeof(double)) + 2.0 * double(sizeof(std::int64_t)) +
                          3.0 * double(sizeof(float));
  return pixels * perPixel;
}

ReferenceResult ComputeReference(const RayScene& scene, const PrimaryHits& hits, const Camera& camera,
                                 const ReferenceSettings& settings, Progress* progress) {
  settings.Validate();
  if (hits.width != camera.width || hits.height != camera.height ||
      hits.hits.size() != std::size_t(hits.width) * std::size_t(hits.height))
    throw Error(fmt::format("reference: primary hits {}x{} do not match the camera's {}x{}", hits.width, hits.height,
                            camera.width, camera.height));
  if (2 * settings.seedGuardBand >= std::min(hits.width, hits.height))
    throw Error(fmt::format("reference: seed guard band {} leaves no inner pixel of the {}x{} image",
                            settings.seedGuardBand, hits.width, hits.height));
  const RayScene::Impl& impl = scene.GetImpl();
  const int k = settings.replicates;
  const RoundRule rule = MakeRule(settings);
  const Sampler sampler(impl, settings);
  const int w = hits.width, h = hits.height;
  const int g = settings.seedGuardBand;
  const std::size_t count = hits.hits.size();

  std::vector<PixelState> state(count);
  std::vector<double> sums(count * std::size_t(k), 0.0);
  std::vector<std::int64_t> active;
  active.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (hits.hits[i].IsSky())
      state[i].done = true;
    else
      active.push_back(std::int64_t(i));
  }
  ReferenceResult result;
  ReferenceStats& st = result.stats;
  st.pixels = std::int64_t(count);
  st.skyPixels = std::int64_t(count - active.size());

  const double t0 = NowMs();
  double activePeakBytes = double(active.capacity()) * double(sizeof(std::int64_t));
  std::vector<std::int64_t> chunkRays;
  while (!active.empty()) {
    const std::int64_t chunks = ChunkCount(0, std::int64_t(active.size()), kPixelGrain);
    chunkRays.assign(std::size_t(chunks), 0);
    ParallelFor(0, std::int64_t(active.size()), kPixelGrain, [&](std::int64_t b, std::int64_t e) {
      DenormalsFlushed ftz;
      std::int64_t rays = 0;
      for (std::int64_t a = b; a < e; ++a) {
        const auto i = std::size_t(active[std::size_t(a)]);
        rays += AdvancePixel(sampler, settings, rule, hits.hits[i], SequenceIndex(g, w, h, i), state[i],
                             &sums[i * std::size_t(k)]);
      }
      chunkRays[std::size_t(b / kPixelGrain)] = rays;
      if (progress != nullptr) progress->Advance(e - b);
    });
    for (std::int64_t r : chunkRays) st.raysTraced += r;  // integer sums: order-free, done in order anyway
    ++st.rounds;
    st.roundLog.push_back(RoundSummary(state, sums, hits, k, NowMs() - t0, st.raysTraced));
    std::vector<std::int64_t> next;
    next.reserve(active.size());
    activePeakBytes =
        std::max(activePeakBytes, double(active.capacity() + next.capacity()) * double(sizeof(std::int64_t)));
    for (std::int64_t i : active)
      if (!state[std::size_t(i)].done) next.push_back(i);
    active.swap(next);
    impl.ThrowIfDeviceError("tracing AO rays");
    if (settings.timeBudgetS > 0.0 && !active.empty() && NowMs() - t0 >= 1000.0 * settings.timeBudgetS) {
      st.timeBudgetReached = true;
      break;
    }
  }
  st.timeMs = NowMs() - t0;
  st.raysPerSecond = st.timeMs > 0.0 ? double(st.raysTraced) / (st.timeMs * 1e-3) : 0.0;

  AoImage& img = result.image;
  img.accessibility = Plane(w, h, 1.0f);
  img.stdError = Plane(w, h, 0.0f);
  img.spp = Plane(w, h, 0.0f);
  double seSum = 0.0, sppSum = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    if (hits.hits[i].IsSky()) continue;
    const PixelState& ps = state[i];
    const Estimate e = PixelResult(ps, &sums[i * std::size_t(k)], k);
    const std::int64_t n = PixelSamples(ps, k);
    img.accessibility.data[i] = float(e.accessibility);
    img.stdError.data[i] = float(e.stdError);
    img.spp.data[i] = float(n);  // the samples behind the estimate, pilot included
    st.samples += n;
    st.pilotSamples += ps.pilotSamples;
    seSum += e.stdError;
    sppSum += double(n);
    st.maxStderr = std::max(st.maxStderr, e.stdError);
    if (state[i].converged) ++st.pixelsConverged;
    if (settings.stderrTarget > 0.0 && e.stdError <= settings.stderrTarget) ++st.pixelsWithinTarget;
  }
  const std::int64_t lit = st.pixels - st.skyPixels;
  if (lit > 0) {
    st.meanStderr = seSum / double(lit);
    st.meanSpp = sppSum / double(lit);
  }
  // The most at once: the hits, state and sums with either the first round's two active lists or
  // the output planes and the last list.
  const double fixedBytes = double(hits.hits.capacity()) * double(sizeof(PrimaryHit)) +
                            double(state.capacity()) * double(sizeof(PixelState)) +
                            double(sums.capacity()) * double(sizeof(double));
  const double planeBytes = 3.0 * double(img.accessibility.data.capacity()) * double(sizeof(float));
  st.bytesHeld = fixedBytes + std::max(activePeakBytes, planeBytes + double(active.capacity()) * sizeof(std::int64_t));
  img.attributes["definition"] = settings.definition.Describe();
  const double radius = settings.definition.radiusWorld;  // read by `aoval compare` for its border band
  img.attributes["radius"] = std::isfinite(radius) ? fmt::format("{}", radius) : "inf";
  img.attributes["seed"] = std::to_string(settings.seed);
  img.attributes["replicates"] = std::to_string(k);
  return result;
}

PixelEstimate ComputeReferencePixel(const RayScene& scene, const PrimaryHits& hits, int x, int y,
                                    const ReferenceSettings& settings) {
  settings.Validate();
  if (x < 0 || y < 0 || x >= hits.width || y >= hits.height)
    throw Error(fmt::format("debug pixel ({}, {}) is outside the {}x{} image", x, y, hits.width, hits.height));
  const int k = settings.replicates;
  const std::size_t i = std::size_t(y) * std::size_t(hits.width) + std::size_t(x);
  PixelEstimate out;
  const PrimaryHit& hit = hits.hits[i];
  if (hit.IsSky()) {
    out.replicateMeans.assign(std::size_t(k), 1.0);
    return out;
  }
  const Sampler sampler(scene.GetImpl(), settings);
  std::vector<double> sums(std::size_t(k), 0.0);
  PixelState st;
  const RoundRule rule = MakeRule(settings);
  DenormalsFlushed ftz;
  const std::uint64_t index = SequenceIndex(settings.seedGuardBand, hits.width, hits.height, i);
  while (!st.done) out.raysTraced += AdvancePixel(sampler, settings, rule, hit, index, st, sums.data());
  scene.GetImpl().ThrowIfDeviceError("tracing AO rays");
  const Estimate e = PixelResult(st, sums.data(), k);
  out.accessibility = e.accessibility;
  out.stdError = e.stdError;
  out.spp = PixelSamples(st, k);
  out.pilotSpp = st.pilotSamples;
  for (int r = 0; r < k; ++r) out.replicateMeans.push_back(1.0 - sums[std::size_t(r)] / double(st.perReplicate));
  return out;
}

RawAoRays GenerateAoRays(const RayScene& scene, const PrimaryHits& hits, const ReferenceSettings& settings) {
  settings.Validate();
  const Sampler sampler(scene.GetImpl(), settings);
  RawAoRays out;
  const std::int64_t perReplicate = RoundUp(settings.spp, settings.replicates) / settings.replicates;
  for (std::size_t i = 0; i < hits.hits.size(); ++i) {
    const PrimaryHit& hit = hits.hits[i];
    if (hit.IsSky()) continue;
    sampler.Generate(
        hit, SequenceIndex(settings.seedGuardBand, hits.width, hits.height, i), 0, 0, perReplicate,
        [&](const float* dx, const float* dy, const float* dz, const float* far, int lanes, const int*) {
          for (int l = 0; l < 16; ++l) {  // padded to whole packets, as the reference traces them
            out.ox.push_back(hit.aoOrigin.x);
            out.oy.push_back(hit.aoOrigin.y);
            out.oz.push_back(hit.aoOrigin.z);
            out.dx.push_back(l < lanes ? dx[l] : 0.0f);
            out.dy.push_back(l < lanes ? dy[l] : 0.0f);
            out.dz.push_back(l < lanes ? dz[l] : 1.0f);
            out.tfar.push_back(l < lanes ? far[l] : 0.0f);
            out.valid.push_back(l < lanes ? -1 : 0);
          }
        },
        [](int) {});
  }
  return out;
}

namespace {
void FillRawPacket(const RawAoRays& rays, std::size_t o, RTCRay16& ray, int* valid) {
  for (int i = 0; i < 16; ++i) {
    valid[i] = rays.valid[o + std::size_t(i)];
    ray.org_x[i] = rays.ox[o + std::size_t(i)];
    ray.org_y[i] = rays.oy[o + std::size_t(i)];
    ray.org_z[i] = rays.oz[o + std::size_t(i)];
    ray.dir_x[i] = rays.dx[o + std::size_t(i)];
    ray.dir_y[i] = rays.dy[o + std::size_t(i)];
    ray.dir_z[i] = rays.dz[o + std::size_t(i)];
    ray.tnear[i] = 0.0f;
    ray.tfar[i] = rays.tfar[o + std::size_t(i)];
    ray.time[i] = 0.0f;
    ray.mask[i] = 0xffffffffu;
    ray.id[i] = unsigned(i);
    ray.flags[i] = 0;
  }
}
}  // namespace

std::int64_t TraceRaw(const RayScene& scene, const RawAoRays& rays, RawQuery query) {
  const RayScene::Impl& impl = scene.GetImpl();
  const std::int64_t packets = std::int64_t(rays.valid.size() / 16);
  constexpr std::int64_t kPacketGrain = 64;  // ~ one 16-pixel chunk of the reference at 64 spp
  std::vector<std::int64_t> partial(std::size_t(ChunkCount(0, packets, kPacketGrain)), 0);
  ParallelFor(0, packets, kPacketGrain, [&](std::int64_t b, std::int64_t e) {
    DenormalsFlushed ftz;
    std::int64_t occluded = 0;
    RayContext ctx;
    InitRayContext(ctx, RayKind::kAo, /*incoherent=*/true);  // raw: no context filter
    for (std::int64_t p = b; p < e; ++p) {
      alignas(64) int valid[16];
      const std::size_t o = std::size_t(p) * 16;
      if (query == RawQuery::kOcclusion) {
        alignas(64) RTCRay16 ray;
        FillRawPacket(rays, o, ray, valid);
        rtcOccluded16(valid, impl.top, &ctx.embree, &ray);
        for (int i = 0; i < 16; ++i)
          occluded += valid[i] != 0 && ray.tfar[i] == -std::numeric_limits<float>::infinity();
      } else {
        alignas(64) RTCRayHit16 rh;
        FillRawPacket(rays, o, rh.ray, valid);
        for (int i = 0; i < 16; ++i) {
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl.top, &ctx.embree, &rh);
        for (int i = 0; i < 16; ++i) occluded += valid[i] != 0 && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      }
    }
    partial[std::size_t(b / kPacketGrain)] = occluded;
  });
  std::int64_t total = 0;
  for (std::int64_t v : partial) total += v;
  return total;
}

}  // namespace ao
