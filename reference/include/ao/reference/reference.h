// The ground truth: hemisphere ambient occlusion with a local radius, by Monte Carlo over Owen-
// scrambled Sobol points, with per-pixel error bars from independent replicates and adaptive
// stopping. Definitions exactly as DESIGN.md §1 (ao/core/ao_definition.h).
#pragma once

#include <cstdint>
#include <vector>

#include "ao/core/ao_definition.h"
#include "ao/core/camera.h"
#include "ao/core/exr_io.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"

namespace ao {

class Progress;

enum class SamplerKind {
  kOwenSobol,    // hash-based Owen-scrambled, index-shuffled Sobol (Burley 2020), dims 0 and 1
  kIndependent,  // independent uniform points from a counter hash (for comparison only)
};

// Estimator (per pixel, per replicate): directions are drawn from the weighting's own density --
// uniform over the cone/hemisphere for `uniform`, cos(theta) for `cosine` (Malley) -- so every sample
// value W(t/R) [t <= R] [theta <= pi/2 - beta] lies in [0,1] and O is their plain mean. Directions
// the bias excludes score 0 without a ray. With a cone half-angle alpha < pi/2 (mentalray), O is
// normalised over the cone (its solid angle, or pi sin^2 alpha for cosine weighting).
// How a falloff W (finite radius) is evaluated. kOcclusion: an occlusion ray to a random distance
// R S with P(S > s) = W(s), which has the same expectation as W(t/R) [t <= R] and runs at occlusion-
// query speed (~2x an intersection query) for a binary sample value; kIntersect: the closest hit's
// distance t and the value W(t/R) itself (lower variance per sample, slower rays).
enum class FalloffQuery { kOcclusion, kIntersect };

struct ReferenceSettings {
  AoDefinition definition;                        // default: uniform, R = inf, no falloff, no bias, geometric normals
  std::int64_t spp = 1024;                        // samples per pixel, [replicates, 2^31); the fixed count, or the cap
                                                  // of each adaptive stage; rounded up to a multiple of `replicates`
  double stderrTarget = 0.0;                      // default 0 = off (fixed spp); > 0: adaptive (accessibility units):
                                                  // a pilot decides each pixel's count so that its true standard error
                                                  // is <= this with ~95% confidence, then as many fresh samples give
                                                  // the error bar (honest: Student's t); see reference.cpp
  double timeBudgetS = 0.0;                       // default 0 = none; > 0 seconds: no new round starts after it
                                                  // (the only setting that makes results depend on the machine)
  std::uint64_t seed = 1;                         // any value; results are a pure function of (inputs, seed)
  int replicates = 8;                             // K independent Owen scrambles per pixel, [2, 64]; the estimate is
                                                  // their mean, the standard error sqrt(var(means)/K) (Owen 1997)
  int batchSpp = 64;                              // samples per pixel per round, a positive multiple of `replicates`
  std::int64_t minSpp = 0;                        // adaptive: the pilot's minimum before it may stop; 0 = batchSpp
  SamplerKind sampler = SamplerKind::kOwenSobol;  // default Owen-Sobol
  FalloffQuery falloffQuery = FalloffQuery::kIntersect;  // default intersect: on Sponza it reaches a
                                                         // target in 0.7x the time of kOcclusion (README)
  int seedGuardBand = 0;  // default 0; >= 0 px: the traced image is an image widened by this many
                          // pixels a side (Camera::WithGuardBand); pixel (x, y) then draws the
                          // sample sequences of pixel (x - g, y - g) of the unwidened image, so the
                          // two references are paired (their difference has no seed noise where the
                          // geometry agrees); the band's own pixels draw sequences no inner pixel uses

  // Throws ao::Error naming the field when a value is out of range.
  void Validate() const;
  // The pilot's minimum samples per pixel (batchSpp when minSpp == 0).
  std::int64_t EffectiveMinSpp() const;
  // The pilot's minimum for a pixel whose replicates show no variation: ceil(2.15/target) rounded
  // up to whole batches (why: reference.cpp), at least EffectiveMinSpp().
  std::int64_t FloorSpp() const;
};

struct ReferenceStats {
  std::int64_t raysTraced = 0;    // occlusion/intersection queries (bias-excluded samples trace none)
  std::int64_t samples = 0;       // sample values taken, all pixels, pilots included
  std::int64_t pilotSamples = 0;  // of which in adaptive pilots (in the estimates, not in their error bars)
  double timeMs = 0.0;            // wall time of the sampling (excludes the BVH and primary rays)
  double raysPerSecond = 0.0;
  std::int64_t pixels = 0;              // width * height
  std::int64_t skyPixels = 0;           // A = 1, stderr 0, spp 0
  std::int64_t pixelsConverged = 0;     // non-sky pixels whose count the target decided (adaptive), else 0
  std::int64_t pixelsWithinTarget = 0;  // adaptive: non-sky pixels whose standard error <= the target
  double meanStderr = 0.0;              // over non-sky pixels
  double maxStderr = 0.0;
  double meanSpp = 0.0;  // over non-sky pixels
  int rounds = 0;
  bool timeBudgetReached = false;
  // The most bytes the run held at once: the primary hits it was given, each pixel's sampler
  // state and replicate sums, the list of active pixels (twice while it shrinks), the output
  // planes. EstimateReferenceBytes predicts it before the run.
  double bytesHeld = 0.0;
  // After every round: the wall time since sampling began, the rays so far, and the RMS over non-sky
  // pixels of the standard error of the estimate as it stood then. The estimator is unbiased, so
  // that RMS standard error is its RMS error to the truth: the reference's own time-versus-error
  // curve (timeMs is the only machine-dependent field).
  struct Round {
    double timeMs = 0.0;
    std::int64_t raysTraced = 0;
    double meanSpp = 0.0;
    double rmsStderr = 0.0;
  };
  std::vector<Round> roundLog;
};

struct ReferenceResult {
  AoImage image;  // Y = accessibility in [0,1], stderr, spp (as floats); sky: 1, 0, 0
  ReferenceStats stats;
};

// Computes the reference for every pixel of `hits` (from RenderGBuffer with the same camera).
// Work: rounds of `batchSpp` samples for every active pixel, pixels in fixed chunks over
// ao::ParallelFor, rays in rtcOccluded16 packets (rtcIntersect16 when a falloff needs the hit
// distance with FalloffQuery::kIntersect), hits on a ray's own triangle rejected, denormals
// flushed in every worker. Deterministic: identical for any thread count;
// a time budget only decides after which round to stop. `progress` (optional) advances by the
// number of pixel-rounds. Throws ao::Error for invalid settings or an Embree error.
// The bytes a run of ComputeReference holds at most for a width x height image: a bound on
// ReferenceStats::bytesHeld (it counts both the two active lists and the output planes, which
// are never held together), within 6% of it when no pixel is sky. For CheckMemory before
// tracing, beside the code that allocates; 244 bytes a pixel at the default 8 replicates.
double EstimateReferenceBytes(int width, int height, const ReferenceSettings& settings);

ReferenceResult ComputeReference(const RayScene& scene, const PrimaryHits& hits, const Camera& camera,
                                 const ReferenceSettings& settings, Progress* progress = nullptr);

// One pixel alone, with the same rounds and stopping rule as ComputeReference (without a time
// budget), so it reproduces that pixel's values exactly.
struct PixelEstimate {
  double accessibility = 1.0;
  double stdError = 0.0;
  std::int64_t spp = 0;                // samples behind the estimate, pilot included
  std::int64_t pilotSpp = 0;           // adaptive: the pilot's samples (0 when the pilot alone is the estimate)
  std::vector<double> replicateMeans;  // accessibility of each replicate of the last stage
  std::int64_t raysTraced = 0;
};
PixelEstimate ComputeReferencePixel(const RayScene& scene, const PrimaryHits& hits, int x, int y,
                                    const ReferenceSettings& settings);

}  // namespace ao
