// CPU HBAO: Image-Space Horizon-Based Ambient Occlusion (Bavoil, Sainz, Dimitrov 2008) on a
// G-buffer, with half resolution, joint bilateral upsampling (Kopf et al. 2007) and a separable
// cross-bilateral blur. This header is the manual; Highway stays private to hbao_cpu/.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ao/core/ao_definition.h"
#include "ao/core/gbuffer.h"
#include "ao/core/image.h"

namespace ao {

enum class HbaoResolution { kFull, kHalf };
enum class HbaoNormals { kGBuffer, kReconstruct };  // only used by HbaoTangent::kNormal
enum class HbaoTangent { kGradient, kNormal };
enum class HbaoOffscreen { kClamp, kUnoccluded };
enum class HbaoImplementation { kSimd, kScalarTwin };

// The screen-space method the pipeline runs between its shared preparation (AO-resolution depth,
// tangent frames, pattern) and its shared upsampling and blur:
// - kHbao: Bavoil, Sainz, Dimitrov 2008 (DESIGN.md §1); matched truth: the `hbao` definition.
// - kGtao: Jimenez, Wu, Pesce, Jarabo 2016 ("Practical Real-Time Strategies for Accurate Indirect
//   Occlusion"): `directions` slices over [0, pi), each searched `steps` steps on both sides; two
//   horizons clamped to the hemisphere around the normal projected onto the slice plane; the
//   cosine-weighted inner integral in closed form, weighted by the projected normal's length.
//   Matched truth: the `cosine` definition with the run's radius (no falloff).
// - kGtaoBitmask: GTAO's slices with a visibility bitmask (Therrien, Levesque, Gilet 2023): every
//   sample occludes the sectors between its front surface and front + gtao.thicknessWorld, so thin
//   objects stop casting infinite shadows. Matched truth: `cosine`.
// - kSao: the Scalable Ambient Obscurance family's estimator (McGuire, Mara, Luebke 2012; the
//   per-sample form of HBAO+, ASSAO, CACAO): O = intensity / N * sum sat(n.v^ - bias) *
//   sat(1 - |v|^2 / R^2) over N samples on a screen-space spiral; an estimator, not an integral,
//   reported against both the `hbao` and the `cosine` truths.
// GTAO and SAO read the surface normal from the tangent frame (HbaoSettings::tangent: `gradient`,
// the default, is the face normal of the depth, as XeGTAO and SAO reconstruct it; `normal` reads
// the G-buffer's normals, at the cost of a slower, scalar preparation); they take no angle bias
// and no falloff option (Validate refuses them).
enum class SsaoMethod { kHbao, kGtao, kGtaoBitmask, kSao };

// GTAO's own parameters (kGtao, kGtaoBitmask).
struct GtaoSettings {
  double thicknessWorld = 0.0;  // bitmask: a sample's assumed thickness behind its front surface,
                                // world units, (0, inf]; inf = a height field (the horizon method);
                                // 0 (the default) = half the AO radius, so the default follows the
                                // scene's scale (EffectiveThickness)
  int sectors = 32;             // bitmask: sectors per slice, [1, 32]
};

// The SAO-family estimator's own parameters (kSao).
struct SaoSettings {
  int samples = 16;          // N spiral samples per pixel, [1, 1024]
  double spiralTurns = 7.0;  // tau: turns of the spiral over the N samples, (0, 1024]
  double bias = 0.1;         // subtracted from n.v^ (a cosine), [0, 1)
  double intensity = 1.0;    // scale of the obscurance before A = sat(1 - O), [0, 100]
};

// Every HBAO parameter (DESIGN.md §1). Angles in radians, lengths in world units unless named Px.
struct HbaoSettings {
  int directions = 6;         // Nd, [1, 256]; the seed talk's 6; directions are 2*pi/Nd apart
  int steps = 6;              // Ns per direction, [1, 1024]; the seed talk's 6; a pixel whose projected
                              // radius is r < Ns pixels takes floor(r) steps of r / floor(r) pixels
                              // (more would sample texels twice), and none when r < 1 (A = 1)
  double radiusWorld = 1.0;   // R, (0, inf], world units; samples with |S-P| > R are ignored
  double maxRadiusPx = 64.0;  // [1, 4096], AO-resolution pixels; caps the projected R (cache
                              // footprint, apron size); also capped at the AO image's diagonal
  double angleBiasRad = 0.0;  // beta, [0, pi/2), rad; h0 = t + beta hides low-tessellation creases
  Falloff falloff{Falloff::Kind::kQuadratic, 1.0};    // W(s); default quadratic (NVIDIA's shader);
                                                      // ignored (W = 1) when R is infinite
  HbaoResolution resolution = HbaoResolution::kHalf;  // kHalf: AO on ceil(W/2) x ceil(H/2), the
                                                      // top-left depth sample of each 2x2 block
  int blurRadius = 7;                            // [0, 64] pixels at full resolution; 7 gives the seed's 15x15; 0 = off
  double blurSharpness = 16.0;                   // [0, 1e4], dimensionless; k of both filters' depth weight
                                                 // exp(-(k ln(z_q/z_p))^2) ~ exp(-(k dz/z)^2) (RunHbao)
  HbaoNormals normals = HbaoNormals::kGBuffer;   // normals for kNormal tangents: G-buffer N, or face
                                                 // normals from the depth (cross of dP/du, dP/dv)
  HbaoTangent tangent = HbaoTangent::kGradient;  // T from the depth gradient (the original) or from n
  int patternSize = 4;            // N of the NxN tiled rotation/jitter pattern, [0, 64]; 0 = none (tests)
  std::uint64_t patternSeed = 1;  // seed of the pattern hash; any value
  // Samples beyond the image: kUnoccluded (the default) counts them as open, which never invents
  // occlusion (the error budget's off-screen term measures what it misses); kClamp reads the edge
  // texel, as the original's texture clamp: it extends surfaces that continue beyond the edge,
  // but on a floor receding past the top edge it darkens the rows there by up to 0.33 at 0 deg
  // of bias (0.10 at 30 deg; tests/hbao/hbao_numbers_test.cpp). On Sponza 640x480 the two differ
  // by 0.0014 border RMSE at 30 deg (clamp 0.0536, unoccluded 0.0550).
  HbaoOffscreen offscreen = HbaoOffscreen::kUnoccluded;
  HbaoImplementation implementation = HbaoImplementation::kSimd;  // kScalarTwin: plain C++ twin
  SsaoMethod method = SsaoMethod::kHbao;                          // the kernel between the shared stages (SsaoMethod)
  GtaoSettings gtao;                                              // read by kGtao and kGtaoBitmask only
  SaoSettings sao;                                                // read by kSao only

  // Throws ao::Error naming the field when a value is outside its range.
  void Validate() const;
  // The bitmask's thickness in world units: gtao.thicknessWorld, or R / 2 when it is 0 (inf for R = inf).
  double EffectiveThickness() const;
};

struct HbaoTimings {
  double prepareMs = 0;   // the filters' log-depth guide, AO-res depth, tangent frames, pattern tables
  double aoMs = 0;        // the horizon search at AO resolution
  double upsampleMs = 0;  // joint bilateral upsampling (half resolution only)
  double blurMs = 0;      // cross-bilateral blur, X then Y
  double totalMs = 0;
};

// Bytes each stage must move at least: every plane it reads and writes, once (G-buffer depth and
// id, the guide, AO-resolution depth and tangent slopes, the AO, the blur's intermediate), not the
// horizon samples' re-reads or the filters' taps (caches serve those). For bandwidth ratios.
struct HbaoTraffic {
  double prepareBytes = 0, aoBytes = 0, upsampleBytes = 0, blurBytes = 0;
};

struct HbaoResult {
  Plane accessibility;     // full resolution, A in [0,1], 1 = open; sky pixels are 1; always finite
  Plane rawAccessibility;  // at AO resolution, before upsampling and blur
  HbaoTimings timings;
  std::string target;  // Highway target that ran ("AVX3", "AVX2", "SSE4", "SCALAR"), or "scalar-twin"
  // Depth samples taken: HBAO directions x the steps of every AO pixel that works (geometry with
  // a projected radius of at least one pixel; see HbaoSettings::steps); GTAO 2 x slices x steps
  // per working pixel; SAO its spiral samples. Pixels under one pixel of radius and sky cost
  // nothing and count nothing.
  std::int64_t samples = 0;
  HbaoTraffic traffic;
};

// Runs the whole pipeline on `gbuffer` (depth and camera required; N used when settings ask for
// G-buffer normals). A pixel is geometry when its depth is finite and > 0 and its id (when the id
// plane is present) is >= 0; anything else (sky, NaN, Inf) is treated as sky and gets A = 1.
// Positions are reconstructed from the depth and the camera (the P planes are not read).
// Both filters weigh two pixels p, q by exp(-(k ln(z_q / z_p))^2) (k = blurSharpness; to first
// order the relative-depth Gaussian exp(-(k (z_q - z_p) / z_p)^2), but symmetric in p and q),
// evaluated by Schraudolph's bit construction (within +6.1% of exp, exact at powers of two) and
// set to 0 below exp(-40); the blur's spatial weights exp(-o^2 / (2 sigma^2)) are exact.
// Deterministic: the result is a pure function of the inputs and settings, for any thread count
// (ao::ParallelFor with a fixed grain) and, for every stage (prepare, AO, upsampling, blur),
// bit-identical on every SIMD target and to the scalar twin. Throws ao::Error on invalid settings.
// Thread-safe (no shared mutable state besides Highway's dispatch choice).
HbaoResult RunHbao(const GBuffer& gbuffer, const HbaoSettings& settings);

// The buffers of a run (padded planes of both resolutions, about 30 floats per full-resolution
// pixel at half resolution), kept for the next run: a renderer's frame loop, a benchmark or
// `--repeat` then allocates nothing once the sizes settle. Fresh memory costs page faults (in
// this project's VM ~6 us per 4 KiB page, 11 ms for one 1600x1200 plane; planes of megabytes are
// asked for in 2 MiB pages, which cuts that to well under a millisecond where the kernel grants
// them). Results never depend on the workspace. Not thread-safe: one per concurrent caller.
class HbaoWorkspace {
 public:
  HbaoWorkspace();
  ~HbaoWorkspace();
  HbaoWorkspace(const HbaoWorkspace&) = delete;
  HbaoWorkspace& operator=(const HbaoWorkspace&) = delete;
  struct Buffers;  // defined in hbao.cpp
  Buffers& buffers() { return *buffers_; }
  double BytesHeld() const;  // the planes' storage now (for EstimateHbaoBytes' test)

 private:
  std::unique_ptr<Buffers> buffers_;
};

// The bytes RunHbao allocates for a width x height G-buffer with `settings` (the workspace's
// planes and the result; the small pattern tables aside), for memory checks before a run.
double EstimateHbaoBytes(int width, int height, const HbaoSettings& settings);

// RunHbao with `workspace`'s buffers, into `result`, whose planes are reused when their size
// already matches (every field is overwritten). Bit-identical to RunHbao(gbuffer, settings).
void RunHbao(const GBuffer& gbuffer, const HbaoSettings& settings, HbaoWorkspace& workspace, HbaoResult& result);

// The pipeline's two filters, exposed for tests and tools. Both use settings.blurSharpness and
// settings.implementation; sky pixels (by RunHbao's rule above) come out as exactly 1 whatever
// the input holds there, as from every stage of RunHbao.
// Separable cross-bilateral blur of a full-resolution AO image (settings.blurRadius; 0 = copy,
// sky set to 1).
// A constant image stays exactly constant. `ao` must match the G-buffer's size.
Plane CrossBilateralBlur(const Plane& ao, const GBuffer& gbuffer, const HbaoSettings& settings);
// Joint bilateral upsampling of a half-resolution AO image (ceil(W/2) x ceil(H/2), sample (i, j)
// at full-resolution pixel (2i, 2j)) guided by the full-resolution depth; where every weight
// vanishes, the sample nearest in log depth. Constant stays constant.
Plane JointBilateralUpsample(const Plane& lowAo, const GBuffer& gbuffer, const HbaoSettings& settings);

// --- SIMD target selection (process-wide) ---------------------------------------------------
// Names accepted by SelectSimdTarget: "auto", "scalar" (Highway's baseline scalar target: HWY_SCALAR
// in Debian's 1.0.3 build, EMU128 elsewhere), "sse4", "avx2", "avx3". "auto" may also pick
// targets outside this list (AVX3_DL, SSSE3) when compiled and supported.
// The targets of that list this build compiled and this CPU supports, best first.
std::vector<std::string> AvailableSimdTargets();
// Restricts dispatch to `name` (or the best available for "auto"). Throws ao::Error when the
// name is unknown or the target is not available. Not thread-safe: call from main() or tests.
void SelectSimdTarget(const std::string& name);
// Highway's name of the target the kernels dispatch to now (e.g. "AVX3", "AVX2", "SSE4", "SCALAR").
std::string ActiveSimdTarget();

// Parsers for the CLI/manifest names; throw ao::Error naming the text.
HbaoResolution ParseHbaoResolution(const std::string& text);  // "full" | "half"
HbaoNormals ParseHbaoNormals(const std::string& text);        // "gbuffer" | "reconstruct"
HbaoTangent ParseHbaoTangent(const std::string& text);        // "gradient" | "normal"
HbaoOffscreen ParseHbaoOffscreen(const std::string& text);    // "clamp" | "unoccluded"
int ParseHbaoPattern(const std::string& text);                // "none" -> 0, "NxN" -> N
SsaoMethod ParseSsaoMethod(const std::string& text);          // "hbao" | "gtao" | "gtao-bitmask" | "sao"
const char* Name(HbaoResolution v);
const char* Name(HbaoNormals v);
const char* Name(HbaoTangent v);
const char* Name(HbaoOffscreen v);
const char* Name(SsaoMethod v);

}  // namespace ao
