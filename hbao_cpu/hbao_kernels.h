// Internal contract between the HBAO pipeline (hbao.cpp), its scalar twins (hbao_scalar.cpp) and
// the Highway kernels (hbao_simd.cpp). Plain C++ only: no Highway types here.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ao::hbao_detail {

// Falloff kinds as the kernels see them (W is 1 whenever R is infinite).
enum FalloffCode : int { kFalloffNone = 0, kFalloffQuadratic = 1, kFalloffLinear = 2, kFalloffTable = 3 };

// Float rounding of the depth (half an ulp, u = 2^-24, on each of two depths) perturbs sin h of
// a sample one footprint F away by up to 2u D / F, D the pixel's own depth (H = S - P is formed
// from offsets, never from absolute x, y, so only the depths' rounding enters). Every h0 is
// raised by epsilon = 8u (D/F + 1) (a 4x margin), so an exact plane never registers as occlusion
// and an open plane gives exactly A = 1. epsilon is per pixel: D/F is the constant
// H_px / (2 tan(fov/2)) for perspective and D / F_ortho for orthographic, so the rest of the image
// (a far object) never changes it. The bias this adds to O is <= epsilon (5e-4 at 1200 rows, 60
// deg fov; 1 deg of angle bias is 1.7e-2). Clamped to [kSinEpsilonMin, kSinEpsilonMax].
constexpr double kSinEpsilonUlps = 8.0;
// Clamp of epsilon: the floor keeps a margin where D/F is tiny; the cap bounds the bias to O
// (0.6 deg of angle bias) where an ortho footprint is tiny against the depth.
constexpr float kSinEpsilonMin = 1e-6f;
constexpr float kSinEpsilonMax = 1e-2f;
// |H|^2 floor before the division, so a sample on the centre texel never divides 0 by 0.
constexpr float kMinLength2 = 1e-30f;

// All planes share `stride` (floats per row, a multiple of 16) and point at pixel (0,0); each has
// an apron of at least `apron` pixels on every side (depth: replicated edges for the clamp
// policy, the sky marker 0 for the unoccluded policy) and rows are readable up to
// x = RoundUp(width, 16) - 1 + apron. View-space positions are reconstructed from depth and the
// projection: S = ((kx i + cx) g, (ky j + cy) g, -depth) at AO texel (i, j), with g = depth for a
// perspective camera and g = 1 for an orthographic one.
struct AoKernelArgs {
  int width = 0, height = 0;      // AO resolution
  std::ptrdiff_t stride = 0;
  const float* depth = nullptr;   // linear depth, > 0 on geometry, 0 = sky / off-screen
  float kx = 0, cx = 0, ky = 0, cy = 0;
  bool perspective = true;
  const float* tux = nullptr;     // dP/du per AO pixel (tangent frame), view units
  const float* tuy = nullptr;
  const float* tuz = nullptr;
  const float* tvx = nullptr;     // dP/dv per AO pixel
  const float* tvy = nullptr;
  const float* tvz = nullptr;
  const float* stepPx = nullptr;  // per pixel step length in AO pixels; 0 = A is 1 (sky, R < 1 px)
  int directions = 1, steps = 1;
  int patternSize = 1;            // >= 1; pixel (x, y) uses pattern entry (x % N, y % N)
  std::ptrdiff_t tableRowLen = 0;  // >= RoundUp(width, 16)
  const float* dirCos = nullptr;  // [((y % N) * directions + d) * tableRowLen + x]
  const float* dirSin = nullptr;
  const float* jitter = nullptr;  // [(y % N) * tableRowLen + x], in (0, 1]
  float radius2 = 0, invRadius2 = 0, invRadius = 0;  // R^2, 1/R^2, 1/R (0 for R = inf)
  float cosBias = 1, sinBias = 0;
  // Added to sin h0 (see kSinEpsilonUlps): clamp(depth * sinEpsilonPerDepth + sinEpsilonBase,
  // kSinEpsilonMin, kSinEpsilonMax) at the pixel's own depth; PerDepth is 0 for perspective.
  float sinEpsilonBase = 0, sinEpsilonPerDepth = 0;
  int falloff = kFalloffNone;
  const float* falloffTable = nullptr;  // kFalloffTable: W(i / (n - 1)), n = falloffTableSize >= 2;
                                        // only read at [i, i + 1], i in [0, n - 2]
  int falloffTableSize = 0;
  float* out = nullptr;           // accessibility, same stride; rows written up to RoundUp(width, 16)
};

// One pass of the separable cross-bilateral blur. src/depth/dst share `stride` and point at
// pixel (0,0); src and depth have an apron of >= radius pixels (X pass: columns; Y pass: rows)
// where depth is 0 (= sky, weight 0). Rows are processed up to x = RoundUp(width, 16) - 1.
struct BlurKernelArgs {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  const float* src = nullptr;
  const float* depth = nullptr;   // linear depth, > 0 on geometry, 0 on sky
  float* dst = nullptr;
  int radius = 0;
  float sharpness = 0;
  const float* spatial = nullptr;  // [|o|] = o^2 / (2 sigma^2), o in [0, radius]
  bool vertical = false;
};

// Rows [y0, y1) of the AO kernel. Scalar twin and Highway dispatch; bit-identical results.
void AoRowsScalar(const AoKernelArgs& a, int y0, int y1);
void AoRowsSimd(const AoKernelArgs& a, int y0, int y1);
void BlurRowsScalar(const BlurKernelArgs& a, int y0, int y1);
void BlurRowsSimd(const BlurKernelArgs& a, int y0, int y1);
const char* SimdTargetName();  // the target HWY_DYNAMIC_DISPATCH picks now

// exp(x) for x <= 0 by 2^(x log2 e) with a degree-5 Taylor polynomial for 2^f, f in [0,1)
// (truncation error ln2^6/6! * 2 < 3.1e-4 relative: ample for filter weights, and cheap);
// x < -87 is clamped to -87. The SIMD kernel evaluates the same operations, so both are equal.
float ExpNegScalar(float x);

constexpr float kLog2e = 1.44269504088896341f;
// ln(2)^k / k!, k = 1..5: Taylor coefficients of 2^f = exp(f ln 2).
constexpr float kExp2C1 = 0.693147180559945309f;
constexpr float kExp2C2 = 0.240226506959100712f;
constexpr float kExp2C3 = 0.0555041086648215800f;
constexpr float kExp2C4 = 0.00961812910762847717f;
constexpr float kExp2C5 = 0.00133335581464284434f;
constexpr float kExpMinArg = -87.0f;
// Filter weights below exp(-40) = 4e-18 are set to 0: relative to the centre's weight 1 they are
// invisible in float, and their products with AO differences would be denormal (a ~100x slower
// path on x86) -- near-zero weights are the common case across depth edges.
constexpr float kWeightCutoffArg = -40.0f;

}  // namespace ao::hbao_detail
