// HBAO pipeline (Bavoil, Sainz, Dimitrov 2008): prepares padded SoA planes from the G-buffer,
// runs the horizon kernel at full or half resolution, joint bilateral upsampling (Kopf et al.
// 2007) and the separable cross-bilateral blur, each stage timed; plus SIMD target selection.
#include "ao/hbao/hbao.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hwy/targets.h>

#include <glm/glm.hpp>

#include "ao/core/constants.h"
#include "ao/core/error.h"
#include "ao/core/parallel.h"
#include "ao/core/run_record.h"
#include "hbao_kernels.h"

namespace ao {

using namespace hbao_detail;

namespace {

constexpr int kRowGrain = 4;             // rows per ParallelFor chunk: fixed, so chunks never depend on threads
constexpr int kBlurBandRows = 128;       // rows per Y-pass block: its r warm-up rows cost r/128 of the pairs
constexpr int kFalloffTableSize = 1025;  // power:p table; linear interpolation error < 1e-6 * p^2

std::ptrdiff_t RoundUp(std::ptrdiff_t v, std::ptrdiff_t m) { return (v + m - 1) / m * m; }

// Uninitialised float storage. Planes of megabytes come in 2 MiB pages where the kernel offers
// them (Linux transparent huge pages on madvise): a fresh 4 KiB page costs a fault (~6 us in this
// project's VM, 11 ms for one 1600x1200 plane), a huge page one fault per 512 of them.
struct FreeFloats {
  void operator()(float* p) const { std::free(p); }
};
using FloatBuffer = std::unique_ptr<float[], FreeFloats>;
FloatBuffer AllocateFloats(std::size_t count) {
  constexpr std::size_t kHuge = std::size_t(2) << 20;
  std::size_t bytes = count * sizeof(float);
  const bool huge = bytes >= kHuge;
  bytes = RoundUp(std::ptrdiff_t(bytes), std::ptrdiff_t(huge ? kHuge : 64));
  float* p = static_cast<float*>(std::aligned_alloc(huge ? kHuge : 64, bytes));
  AO_CHECK(p != nullptr);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (huge) (void)madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure changes nothing
#endif
  return FloatBuffer(p);
}

// A float plane with `apronX` columns and `apronY` rows of apron on each side and a row stride that
// is a multiple of 16 floats. Storage is left uninitialised: the producers write every element
// the kernels read (rows up to RoundUp(width, 16) and the apron).
struct Padded {
  int width = 0, height = 0, apronX = 0, apronY = 0;
  std::ptrdiff_t stride = 0;
  FloatBuffer data;
  std::size_t capacity = 0;  // floats
  Padded() = default;
  Padded(int w, int h, int apX, int apY, std::ptrdiff_t minStride = 0) { Reset(w, h, apX, apY, minStride); }
  // Reshapes, keeping the storage when it is large enough (a workspace's buffers across runs).
  void Reset(int w, int h, int apX, int apY, std::ptrdiff_t minStride = 0) {
    width = w;
    height = h;
    apronX = apX;
    apronY = apY;
    stride = std::max(RoundUp(2 * std::ptrdiff_t(apX) + RoundUp(w, 16) + 16, 16), minStride);
    const std::size_t need = std::size_t(stride) * std::size_t(h + 2 * apY) + 16;
    if (need > capacity) {
      data.reset();
      data = AllocateFloats(need);
      capacity = need;
    }
  }
  float* Origin() { return data.get() + std::ptrdiff_t(apronY) * stride + apronX; }
  const float* Origin() const { return data.get() + std::ptrdiff_t(apronY) * stride + apronX; }
  float* Row(int y) { return Origin() + std::ptrdiff_t(y) * stride; }
  const float* Row(int y) const { return Origin() + std::ptrdiff_t(y) * stride; }
  // Sets columns [x0, x1) of rows [y0, y1) (apron coordinates allowed) to v.
  void Fill(int y0, int y1, std::ptrdiff_t x0, std::ptrdiff_t x1, float v) {
    for (int y = y0; y < y1; ++y) std::fill(Row(y) + x0, Row(y) + x1, v);
  }
  std::ptrdiff_t RowEnd() const { return stride - apronX; }  // one past the last column of a row
};

bool IsHit(const GBuffer& g, int x, int y) {
  const float z = g.depth(x, y);
  return z > 0.0f && std::isfinite(z) && !(g.id.SameSize(g.depth) && g.IsSky(x, y));
}

std::uint64_t SplitMix64(std::uint64_t v) {
  v += 0x9E3779B97F4A7C15ull;
  v = (v ^ (v >> 30)) * 0xBF58476D1CE4E5B9ull;
  v = (v ^ (v >> 27)) * 0x94D049BB133111EBull;
  return v ^ (v >> 31);
}
// Counter-based uniform in [0,1): hash of (seed, pattern entry, dimension).
double PatternUniform(std::uint64_t seed, int entry, int dim) {
  const std::uint64_t h = SplitMix64(SplitMix64(seed ^ 0x48424130ull) + std::uint64_t(entry) * 2 + std::uint64_t(dim));
  return double(h >> 11) * 0x1.0p-53;
}

void RunRows(std::int64_t rows, const std::function<void(int, int)>& body) {
  ParallelFor(0, rows, kRowGrain, [&](std::int64_t a, std::int64_t b) { body(int(a), int(b)); });
}

bool Twin(const HbaoSettings& s) { return s.implementation == HbaoImplementation::kScalarTwin; }

// Per-thread scratch of the SIMD blur (pair weights). Results never depend on which thread's
// buffer a block uses: every element a kernel reads it has written in the same call.
float* BlurScratch(std::size_t floats) {
  thread_local std::vector<float> scratch;
  if (scratch.size() < floats) scratch.resize(floats);
  return scratch.data();
}

// The filters' guide (hbao_kernels.h): s ln z on geometry, kGuideSky on sky and on the apron.
// `guide` has `apron` >= 16 columns and rows; with scale 2 also the AO-resolution guide (the
// samples (2i, 2j)) into lowGuide, and with aoDepth the AO-resolution depth, rows at aoStride.
void BuildGuides(const GBuffer& g, const HbaoSettings& s, int scale, Padded* guide, float* aoDepth, Padded* lowGuide,
                 std::ptrdiff_t aoStride) {
  PrepareArgs a;
  a.width = g.Width();
  a.height = g.Height();
  a.scale = scale;
  a.aoWidth = (a.width + scale - 1) / scale;
  a.depth = g.depth.data.data();
  a.id = g.id.SameSize(g.depth) ? g.id.data.data() : nullptr;
  a.guideScale = float(double(kGuideScalePerSharpness) * s.blurSharpness);
  a.guide = guide != nullptr ? guide->Origin() : nullptr;
  a.guideStride = guide != nullptr ? guide->stride : 0;
  a.aoDepth = aoDepth;
  a.lowGuide = lowGuide != nullptr ? lowGuide->Origin() : nullptr;
  a.aoStride = aoStride;
  const bool twin = Twin(s);
  const int w = a.aoWidth;
  RunRows(a.height, [&](int y0, int y1) {
    if (twin)
      PrepareRowsScalar(a, y0, y1);
    else
      PrepareRowsSimd(a, y0, y1);
    if (guide != nullptr) {
      for (int y = y0; y < y1; ++y) {
        std::fill(guide->Row(y) - guide->apronX, guide->Row(y), kGuideSky);
        std::fill(guide->Row(y) + a.width, guide->Row(y) + guide->RowEnd(), kGuideSky);
      }
    }
    if (lowGuide != nullptr) {  // the edge clamp min(i + 1, w - 1) of the upsampling, as columns
      for (int y = y0; y < y1; ++y)
        if (y % scale == 0) {
          float* row = lowGuide->Row(y / scale);
          std::fill(row + w, row + RoundUp(w, 16) + 16, row[w - 1]);
        }
    }
  });
  if (guide != nullptr) {
    guide->Fill(-guide->apronY, 0, -guide->apronX, guide->RowEnd(), kGuideSky);
    guide->Fill(a.height, a.height + guide->apronY, -guide->apronX, guide->RowEnd(), kGuideSky);
  }
}

}  // namespace

// Every buffer of a run (hbao.h): reshaped per run, reallocated only when a size grows.
struct HbaoWorkspace::Buffers {
  Padded depth, zu, zv;  // AO resolution
  Padded guide;          // full resolution (upsampling and blur); unused when neither runs
  Padded lowGuide;       // AO resolution, stride depth.stride (half resolution only)
  Padded ao, full, tmp;  // the AO, the upsampled AO, the blur's X pass
  std::vector<std::int64_t> rowSteps;
};
HbaoWorkspace::HbaoWorkspace() : buffers_(std::make_unique<Buffers>()) {}
HbaoWorkspace::~HbaoWorkspace() = default;
double HbaoWorkspace::BytesHeld() const {
  const Buffers& b = *buffers_;
  double floats = 0.0;
  for (const Padded* p : {&b.depth, &b.zu, &b.zv, &b.guide, &b.lowGuide, &b.ao, &b.full, &b.tmp})
    floats += double(p->capacity);
  return 4.0 * floats;
}

namespace {

// What the kernels read: AO-resolution depth and tangent slopes, the filters' guides, pattern tables.
struct Prepared {
  explicit Prepared(HbaoWorkspace::Buffers& b)
      : depth(b.depth), zu(b.zu), zv(b.zv), guide(b.guide), lowGuide(b.lowGuide), rowSteps(b.rowSteps) {}
  int width = 0, height = 0;
  int scale = 1;                               // full-res pixels per AO pixel
  Padded &depth, &zu, &zv, &guide, &lowGuide;  // HbaoWorkspace::Buffers
  std::vector<std::int64_t>& rowSteps;
  float kx = 0, cx = 0, ky = 0, cy = 0;              // position reconstruction (AoKernelArgs)
  float sinEpsilonBase = 0, sinEpsilonPerDepth = 0;  // AoKernelArgs
  float radiusScale = 0, maxRadiusPx = 1;            // AoKernelArgs
  bool perspective = true;
  std::vector<float> dirCos, dirSin, jitter, falloffTable;
  std::ptrdiff_t tableRowLen = 0;
  int patternSize = 1;
};

int BlurApron(const HbaoSettings& s) { return int(RoundUp(std::max(s.blurRadius, 1), 16)); }

void Prepare(const GBuffer& g, const HbaoSettings& s, bool needGuide, Prepared& p) {
  const Camera& cam = g.camera;
  const int W = g.Width(), H = g.Height();
  p.scale = s.resolution == HbaoResolution::kHalf ? 2 : 1;
  p.width = (W + p.scale - 1) / p.scale;
  p.height = (H + p.scale - 1) / p.scale;
  const int w = p.width, h = p.height, sc = p.scale;
  const double diag = std::sqrt(double(w) * w + double(h) * h) + 1.0;
  const double maxRadiusPx = std::min(s.maxRadiusPx, diag);
  const int apron = int(RoundUp(int(std::ceil(maxRadiusPx)) + 2, 16));
  const bool perspective = cam.projection == Projection::kPerspective;
  const bool clamp = s.offscreen == HbaoOffscreen::kClamp;

  // S = ((kx i + cx) g, (ky j + cy) g, -depth) reproduces Camera::ViewPosition at the full-res
  // pixel centre (s i + 0.5, s j + 0.5) of AO texel (i, j); g = depth (perspective) or 1.
  const double ex = perspective ? std::tan(0.5 * cam.yfovRad) * cam.Aspect() : 0.5 * cam.orthoHeight * cam.Aspect();
  const double ey = perspective ? std::tan(0.5 * cam.yfovRad) : 0.5 * cam.orthoHeight;
  const double kx = 2.0 * sc / W * ex, cx = (1.0 / W - 1.0) * ex;
  const double ky = -2.0 * sc / H * ey, cy = (1.0 - 1.0 / H) * ey;
  p.perspective = perspective;
  p.kx = float(kx);
  p.cx = float(cx);
  p.ky = float(ky);
  p.cy = float(cy);

  // One pass over the G-buffer: the guide, and the AO-resolution depth (half resolution reads the
  // top-left sample (2i, 2j) of each 2x2 block: a point sample, so every AO position is a real
  // G-buffer point, never an average that floats between a foreground and a background surface).
  p.depth.Reset(w, h, apron, apron);
  p.zu.Reset(w, h, 0, 0, p.depth.stride);
  p.zv.Reset(w, h, 0, 0, p.depth.stride);
  const int blurApron = BlurApron(s);
  if (needGuide) p.guide.Reset(W, H, blurApron, blurApron);
  if (sc == 2) p.lowGuide.Reset(w, h, 0, 0, p.depth.stride);
  BuildGuides(g, s, sc, needGuide ? &p.guide : nullptr, p.depth.Origin(), sc == 2 ? &p.lowGuide : nullptr,
              p.depth.stride);
  // Depth apron: replicated edges (clamp) or 0 = nothing there (unoccluded); columns first, then
  // the apron rows as copies of the first and last row (or 0).
  RunRows(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* row = p.depth.Row(y);
      std::fill(row - apron, row, clamp ? row[0] : 0.0f);
      std::fill(row + w, row + p.depth.RowEnd(), clamp ? row[w - 1] : 0.0f);
    }
  });
  RunRows(2 * apron, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) {
      const int y = r < apron ? r - apron : h + (r - apron);
      float* row = p.depth.Row(y) - apron;
      if (clamp)
        std::memcpy(row, p.depth.Row(y < 0 ? 0 : h - 1) - apron, sizeof(float) * std::size_t(p.depth.stride));
      else
        std::fill(row, row + p.depth.stride, 0.0f);
    }
  });

  TangentArgs t;
  t.width = w;
  t.height = h;
  t.stride = p.depth.stride;
  t.depth = p.depth.Origin();
  t.kx = p.kx;
  t.cx = p.cx;
  t.ky = p.ky;
  t.cy = p.cy;
  t.perspective = perspective;
  t.zu = p.zu.Origin();
  t.zv = p.zv.Origin();
  if (s.tangent == HbaoTangent::kNormal) {
    t.source = s.normals == HbaoNormals::kGBuffer ? kTangentGBufferNormal : kTangentFaceNormal;
    t.nx = g.nx.data.data();
    t.ny = g.ny.data.data();
    t.nz = g.nz.data.data();
    t.normalStride = W;
    t.normalScale = sc;
  }
  const bool twin = Twin(s);
  RunRows(h, [&](int j0, int j1) {
    if (twin)
      TangentRowsScalar(t, j0, j1);
    else
      TangentRowsSimd(t, j0, j1);
  });

  // Radius in AO pixels: R * PixelsPerUnit(depth) / scale = radiusScale / depth (perspective).
  const double ppu = perspective ? double(H) / (2.0 * std::tan(0.5 * cam.yfovRad)) : double(H) / cam.orthoHeight;
  p.radiusScale = float(s.radiusWorld * ppu / sc);
  p.maxRadiusPx = float(maxRadiusPx);

  // epsilon = 8u (D/F + 1) at the pixel's own depth D (kSinEpsilonUlps): D/F is the constant
  // H / (2 ey sc) for perspective (folded into the base, clamped here exactly as the kernels
  // clamp) and D / F with F = 2 ey sc / H world units per AO pixel for orthographic.
  const double ulps = kSinEpsilonUlps * 0x1.0p-24;
  const double footprintsPerDepth = double(H) / (2.0 * ey * sc);  // perspective: D/F; ortho: 1/F
  if (perspective) {
    p.sinEpsilonBase =
        float(std::clamp(ulps * (footprintsPerDepth + 1.0), double(kSinEpsilonMin), double(kSinEpsilonMax)));
    p.sinEpsilonPerDepth = 0.0f;
  } else {
    p.sinEpsilonBase = float(ulps);
    p.sinEpsilonPerDepth = float(ulps * footprintsPerDepth);
  }

  // Pattern tables: entry (x % N, y % N) has a rotation and a jitter in (0, 1]. HBAO: Nd
  // directions 2 pi / Nd apart, rotation in [0, 2 pi / Nd); GTAO: Nd slices pi / Nd apart,
  // rotation in [0, pi / Nd); SAO: N spiral angles 2 pi tau (i + 0.5) / N, rotation in [0, 2 pi).
  const int n = s.patternSize > 0 ? s.patternSize : 1;
  p.patternSize = n;
  p.tableRowLen = RoundUp(w, 16);
  const bool gtao = s.method == SsaoMethod::kGtao || s.method == SsaoMethod::kGtaoBitmask;
  const bool sao = s.method == SsaoMethod::kSao;
  const int nd = sao ? s.sao.samples : s.directions;
  const double span = gtao ? kPi / nd : sao ? 2.0 * kPi : 2.0 * kPi / nd;  // the rotation's range
  auto angle = [&](int dir) {
    if (sao) return 2.0 * kPi * s.sao.spiralTurns * (dir + 0.5) / nd;
    return (gtao ? kPi : 2.0 * kPi) * dir / nd;
  };
  p.dirCos.assign(std::size_t(n) * nd * p.tableRowLen, 0.0f);
  p.dirSin.assign(p.dirCos.size(), 0.0f);
  p.jitter.assign(std::size_t(n) * p.tableRowLen, 1.0f);
  for (int pj = 0; pj < n; ++pj) {
    for (int e = 0; e < n; ++e) {
      const int entry = pj * n + e;
      const double rot = s.patternSize > 0 ? PatternUniform(s.patternSeed, entry, 0) * span : 0.0;
      const float jit = float(s.patternSize > 0 ? 1.0 - PatternUniform(s.patternSeed, entry, 1) : 1.0);
      for (std::ptrdiff_t x = e; x < p.tableRowLen; x += n) p.jitter[std::size_t(pj) * p.tableRowLen + x] = jit;
      for (int dir = 0; dir < nd; ++dir) {
        const double theta = angle(dir) + rot;
        const float c = float(std::cos(theta)), sn = float(std::sin(theta));
        const std::size_t t0 = (std::size_t(pj) * nd + dir) * p.tableRowLen;
        for (std::ptrdiff_t x = e; x < p.tableRowLen; x += n) {
          p.dirCos[t0 + x] = c;
          p.dirSin[t0 + x] = sn;
        }
      }
    }
  }
  if (s.falloff.kind == Falloff::Kind::kPower) {
    p.falloffTable.resize(kFalloffTableSize);
    for (int i = 0; i < kFalloffTableSize; ++i)
      p.falloffTable[i] = float(1.0 - std::pow(double(i) / (kFalloffTableSize - 1), s.falloff.power));
  }
}

// The horizon search into `out` (AO resolution, rows up to RoundUp(width, 16)); returns the
// samples taken (directions x the steps of every working pixel).
std::int64_t RunAo(const Prepared& p, const HbaoSettings& s, float* out, std::ptrdiff_t outStride) {
  AoKernelArgs a;
  a.width = p.width;
  a.height = p.height;
  a.stride = p.depth.stride;
  a.depth = p.depth.Origin();
  a.kx = p.kx;
  a.cx = p.cx;
  a.ky = p.ky;
  a.cy = p.cy;
  a.perspective = p.perspective;
  a.sinEpsilonBase = p.sinEpsilonBase;
  a.sinEpsilonPerDepth = p.sinEpsilonPerDepth;
  a.zu = p.zu.Origin();
  a.zv = p.zv.Origin();
  a.radiusScale = p.radiusScale;
  a.maxRadiusPx = p.maxRadiusPx;
  a.directions = s.directions;
  a.steps = s.steps;
  a.patternSize = p.patternSize;
  a.tableRowLen = p.tableRowLen;
  a.dirCos = p.dirCos.data();
  a.dirSin = p.dirSin.data();
  a.jitter = p.jitter.data();
  const double r = s.radiusWorld;
  const bool finite = std::isfinite(r);
  a.radius2 = finite ? float(r * r) : INFINITY;
  a.invRadius2 = finite ? float(1.0 / (r * r)) : 0.0f;
  a.invRadius = finite ? float(1.0 / r) : 0.0f;
  a.cosBias = float(std::cos(s.angleBiasRad));
  a.sinBias = float(std::sin(s.angleBiasRad));
  a.falloff = kFalloffNone;
  if (finite) {
    switch (s.falloff.kind) {
      case Falloff::Kind::kNone:
        a.falloff = kFalloffNone;
        break;
      case Falloff::Kind::kQuadratic:
        a.falloff = kFalloffQuadratic;
        break;
      case Falloff::Kind::kLinear:
        a.falloff = kFalloffLinear;
        break;
      case Falloff::Kind::kPower:
        a.falloff = kFalloffTable;
        a.falloffTable = p.falloffTable.data();
        a.falloffTableSize = int(p.falloffTable.size());
        break;
    }
  }
  a.out = out;
  a.outStride = outStride;
  std::vector<std::int64_t>& rowSteps = p.rowSteps;
  rowSteps.assign(std::size_t(p.height), 0);
  a.rowSteps = rowSteps.data();
  const bool twin = Twin(s);
  std::int64_t steps = 0;
  switch (s.method) {
    case SsaoMethod::kHbao:
      RunRows(p.height, [&](int y0, int y1) {
        if (twin)
          AoRowsScalar(a, y0, y1);
        else
          AoRowsSimd(a, y0, y1);
      });
      for (std::int64_t v : rowSteps) steps += v;  // integers: any order gives the same sum
      return steps * s.directions;
    case SsaoMethod::kGtao:
    case SsaoMethod::kGtaoBitmask: {
      GtaoParams g;
      g.bitmask = s.method == SsaoMethod::kGtaoBitmask;
      g.thickness = float(s.EffectiveThickness());
      g.sectors = s.gtao.sectors;
      RunRows(p.height, [&](int y0, int y1) {
        if (twin)
          GtaoRowsScalar(a, g, y0, y1);
        else
          GtaoRowsSimd(a, g, y0, y1);
      });
      break;
    }
    case SsaoMethod::kSao: {
      a.directions = s.sao.samples;
      SaoParams sp;
      sp.bias = float(s.sao.bias);
      sp.intensityOverN = float(s.sao.intensity / s.sao.samples);
      RunRows(p.height, [&](int y0, int y1) {
        if (twin)
          SaoRowsScalar(a, sp, y0, y1);
        else
          SaoRowsSimd(a, sp, y0, y1);
      });
      break;
    }
  }
  for (std::int64_t v : rowSteps) steps += v;  // the kernels count samples themselves
  return steps;
}

// Gives `p` the size w x h, keeping its storage (and contents) when the size is already right.
void Reshape(Plane& p, int w, int h) {
  if (p.width != w || p.height != h) p = Plane(w, h);
}

// Copies rows [0, height) x [0, width) of a padded plane into a dense one.
void ToPlane(const float* origin, std::ptrdiff_t stride, int width, int height, Plane& out) {
  Reshape(out, width, height);
  RunRows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      std::memcpy(&out(0, y), origin + std::ptrdiff_t(y) * stride, sizeof(float) * std::size_t(width));
  });
}

// Joint bilateral upsampling (Kopf, Cohen, Lischinski, Uyttendaele 2007, eq. 2):
// A(p) = sum_q A_low(q) f(|p - q|) g(L(p), L(q)) / k_p over the 2x2 low-resolution samples around p,
// with f the bilinear tent (the separable spatial kernel of a 2x upsampling) and g the range weight
// of the blur (hbao_kernels.h); the full-resolution guide L guides. Written as A(q0) + sum w (A(q) -
// A(q0)) / sum w so a constant image stays exactly constant. When every weight vanishes (p lies on
// a surface none of its low-res neighbours saw) the neighbour closest in log depth is taken.
// `lowAo` (stride lowStride, like lowGuide) holds 1 on sky samples and the edge clamp columns;
// writes rows [0, H) of `out`, columns up to 2 RoundUp(w, 16), with the guide's stride.
void Upsample(const float* lowAo, const Padded& lowGuide, const Padded& guide, const HbaoSettings& s, int W, int H,
              float* out) {
  UpsampleArgs a;
  a.width = W;
  a.height = H;
  a.lowWidth = (W + 1) / 2;
  a.lowHeight = (H + 1) / 2;
  a.lowAo = lowAo;
  a.lowGuide = lowGuide.Origin();
  a.lowStride = lowGuide.stride;
  a.guide = guide.Origin();
  a.out = out;
  a.stride = guide.stride;
  const bool twin = Twin(s);
  RunRows(H, [&](int y0, int y1) {
    if (twin)
      UpsampleRowsScalar(a, y0, y1);
    else
      UpsampleRowsSimd(a, y0, y1);
  });
}

// Separable cross-bilateral blur (X then Y) of `src` (full resolution, the guide's stride and
// apron; its apron is set here) into the dense plane `out`, clamped to [0, 1], sky 1; `tmp` holds
// the X pass.
void Blur(Padded& src, const Padded& guide, const HbaoSettings& s, Padded& tmp, Plane& out) {
  const int W = guide.width, H = guide.height;
  const int r = s.blurRadius;
  AO_CHECK(r >= 1 && src.stride == guide.stride && src.apronX >= r && src.apronY >= r && guide.apronY >= r);
  tmp.Reset(W, H, src.apronX, src.apronY);
  AO_CHECK(tmp.stride == guide.stride);
  // Gaussian of sigma = (radius + 1) / 2, as in NVIDIA's HBAO blur (the kernel's edge at ~2 sigma).
  const double sigma = 0.5 * (r + 1);
  std::vector<float> spatial(std::size_t(r) + 1);
  for (int o = 0; o <= r; ++o) spatial[o] = float(std::exp(-double(o) * o / (2.0 * sigma * sigma)));
  BlurKernelArgs args;
  args.width = W;
  args.height = H;
  args.stride = guide.stride;
  args.guide = guide.Origin();
  args.radius = r;
  args.spatial = spatial.data();
  const bool twin = Twin(s);
  // X pass: src's apron columns are finite (weight 0 there: the guide is sky), its rows set here.
  args.src = src.Origin();
  args.dst = tmp.Origin();
  const std::size_t xScratch = BlurXScratchFloats(args);
  RunRows(H, [&](int y0, int y1) {
    src.Fill(y0, y1, -src.apronX, 0, 1.0f);
    src.Fill(y0, y1, W, src.RowEnd(), 1.0f);
    if (twin)
      BlurXRowsScalar(args, y0, y1);
    else
      BlurXRowsSimd(args, y0, y1, BlurScratch(xScratch));
  });
  // Y pass: reads r rows of tmp's apron (finite, weight 0).
  tmp.Fill(-tmp.apronY, 0, 0, RoundUp(W, 16), 1.0f);
  tmp.Fill(H, H + tmp.apronY, 0, RoundUp(W, 16), 1.0f);
  Reshape(out, W, H);
  args.src = tmp.Origin();
  args.dst = nullptr;
  args.out = out.data.data();
  if (twin) {
    RunRows(H, [&](int y0, int y1) { BlurYRowsScalar(args, y0, y1); });
  } else {
    const std::size_t yScratch = BlurYScratchFloats(args);
    const int strips = int((RoundUp(W, 16) + kBlurStrip - 1) / kBlurStrip);
    const int bands = (H + kBlurBandRows - 1) / kBlurBandRows;
    ParallelFor(0, std::int64_t(strips) * bands, 1, [&](std::int64_t b0, std::int64_t b1) {
      for (std::int64_t b = b0; b < b1; ++b) {
        const int band = int(b / strips), strip = int(b % strips);
        const int y0 = band * kBlurBandRows, y1 = std::min(H, y0 + kBlurBandRows);
        const int x0 = strip * kBlurStrip, x1 = int(std::min<std::ptrdiff_t>(RoundUp(W, 16), x0 + kBlurStrip));
        BlurYBlockSimd(args, y0, y1, x0, x1, BlurScratch(yScratch));
      }
    });
  }
}

// A copy of `ao` with the guide's stride and apron (the blur's input).
Padded PadLike(const Plane& ao, const Padded& guide) {
  Padded p(ao.width, ao.height, guide.apronX, guide.apronY);
  AO_CHECK(p.stride == guide.stride);
  RunRows(ao.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) std::memcpy(p.Row(y), &ao(0, y), sizeof(float) * std::size_t(ao.width));
  });
  return p;
}

}  // namespace

Plane CrossBilateralBlur(const Plane& ao, const GBuffer& gbuffer, const HbaoSettings& settings) {
  settings.Validate();
  AO_CHECK(ao.SameSize(gbuffer.depth));
  if (settings.blurRadius == 0) {
    Plane out = ao;  // radius 0 copies, but sky still comes out as 1 like every other stage
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x)
        if (!IsHit(gbuffer, x, y)) out(x, y) = 1.0f;
    return out;
  }
  const int apron = BlurApron(settings);
  Padded guide(gbuffer.Width(), gbuffer.Height(), apron, apron);
  BuildGuides(gbuffer, settings, 1, &guide, nullptr, nullptr, 0);
  Padded src = PadLike(ao, guide), tmp;
  Plane out;
  Blur(src, guide, settings, tmp, out);
  return out;
}

Plane JointBilateralUpsample(const Plane& lowAo, const GBuffer& gbuffer, const HbaoSettings& settings) {
  settings.Validate();
  const int W = gbuffer.Width(), H = gbuffer.Height();
  const int w = (W + 1) / 2, h = (H + 1) / 2;
  AO_CHECK(lowAo.width == w && lowAo.height == h);
  Padded guide(W, H, 16, 16);
  Padded lowGuide(w, h, 0, 0);
  BuildGuides(gbuffer, settings, 2, &guide, nullptr, &lowGuide, lowGuide.stride);
  Padded low(w, h, 0, 0, lowGuide.stride);
  for (int j = 0; j < h; ++j) {
    float* row = low.Row(j);
    const float* lg = lowGuide.Row(j);
    for (int i = 0; i < w; ++i) row[i] = lg[i] < kGuideSky ? lowAo(i, j) : 1.0f;  // sky samples hold 1
    std::fill(row + w, row + RoundUp(w, 16) + 16, row[w - 1]);
  }
  Padded full(W, H, 16, 16);
  Upsample(low.Origin(), lowGuide, guide, settings, W, H, full.Origin());
  Plane out;
  ToPlane(full.Origin(), full.stride, W, H, out);
  return out;
}

void HbaoSettings::Validate() const {
  auto bad = [](const char* field, const std::string& why) {
    throw Error(fmt::format("hbao setting '{}': {}", field, why));
  };
  if (directions < 1 || directions > 256) bad("directions", fmt::format("{} is outside [1, 256]", directions));
  if (steps < 1 || steps > 1024) bad("steps", fmt::format("{} is outside [1, 1024]", steps));
  if (!(radiusWorld > 0.0)) bad("radius", fmt::format("{} must be positive (or inf)", radiusWorld));
  if (!(maxRadiusPx >= 1.0 && maxRadiusPx <= 4096.0))
    bad("max-radius-px", fmt::format("{} is outside [1, 4096]", maxRadiusPx));
  if (!(angleBiasRad >= 0.0 && angleBiasRad < 0.5 * kPi))
    bad("angle-bias-deg", fmt::format("{} deg is outside [0, 90)", angleBiasRad * 180.0 / kPi));
  if (falloff.kind == Falloff::Kind::kPower && !(falloff.power > 0.0 && std::isfinite(falloff.power)))
    bad("falloff", "the power must be positive and finite");
  if (blurRadius < 0 || blurRadius > 64) bad("blur-radius", fmt::format("{} is outside [0, 64]", blurRadius));
  if (!(blurSharpness >= 0.0 && blurSharpness <= 1e4))
    bad("blur-sharpness", fmt::format("{} is outside [0, 1e4]", blurSharpness));
  if (patternSize < 0 || patternSize > 64) bad("pattern", fmt::format("{} is outside [0, 64]", patternSize));
  if (method != SsaoMethod::kHbao) {
    auto badMethod = [&](const char* field, const std::string& why) {
      throw Error(fmt::format("{} setting '{}': {}", Name(method), field, why));
    };
    if (angleBiasRad != 0.0) badMethod("angle-bias-deg", "only HBAO takes an angle bias (use 0)");
    if (falloff.kind != Falloff::Kind::kNone) badMethod("falloff", "only HBAO takes a falloff (use none)");
    if (method == SsaoMethod::kGtaoBitmask) {
      if (!(gtao.thicknessWorld >= 0.0))
        badMethod("thickness", fmt::format("{} must be positive, inf, or 0 for half the radius", gtao.thicknessWorld));
      if (gtao.sectors < 1 || gtao.sectors > 32)
        badMethod("sectors", fmt::format("{} is outside [1, 32]", gtao.sectors));
    }
    if (method == SsaoMethod::kSao) {
      if (!std::isfinite(radiusWorld)) badMethod("radius", "the estimator's falloff 1 - |v|^2/R^2 needs a finite R");
      if (sao.samples < 1 || sao.samples > 1024)
        badMethod("samples", fmt::format("{} is outside [1, 1024]", sao.samples));
      if (!(sao.spiralTurns > 0.0 && sao.spiralTurns <= 1024.0))
        badMethod("spiral-turns", fmt::format("{} is outside (0, 1024]", sao.spiralTurns));
      if (!(sao.bias >= 0.0 && sao.bias < 1.0)) badMethod("bias", fmt::format("{} is outside [0, 1)", sao.bias));
      if (!(sao.intensity >= 0.0 && sao.intensity <= 100.0))
        badMethod("intensity", fmt::format("{} is outside [0, 100]", sao.intensity));
    }
  }
}

double EstimateHbaoBytes(int W, int H, const HbaoSettings& s) {
  // The planes RunHbao allocates (HbaoWorkspace::Buffers, by the sizes Prepare and RunHbao give
  // them) plus the result's two planes; not the pattern tables (N^2 (2 Nd + 1) rows of the AO
  // width: 0.07% of the rest at 1600x1200).
  auto plane = [](int w, int h, int apX, int apY, std::ptrdiff_t minStride = 0) {
    const std::ptrdiff_t stride = std::max(RoundUp(2 * std::ptrdiff_t(apX) + RoundUp(w, 16) + 16, 16), minStride);
    return double(stride) * double(h + 2 * apY) + 16.0;
  };
  const int sc = s.resolution == HbaoResolution::kHalf ? 2 : 1;
  const int w = (W + sc - 1) / sc, h = (H + sc - 1) / sc;
  const bool half = sc == 2, blur = s.blurRadius > 0;
  const double diag = std::sqrt(double(w) * w + double(h) * h) + 1.0;
  const int apron = int(RoundUp(int(std::ceil(std::min(s.maxRadiusPx, diag))) + 2, 16));
  const int blurApron = BlurApron(s);
  const std::ptrdiff_t depthStride =
      std::max(RoundUp(2 * std::ptrdiff_t(apron) + RoundUp(w, 16) + 16, 16), std::ptrdiff_t(0));
  double floats = plane(w, h, apron, apron) + 2.0 * plane(w, h, 0, 0, depthStride);  // depth, zu, zv
  if (half || blur) floats += plane(W, H, blurApron, blurApron);                     // guide
  if (half)
    floats += plane(w, h, 0, 0, depthStride) * 2.0 + plane(W, H, blurApron, blurApron);  // low guide, ao, full
  else
    floats += blur ? plane(W, H, blurApron, blurApron) : plane(W, H, 0, 0);  // ao
  if (blur) floats += plane(W, H, blurApron, blurApron);                     // the X pass
  floats += double(W) * H + double(w) * h;                                   // the result
  return 4.0 * floats;
}

double HbaoSettings::EffectiveThickness() const {
  return gtao.thicknessWorld > 0.0 ? gtao.thicknessWorld : 0.5 * radiusWorld;
}

HbaoResult RunHbao(const GBuffer& gbuffer, const HbaoSettings& settings) {
  HbaoWorkspace workspace;
  HbaoResult result;
  RunHbao(gbuffer, settings, workspace, result);
  return result;
}

void RunHbao(const GBuffer& gbuffer, const HbaoSettings& settings, HbaoWorkspace& workspace, HbaoResult& result) {
  settings.Validate();
  gbuffer.camera.Validate("hbao: G-buffer");
  if (gbuffer.Width() != gbuffer.camera.width || gbuffer.Height() != gbuffer.camera.height || gbuffer.depth.empty())
    throw Error("hbao: the G-buffer's depth plane does not match its camera");
  if (settings.tangent == HbaoTangent::kNormal && settings.normals == HbaoNormals::kGBuffer &&
      (!gbuffer.nx.SameSize(gbuffer.depth) || !gbuffer.ny.SameSize(gbuffer.depth) ||
       !gbuffer.nz.SameSize(gbuffer.depth)))
    throw Error("hbao: --normals gbuffer needs the G-buffer's N channels");
  HbaoWorkspace::Buffers& b = workspace.buffers();
  result.target = Twin(settings) ? "scalar-twin" : SimdTargetName();
  const int W = gbuffer.Width(), H = gbuffer.Height();
  const bool half = settings.resolution == HbaoResolution::kHalf;
  const bool blur = settings.blurRadius > 0;
  const double t0 = NowMs();
  Prepared p(b);
  Prepare(gbuffer, settings, half || blur, p);
  const double t1 = NowMs();
  // Half resolution: the AO goes to a low-res plane with the low guide's stride (the upsampling
  // reads both); full resolution: straight into the blur's input.
  if (half)
    b.ao.Reset(p.width, p.height, 0, 0, p.depth.stride);
  else if (blur)
    b.ao.Reset(W, H, p.guide.apronX, p.guide.apronY);
  else
    b.ao.Reset(W, H, 0, 0);
  result.samples = RunAo(p, settings, b.ao.Origin(), b.ao.stride);
  ToPlane(b.ao.Origin(), b.ao.stride, p.width, p.height, result.rawAccessibility);
  const double t2 = NowMs();
  if (half) {
    RunRows(p.height, [&](int y0, int y1) {  // the edge clamp columns (UpsampleArgs)
      for (int y = y0; y < y1; ++y)
        std::fill(b.ao.Row(y) + p.width, b.ao.Row(y) + RoundUp(p.width, 16) + 16, b.ao.Row(y)[p.width - 1]);
    });
    b.full.Reset(W, H, p.guide.apronX, p.guide.apronY);
    Upsample(b.ao.Origin(), p.lowGuide, p.guide, settings, W, H, b.full.Origin());
  }
  const double t3 = NowMs();
  Padded& beforeBlur = half ? b.full : b.ao;
  if (blur)
    Blur(beforeBlur, p.guide, settings, b.tmp, result.accessibility);
  else if (half)
    ToPlane(b.full.Origin(), b.full.stride, W, H, result.accessibility);
  else
    result.accessibility = result.rawAccessibility;
  const double t4 = NowMs();
  result.timings.prepareMs = t1 - t0;
  result.timings.aoMs = t2 - t1;
  result.timings.upsampleMs = t3 - t2;
  result.timings.blurMs = t4 - t3;
  result.timings.totalMs = t4 - t0;
  // Compulsory traffic, each plane once (HbaoTraffic).
  const double px = double(W) * H, apx = double(p.width) * p.height, f = sizeof(float);
  const double idBytes = gbuffer.id.SameSize(gbuffer.depth) ? f : 0.0;
  // The G-buffer's normals, read at AO resolution for normal tangents.
  const bool readsNormals = settings.tangent == HbaoTangent::kNormal && settings.normals == HbaoNormals::kGBuffer;
  result.traffic.prepareBytes = (f + idBytes) * px + (half || blur ? f * px : 0.0) + f * apx * (half ? 2.0 : 1.0) +
                                3.0 * f * apx +  // G-buffer in; guide, depth (+ low guide) out; tangents
                                (readsNormals ? 3.0 * f * apx : 0.0);
  result.traffic.aoBytes = 4.0 * f * apx + 2.0 * f * apx;  // depth, zu, zv in, AO out; the raw copy
  result.traffic.upsampleBytes = half ? 2.0 * f * apx + 2.0 * f * px : 0.0;
  result.traffic.blurBytes = blur ? 6.0 * f * px : 0.0;  // X: AO, guide in, tmp out; Y: the same
}

// --- SIMD target selection ------------------------------------------------------------------

namespace {
struct NamedTarget {
  const char* name;
  std::int64_t bits;
};
// HWY_BASELINE_SCALAR is EMU128 in Debian's 1.0.3 build (SCALAR only with HWY_COMPILE_ONLY_SCALAR).
constexpr NamedTarget kTargets[] = {
    {"avx3", HWY_AVX3}, {"avx2", HWY_AVX2}, {"sse4", HWY_SSE4}, {"scalar", HWY_BASELINE_SCALAR}};

std::int64_t Compiled() { return HWY_TARGETS; }
std::int64_t gDisabled = 0;  // the mask passed to hwy::DisableTargets by the last selection

void ApplyDisabled(std::int64_t disabled) {
  gDisabled = disabled;
  hwy::DisableTargets(disabled);
  // 1.0.3 quirk (STYLE.md): SupportedTargets() resets dispatch to the full CPU set, so re-apply.
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}
}  // namespace

std::vector<std::string> AvailableSimdTargets() {
  const std::int64_t previous = gDisabled;
  hwy::DisableTargets(0);
  const std::int64_t supported = hwy::SupportedTargets();
  std::vector<std::string> out;
  for (const NamedTarget& t : kTargets)
    if ((t.bits & supported & Compiled()) != 0) out.push_back(t.name);
  ApplyDisabled(previous);
  return out;
}

void SelectSimdTarget(const std::string& name) {
  if (name == "auto") {
    ApplyDisabled(0);
    return;
  }
  const NamedTarget* chosen = nullptr;
  for (const NamedTarget& t : kTargets)
    if (name == t.name) chosen = &t;
  if (chosen == nullptr) throw Error(fmt::format("--simd '{}' is not one of auto, scalar, sse4, avx2, avx3", name));
  const std::vector<std::string> available = AvailableSimdTargets();
  if (std::find(available.begin(), available.end(), name) == available.end())
    throw Error(fmt::format("--simd {}: this build or CPU does not provide it (available: {})", name,
                            fmt::join(available, ", ")));
  // Disable every other target, including better ones such as AVX3_DL.
  ApplyDisabled(~chosen->bits);
}

std::string ActiveSimdTarget() { return SimdTargetName(); }

// --- names ----------------------------------------------------------------------------------

HbaoResolution ParseHbaoResolution(const std::string& t) {
  if (t == "full") return HbaoResolution::kFull;
  if (t == "half") return HbaoResolution::kHalf;
  throw Error(fmt::format("hbao resolution '{}' is not one of full, half", t));
}
HbaoNormals ParseHbaoNormals(const std::string& t) {
  if (t == "gbuffer") return HbaoNormals::kGBuffer;
  if (t == "reconstruct") return HbaoNormals::kReconstruct;
  throw Error(fmt::format("hbao normals '{}' is not one of gbuffer, reconstruct", t));
}
HbaoTangent ParseHbaoTangent(const std::string& t) {
  if (t == "gradient") return HbaoTangent::kGradient;
  if (t == "normal") return HbaoTangent::kNormal;
  throw Error(fmt::format("hbao tangent '{}' is not one of gradient, normal", t));
}
HbaoOffscreen ParseHbaoOffscreen(const std::string& t) {
  if (t == "clamp") return HbaoOffscreen::kClamp;
  if (t == "unoccluded") return HbaoOffscreen::kUnoccluded;
  throw Error(fmt::format("hbao offscreen '{}' is not one of clamp, unoccluded", t));
}
int ParseHbaoPattern(const std::string& t) {
  if (t == "none") return 0;
  const std::size_t xPos = t.find('x');
  if (xPos != std::string::npos && xPos > 0) {
    const std::string a = t.substr(0, xPos), b = t.substr(xPos + 1);
    if (a == b && a.find_first_not_of("0123456789") == std::string::npos && a.size() <= 2) {
      const int n = std::stoi(a);
      if (n >= 1 && n <= 64) return n;
    }
  }
  throw Error(fmt::format("hbao pattern '{}' is not 'none' or NxN with N in [1, 64]", t));
}
const char* Name(HbaoResolution v) { return v == HbaoResolution::kFull ? "full" : "half"; }
const char* Name(HbaoNormals v) { return v == HbaoNormals::kGBuffer ? "gbuffer" : "reconstruct"; }
const char* Name(HbaoTangent v) { return v == HbaoTangent::kGradient ? "gradient" : "normal"; }
const char* Name(HbaoOffscreen v) { return v == HbaoOffscreen::kClamp ? "clamp" : "unoccluded"; }
const char* Name(SsaoMethod v) {
  switch (v) {
    case SsaoMethod::kHbao:
      return "hbao";
    case SsaoMethod::kGtao:
      return "gtao";
    case SsaoMethod::kGtaoBitmask:
      return "gtao-bitmask";
    case SsaoMethod::kSao:
      return "sao";
  }
  return "?";
}
SsaoMethod ParseSsaoMethod(const std::string& t) {
  for (SsaoMethod m : {SsaoMethod::kHbao, SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask, SsaoMethod::kSao})
    if (t == Name(m)) return m;
  throw Error(fmt::format("unknown screen-space method '{}' (hbao, gtao, gtao-bitmask, sao)", t));
}

}  // namespace ao
