// Internal contract between the HBAO pipeline (hbao.cpp), its scalar twins (hbao_scalar.cpp) and
// the Highway kernels (hbao_simd.cpp). Plain C++ only: no Highway types here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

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

// --- conventions shared by every kernel -----------------------------------------------------
// Planes are float, row-major with a row stride that is a multiple of 16 floats, and the pointers
// given point at pixel (0, 0); "padded" rows may be read and written up to RoundUp(width, 16) + 16
// and carry an apron where a kernel says so. A pixel is geometry when its depth z is > 0 and finite
// and its id (when given) is >= 0 (hbao.h); kernels mark anything else as sky.
// Min/Max in the twins are written as x86's MINPS/MAXPS (the second operand on ties and NaN), and
// no kernel lets +0 and -0 meet in one, so every Highway target agrees with them.
inline float MinF(float a, float b) { return a < b ? a : b; }
inline float MaxF(float a, float b) { return a > b ? a : b; }
inline std::uint32_t FloatBits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
inline float BitsFloat(std::uint32_t b) {
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// --- the filters' range weight ---------------------------------------------------------------
// The guide of both filters is L = s ln z (s = kGuideScalePerSharpness * sharpness) with sky (and
// every apron) at kGuideSky, so the range weight of two pixels is exp(-(k ln(z_q / z_p))^2):
// the relative-depth Gaussian of the HBAO paper's blur (to first order (z_q - z_p) / z_p), but
// symmetric in p and q, which lets the blur compute each pair's weight once for both pixels.
// With t = (L_q - L_p)^2 = (k ln(z_q/z_p))^2 log2(e) 2^23, the weight 2^(-t / 2^23) is built by
// Schraudolph's construction (Neural Computation 11(4), 1999): the float whose bits are the
// integer 127 * 2^23 - t, i.e. 2^n (1 + f) for -t/2^23 = n + f: piecewise linear between the
// powers of two, exact at integer exponents, at most 6.1% above exp (a smooth, monotone bell, which
// is all a filter weight needs). The integer comes from the float 127 * 2^23 - t by bit shifts
// (every such float lies in [2^29, 2^30), where float -> int is a shift), so SIMD and scalar agree
// on every target. Weights below exp(-40) = 4e-18 are exactly 0 (t > kRangeCutoff): invisible next
// to the centre's weight 1, and their products with AO differences would be denormal.
constexpr float kGuideScalePerSharpness = 3478.8221f;    // sqrt(log2(e) * 2^23)
constexpr float kGuideSky = 1e30f;                       // (1e30 - L)^2 = inf: weight 0 against sky
constexpr float kRangeOne = 1065353216.0f;               // 127 * 2^23, the bits of 1.0f
constexpr float kRangeCutoff = 484088126.0f;             // 40 log2(e) 2^23
constexpr std::uint32_t kRangeBitsOffset = 0x60000000u;  // (bits(v) << 6) - this = int(v), v in [2^29, 2^30)
inline float RangeWeightScalar(float t) {
  if (!(t <= kRangeCutoff)) return 0.0f;
  return BitsFloat((FloatBits(kRangeOne - t) << 6) - kRangeBitsOffset);
}

// ln z for z > 0 finite: z = 2^e m with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(u) with
// u = (m - 1)/(m + 1), |u| <= 0.172, by its series to u^9 (truncation 2 |u|^11 / 11 < 6e-10).
// Subnormal z gives a finite, wrong value (as the SIMD version does). Used only for the guide.
constexpr float kLn2 = 0.693147180559945309f;
constexpr float kSqrt2 = 1.41421356237309505f;
inline float LnScalar(float z) {
  const std::uint32_t bits = FloatBits(z);
  std::int32_t e = std::int32_t(bits >> 23) - 127;
  float m = BitsFloat((bits & 0x007FFFFFu) | 0x3F800000u);
  if (m > kSqrt2) {
    m = m * 0.5f;
    e = e + 1;
  }
  const float u = (m - 1.0f) / (m + 1.0f);
  const float u2 = u * u;
  float p = u2 * (1.0f / 9.0f) + (1.0f / 7.0f);
  p = p * u2 + (1.0f / 5.0f);
  p = p * u2 + (1.0f / 3.0f);
  p = p * u2 + 1.0f;
  return float(e) * kLn2 + (u + u) * p;
}

// --- prepare: one pass over the G-buffer rows ------------------------------------------------
// For every full-resolution row y in [y0, y1): the guide row (when `guide` is set): L = s ln z on
// geometry, kGuideSky on sky, columns [0, width); and for rows with y % scale == 0 the AO-resolution
// row j = y / scale: depth (z on geometry, 0 on sky) at columns i in [0, aoWidth), i.e. full-res
// column scale * i, and (when `lowGuide` is set) the guide there. Nothing else is written (hbao.cpp
// fills the aprons).
struct PrepareArgs {
  int width = 0, height = 0;         // full resolution
  int scale = 1;                     // 1 or 2 (half resolution: the top-left sample of each 2x2 block)
  int aoWidth = 0;                   // ceil(width / scale)
  const float* depth = nullptr;      // dense, width x height
  const std::int32_t* id = nullptr;  // dense, or nullptr when the G-buffer has no id plane
  float guideScale = 0;              // s
  float* guide = nullptr;            // padded full-res rows, stride guideStride; nullptr = none
  std::ptrdiff_t guideStride = 0;
  float* aoDepth = nullptr;   // padded AO-res rows, stride aoStride; nullptr = none
  float* lowGuide = nullptr;  // padded AO-res rows, stride aoStride; nullptr = none
  std::ptrdiff_t aoStride = 0;
};

// Depth-gradient tangent frames at AO resolution (Schueler 2005's one-sided differences, the
// smaller one as in the original HBAO). dP/du = a_u + r zu and dP/dv = a_v + r zv, with r the
// pixel's ray (kx i + cx, ky j + cy, -1) and a_u = (kx z, 0, 0), a_v = (0, ky z, 0) for a
// perspective camera, r = (0, 0, -1), a_u = (kx, 0, 0), a_v = (0, ky, 0) for an orthographic one;
// only the depth slopes zu, zv are stored. A one-sided difference D = P(i+1) - P(i) lies in the
// span of a_u and r, so D = (z_n / z) dP/du exactly on a plane: zu = (z_n - z) z / z_n
// (perspective) or z_n - z (ortho); symmetrically for the backward one. No geometry neighbour
// (sky, or outside the image): zu = 0. Rows [j0, j1) of zu and zv, columns up to RoundUp(width, 16)
// (0 past the width and on sky).
//
// Normal tangents (HbaoTangent::kNormal): the tangent plane of a normal n instead, dP/du = a_u -
// r (n.a_u)/(n.r), i.e. zu = -(n.a_u)/(n.r) = -nx kx g / (n.r), zv = -ny ky g / (n.r) (g = z for
// perspective, 1 for ortho); n is the G-buffer's (kTangentGBufferNormal, read at the full-res
// pixel (scale i, scale j)) or the face normal cross(dP/du, dP/dv) of the gradient frame
// (kTangentFaceNormal: the same plane, so the same slopes up to rounding). The gradient frame
// stays where n is not finite or zero, or n.r is degenerate: (n.r)^2 <= kNormalDegenerate n.n r.r.
enum TangentSource { kTangentGradient = 0, kTangentGBufferNormal = 1, kTangentFaceNormal = 2 };
constexpr float kNormalDegenerate = 1e-12f;                     // |cos(n, r)| <= 1e-6
constexpr float kFloatMax = std::numeric_limits<float>::max();  // n.n above it (inf) or NaN: no normal

struct TangentArgs {
  int width = 0, height = 0;  // AO resolution
  std::ptrdiff_t stride = 0;
  const float* depth = nullptr;  // padded AO-res depth (0 = sky), apron >= 1 in both axes
  float kx = 0, cx = 0, ky = 0, cy = 0;
  bool perspective = true;
  float* zu = nullptr;  // same stride
  float* zv = nullptr;
  int source = kTangentGradient;
  // kTangentGBufferNormal: dense full-res normal planes (row length normalStride); AO texel (i, j)
  // reads (normalScale i, normalScale j).
  const float* nx = nullptr;
  const float* ny = nullptr;
  const float* nz = nullptr;
  std::ptrdiff_t normalStride = 0;
  int normalScale = 1;
};

// All AO planes share `stride` and point at pixel (0,0). `depth` has an apron of at least
// `apron` pixels on every side (replicated edges for the clamp policy, the sky marker 0 for the
// unoccluded policy) and rows are readable up to x = RoundUp(width, 16) - 1 + apron. View-space
// positions are reconstructed from depth and the projection: S = ((kx i + cx) g, (ky j + cy) g,
// -depth) at AO texel (i, j), with g = depth for a perspective camera and g = 1 for an orthographic
// one; tangents from zu, zv (TangentArgs). The projected radius is radiusPx = min(radiusScale /
// depth (perspective) or radiusScale (ortho), maxRadiusPx) AO pixels; a pixel with radiusPx < 1 (or
// sky, or past the width) does no work and gets A = 1; the others take n = min(steps,
// floor(radiusPx)) steps of radiusPx / n pixels, so no two steps sample the same texel for lack of
// radius.
struct AoKernelArgs {
  int width = 0, height = 0;  // AO resolution
  std::ptrdiff_t stride = 0;
  const float* depth = nullptr;  // linear depth, > 0 on geometry, 0 = sky / off-screen
  float kx = 0, cx = 0, ky = 0, cy = 0;
  bool perspective = true;
  const float* zu = nullptr;  // depth slopes of the tangent frame (TangentArgs)
  const float* zv = nullptr;
  float radiusScale = 0;  // R * pixels per unit at depth 1 (perspective) or R * pixels per unit
  float maxRadiusPx = 1;  // the cap of radiusPx, >= 1
  int directions = 1, steps = 1;
  int patternSize = 1;             // >= 1; pixel (x, y) uses pattern entry (x % N, y % N)
  std::ptrdiff_t tableRowLen = 0;  // >= RoundUp(width, 16)
  const float* dirCos = nullptr;   // [((y % N) * directions + d) * tableRowLen + x]
  const float* dirSin = nullptr;
  const float* jitter = nullptr;                     // [(y % N) * tableRowLen + x], in (0, 1]
  float radius2 = 0, invRadius2 = 0, invRadius = 0;  // R^2, 1/R^2, 1/R (0 for R = inf)
  float cosBias = 1, sinBias = 0;
  // Added to sin h0 (see kSinEpsilonUlps): clamp(depth * sinEpsilonPerDepth + sinEpsilonBase,
  // kSinEpsilonMin, kSinEpsilonMax) at the pixel's own depth; PerDepth is 0 for perspective.
  float sinEpsilonBase = 0, sinEpsilonPerDepth = 0;
  int falloff = kFalloffNone;
  const float* falloffTable = nullptr;  // kFalloffTable: W(i / (n - 1)), n = falloffTableSize >= 2;
                                        // only read at [i, i + 1], i in [0, n - 2]
  int falloffTableSize = 0;
  float* out = nullptr;  // accessibility, stride outStride; rows written up to RoundUp(width, 16)
  std::ptrdiff_t outStride = 0;
  std::int64_t* rowSteps = nullptr;  // [y]: sum over the row's working pixels of n (may be nullptr)
};

// Joint bilateral upsampling (hbao.cpp, Upsample) of full-resolution rows [y0, y1). Low-res sample
// (i, j) sits at full-res (2i, 2j); lowAo/lowGuide rows are readable at columns [0, RoundUp(lowWidth,
// 16) + 1), the columns from lowWidth on holding column lowWidth - 1 (edge clamp), and lowAo is 1
// on sky samples. Output columns up to 2 RoundUp(lowWidth, 16) - 1 are written; those >= width and
// sky pixels get 1.
struct UpsampleArgs {
  int width = 0, height = 0;        // full resolution
  int lowWidth = 0, lowHeight = 0;  // ceil(width / 2), ceil(height / 2)
  const float* lowAo = nullptr;
  const float* lowGuide = nullptr;
  std::ptrdiff_t lowStride = 0;
  const float* guide = nullptr;  // full-res guide, stride stride
  float* out = nullptr;          // stride stride
  std::ptrdiff_t stride = 0;
};

// One pass of the separable cross-bilateral blur (hbao.cpp, Blur). src, guide and dst share
// `stride` and point at pixel (0,0); src and guide have an apron of >= radius pixels on every side
// (guide kGuideSky there, src finite), rows are processed up to x = RoundUp(width, 16) - 1.
// The X pass writes dst unclamped (sky 1); the Y pass writes the clamped result, sky 1, into the
// dense `out` plane (width floats per row).
struct BlurKernelArgs {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  const float* src = nullptr;
  const float* guide = nullptr;
  float* dst = nullptr;            // X pass
  float* out = nullptr;            // Y pass: dense rows
  int radius = 0;                  // >= 1
  const float* spatial = nullptr;  // [o] = exp(-o^2 / (2 sigma^2)), o in [0, radius]
};

// GTAO (hbao.h, SsaoMethod::kGtao / kGtaoBitmask) reads the same AoKernelArgs: `directions`
// slices whose screen directions (dirCos, dirSin) span [0, pi) (hbao.cpp rotates them by the
// pattern's angle in [0, pi / slices)), `steps` steps per side with the same step rule and jitter
// as HBAO; the normal is the tangent frame's cross(dP/du, dP/dv) turned towards the eye; radius2
// bounds the samples (|S - P|^2 <= R^2); cosBias, sinBias and falloff are unused (Validate);
// the sinEpsilon clamp is GTAO's margin on cos h (a sample registers when its transported cos h
// exceeds the hemisphere's end by more: gtao_scalar.cpp states the equations).
// rowSteps[y] receives the samples taken on the row (2 x slices x steps of each working pixel).
struct GtaoParams {
  bool bitmask = false;  // kGtaoBitmask
  float thickness = 0;   // world units, > 0 (inf allowed): bitmask only
  int sectors = 32;      // [1, 32]: bitmask only
};
// The SAO-family estimator (SsaoMethod::kSao) reads AoKernelArgs with `directions` = N samples:
// dirCos/dirSin hold the spiral angle of sample i, 2 pi tau (i + 0.5) / N + rotation (rotation in
// [0, 2 pi) per pattern entry), and jitter the radial offset u in (0, 1]: sample i lies at
// (i + u) / N of the projected radius radiusPx (capped at maxRadiusPx) from the pixel, snapped to
// the nearest texel centre. radius2 and invRadius2 are R's (R finite: Validate); `steps`, cosBias,
// sinBias and falloff are unused. rowSteps[y] receives the samples taken on the row (N per
// working pixel, including samples that land on sky, off-screen or on the pixel itself).
// The bias is floored per pixel at kSaoGuardPerEpsilon x the HBAO epsilon (kSinEpsilonUlps, from
// sinEpsilonBase/PerDepth and its clamp), 32u (D/F + 1) in [4e-6, 0.04]: on an exact plane, n.v^
// is float noise of at most ~20u (D/F + 1) (sao_scalar.cpp), so an open plane gives exactly A = 1
// for every bias; bias values above 0.04 (the default 0.1) are never changed by the floor.
constexpr float kSaoGuardPerEpsilon = 4.0f;
struct SaoParams {
  float bias = 0;            // subtracted from n.v^
  float intensityOverN = 0;  // intensity / N
};

// Scalar twins and Highway dispatch; each pair gives bit-identical results on every target.
void PrepareRowsScalar(const PrepareArgs& a, int y0, int y1);
void PrepareRowsSimd(const PrepareArgs& a, int y0, int y1);
void TangentRowsScalar(const TangentArgs& a, int j0, int j1);
void TangentRowsSimd(const TangentArgs& a, int j0, int j1);
void AoRowsScalar(const AoKernelArgs& a, int y0, int y1);
void AoRowsSimd(const AoKernelArgs& a, int y0, int y1);
void GtaoRowsScalar(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1);
void GtaoRowsSimd(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1);
void SaoRowsScalar(const AoKernelArgs& a, const SaoParams& p, int y0, int y1);
void SaoRowsSimd(const AoKernelArgs& a, const SaoParams& p, int y0, int y1);
void UpsampleRowsScalar(const UpsampleArgs& a, int y0, int y1);
void UpsampleRowsSimd(const UpsampleArgs& a, int y0, int y1);
void BlurXRowsScalar(const BlurKernelArgs& a, int y0, int y1);
void BlurYRowsScalar(const BlurKernelArgs& a, int y0, int y1);
// The SIMD blur computes each pair weight once for both pixels of the pair, in `scratch`:
// BlurXScratchFloats(a) floats for BlurXRowsSimd, BlurYScratchFloats(a) for one BlurYBlockSimd
// call, which covers rows [y0, y1) and columns [x0, x1) (x0 a multiple of 16, x1 - x0 <= kBlurStrip).
constexpr int kBlurBlock = 512;  // X pass: columns per block of pair weights (14 KB at radius 7: L1)
constexpr int kBlurStrip = 128;  // Y pass: columns per strip (ring of 8 x 7 rows: 29 KB at radius 7: L1)
std::size_t BlurXScratchFloats(const BlurKernelArgs& a);
std::size_t BlurYScratchFloats(const BlurKernelArgs& a);
void BlurXRowsSimd(const BlurKernelArgs& a, int y0, int y1, float* scratch);
void BlurYBlockSimd(const BlurKernelArgs& a, int y0, int y1, int x0, int x1, float* scratch);
const char* SimdTargetName();  // the target HWY_DYNAMIC_DISPATCH picks now

}  // namespace ao::hbao_detail
