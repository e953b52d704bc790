// HBAO pipeline (Bavoil, Sainz, Dimitrov 2008): prepares padded SoA planes from the G-buffer,
// runs the horizon kernel at full or half resolution, joint bilateral upsampling (Kopf et al.
// 2007) and the separable cross-bilateral blur, each stage timed; plus SIMD target selection.
#include "ao/hbao/hbao.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <glm/glm.hpp>
#include <hwy/targets.h>

#include "ao/core/error.h"
#include "ao/core/parallel.h"
#include "ao/core/run_record.h"
#include "hbao_kernels.h"

namespace ao {

using namespace hbao_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRowGrain = 4;  // rows per ParallelFor chunk: fixed, so chunks never depend on threads
constexpr int kFalloffTableSize = 1025;  // power:p table; linear interpolation error < 1e-6 * p^2

std::ptrdiff_t RoundUp(std::ptrdiff_t v, std::ptrdiff_t m) { return (v + m - 1) / m * m; }

// A float plane with `apronX` columns and `apronY` rows of apron on each side and a row stride that
// is a multiple of 16 floats. Storage is left uninitialised: the producers write every element
// the kernels read (rows up to RoundUp(width, 16) and the apron).
struct Padded {
  int width = 0, height = 0, apronX = 0, apronY = 0;
  std::ptrdiff_t stride = 0;
  std::unique_ptr<float[]> data;
  Padded() = default;
  Padded(int w, int h, int apX, int apY, std::ptrdiff_t minStride = 0) : width(w), height(h), apronX(apX), apronY(apY) {
    stride = std::max(RoundUp(2 * std::ptrdiff_t(apX) + RoundUp(w, 16), 16), minStride);
    data.reset(new float[std::size_t(stride) * std::size_t(h + 2 * apY) + 16]);
  }
  float* Origin() { return data.get() + std::ptrdiff_t(apronY) * stride + apronX; }
  const float* Origin() const { return data.get() + std::ptrdiff_t(apronY) * stride + apronX; }
  float* Row(int y) { return Origin() + std::ptrdiff_t(y) * stride; }
  const float* Row(int y) const { return Origin() + std::ptrdiff_t(y) * stride; }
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

// What the kernels read: AO-resolution positions, tangent frames, step lengths, pattern tables.
struct Prepared {
  int width = 0, height = 0;
  int scale = 1;  // full-res pixels per AO pixel
  Padded depth, tux, tuy, tuz, tvx, tvy, tvz, step;
  float kx = 0, cx = 0, ky = 0, cy = 0;  // position reconstruction (AoKernelArgs)
  float sinEpsilonBase = 0, sinEpsilonPerDepth = 0;  // AoKernelArgs
  bool perspective = true;
  Plane depthAo;  // AO-resolution depth (0 = sky), the upsampling guide of the half-res samples
  std::vector<float> dirCos, dirSin, jitter, falloffTable;
  std::ptrdiff_t tableRowLen = 0;
  int patternSize = 1;
};

void RunRows(std::int64_t rows, const std::function<void(int, int)>& body) {
  ParallelFor(0, rows, kRowGrain, [&](std::int64_t a, std::int64_t b) { body(int(a), int(b)); });
}

Prepared Prepare(const GBuffer& g, const HbaoSettings& s) {
  Prepared p;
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

  // Half resolution reads a half-resolution depth: the top-left sample (2i, 2j) of each 2x2
  // block (a point sample, so every AO position is a real G-buffer point, never an average that
  // floats between a foreground and a background surface). Sky is 0.
  p.depthAo = Plane(w, h, 0.0f);
  RunRows(h, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < w; ++i) p.depthAo(i, j) = IsHit(g, i * sc, j * sc) ? g.depth(i * sc, j * sc) : 0.0f;
  });
  p.depth = Padded(w, h, apron, apron);
  for (Padded* q : {&p.tux, &p.tuy, &p.tuz, &p.tvx, &p.tvy, &p.tvz, &p.step}) *q = Padded(w, h, apron, 0, p.depth.stride);
  // Depth with its apron: replicated edges (clamp) or 0 = nothing there (unoccluded).
  RunRows(h + 2 * apron, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) {
      const int y = r - apron;
      float* row = p.depth.Row(y);
      const bool inside = y >= 0 && y < h;
      if (!clamp && !inside) {
        std::fill(row - apron, row - apron + p.depth.stride, 0.0f);
        continue;
      }
      const float* src = &p.depthAo(0, std::clamp(y, 0, h - 1));
      std::memcpy(row, src, sizeof(float) * std::size_t(w));
      const float left = clamp ? src[0] : 0.0f, right = clamp ? src[w - 1] : 0.0f;
      std::fill(row - apron, row, left);
      std::fill(row + w, row - apron + p.depth.stride, right);
    }
  });

  auto depthAt = [&](int i, int j) { return double(p.depthAo(i, j)); };
  auto position = [&](int i, int j, double d) {
    const double gg = perspective ? d : 1.0;
    return glm::dvec3((kx * i + cx) * gg, (ky * j + cy) * gg, -d);
  };
  const std::ptrdiff_t rowLen = RoundUp(w, 16);
  RunRows(h, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j) {
      float* planes[7] = {p.tux.Row(j), p.tuy.Row(j), p.tuz.Row(j), p.tvx.Row(j), p.tvy.Row(j), p.tvz.Row(j), p.step.Row(j)};
      for (int q = 0; q < 7; ++q) std::fill(planes[q] + w, planes[q] + rowLen, 0.0f);
      for (int i = 0; i < w; ++i) {
        const double depth = depthAt(i, j);
        if (!(depth > 0.0)) {
          for (int q = 0; q < 7; ++q) planes[q][i] = 0.0f;
          continue;
        }
        const glm::dvec3 P = position(i, j, depth);
        // a = dP/du at constant depth (the derivative of the pixel's ray point), per AO pixel,
        // and the ray direction r (scaled to depth 1 for perspective).
        glm::dvec3 dirRay, au, av;
        if (perspective) {
          dirRay = glm::dvec3(kx * i + cx, ky * j + cy, -1.0);
          au = glm::dvec3(depth * kx, 0.0, 0.0);
          av = glm::dvec3(0.0, depth * ky, 0.0);
        } else {
          dirRay = glm::dvec3(0.0, 0.0, -1.0);
          au = glm::dvec3(kx, 0.0, 0.0);
          av = glm::dvec3(0.0, ky, 0.0);
        }
        // Depth-gradient tangents: the smaller one-sided difference (as the original HBAO does,
        // so a depth edge next to the pixel does not bend its tangent plane).
        auto minDiff = [&](int di, int dj, const glm::dvec3& fallback) {
          glm::dvec3 best = fallback;
          double bestLen = -1.0;
          const int ia = i + di, ja = j + dj, ib = i - di, jb = j - dj;
          if (ia < w && ja < h && depthAt(ia, ja) > 0.0) {
            best = position(ia, ja, depthAt(ia, ja)) - P;
            bestLen = glm::dot(best, best);
          }
          if (ib >= 0 && jb >= 0 && depthAt(ib, jb) > 0.0) {
            const glm::dvec3 v2 = P - position(ib, jb, depthAt(ib, jb));
            if (bestLen < 0.0 || glm::dot(v2, v2) < bestLen) best = v2;
          }
          return best;
        };
        // A one-sided difference D is parallel to dP/du on a plane (both lie on the plane's
        // intersection with the back-projected pixel row), but not equal to it; the derivative is
        // a + r z' for the unknown depth slope z', so take z' that makes it parallel to D:
        // (a + r z') x D = 0, solved in least squares. Exact on planes, perspective or not.
        auto derivative = [&](const glm::dvec3& a, const glm::dvec3& D) {
          const glm::dvec3 rxD = glm::cross(dirRay, D);
          const double den = glm::dot(rxD, rxD);
          if (!(den > 1e-300)) return D;
          return a + dirRay * (-glm::dot(glm::cross(a, D), rxD) / den);
        };
        glm::dvec3 du = derivative(au, minDiff(1, 0, au)), dv = derivative(av, minDiff(0, 1, av));
        if (s.tangent == HbaoTangent::kNormal) {
          glm::dvec3 n;
          if (s.normals == HbaoNormals::kGBuffer) {
            n = glm::dvec3(g.nx(i * sc, j * sc), g.ny(i * sc, j * sc), g.nz(i * sc, j * sc));
          } else {
            n = glm::cross(du, dv);  // face normal from the screen-space derivatives of P
          }
          const double nLen = glm::length(n);
          const double nd = nLen > 0.0 ? glm::dot(n, dirRay) / nLen : 0.0;
          // Intersecting the neighbouring rays with the tangent plane: dP/du = a - r (n.a)/(n.r).
          // Degenerate (n orthogonal to the ray, or no normal): keep the gradient tangents.
          if (std::isfinite(nLen) && nLen > 0.0 && std::abs(nd) > 1e-6 * glm::length(dirRay)) {
            const glm::dvec3 nn = n / nLen;
            du = au - dirRay * (glm::dot(nn, au) / glm::dot(nn, dirRay));
            dv = av - dirRay * (glm::dot(nn, av) / glm::dot(nn, dirRay));
          }
        }
        planes[0][i] = float(du.x);
        planes[1][i] = float(du.y);
        planes[2][i] = float(du.z);
        planes[3][i] = float(dv.x);
        planes[4][i] = float(dv.y);
        planes[5][i] = float(dv.z);
        // Radius projected to the screen at this depth, clamped; below one pixel HBAO sees nothing.
        double radiusPx = s.radiusWorld * cam.PixelsPerUnit(depth) / double(sc);
        radiusPx = std::min(radiusPx, maxRadiusPx);
        planes[6][i] = radiusPx >= 1.0 ? float(radiusPx / double(s.steps)) : 0.0f;
      }
    }
  });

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

  // Pattern tables: entry (x % N, y % N) has rotation in [0, 2 pi / Nd) and jitter in (0, 1].
  const int n = s.patternSize > 0 ? s.patternSize : 1;
  p.patternSize = n;
  p.tableRowLen = rowLen;
  const int nd = s.directions;
  p.dirCos.assign(std::size_t(n) * nd * p.tableRowLen, 0.0f);
  p.dirSin.assign(p.dirCos.size(), 0.0f);
  p.jitter.assign(std::size_t(n) * p.tableRowLen, 1.0f);
  for (int pj = 0; pj < n; ++pj) {
    for (int e = 0; e < n; ++e) {
      const int entry = pj * n + e;
      const double rot = s.patternSize > 0 ? PatternUniform(s.patternSeed, entry, 0) * 2.0 * kPi / nd : 0.0;
      const float jit = float(s.patternSize > 0 ? 1.0 - PatternUniform(s.patternSeed, entry, 1) : 1.0);
      for (std::ptrdiff_t x = e; x < p.tableRowLen; x += n) p.jitter[std::size_t(pj) * p.tableRowLen + x] = jit;
      for (int dir = 0; dir < nd; ++dir) {
        const double theta = 2.0 * kPi * dir / nd + rot;
        const float c = float(std::cos(theta)), sn = float(std::sin(theta));
        const std::size_t t = (std::size_t(pj) * nd + dir) * p.tableRowLen;
        for (std::ptrdiff_t x = e; x < p.tableRowLen; x += n) {
          p.dirCos[t + x] = c;
          p.dirSin[t + x] = sn;
        }
      }
    }
  }
  if (s.falloff.kind == Falloff::Kind::kPower) {
    p.falloffTable.resize(kFalloffTableSize);
    for (int i = 0; i < kFalloffTableSize; ++i)
      p.falloffTable[i] = float(1.0 - std::pow(double(i) / (kFalloffTableSize - 1), s.falloff.power));
  }
  return p;
}

Plane RunAo(const Prepared& p, const HbaoSettings& s) {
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
  a.tux = p.tux.Origin();
  a.tuy = p.tuy.Origin();
  a.tuz = p.tuz.Origin();
  a.tvx = p.tvx.Origin();
  a.tvy = p.tvy.Origin();
  a.tvz = p.tvz.Origin();
  a.stepPx = p.step.Origin();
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
      case Falloff::Kind::kNone: a.falloff = kFalloffNone; break;
      case Falloff::Kind::kQuadratic: a.falloff = kFalloffQuadratic; break;
      case Falloff::Kind::kLinear: a.falloff = kFalloffLinear; break;
      case Falloff::Kind::kPower:
        a.falloff = kFalloffTable;
        a.falloffTable = p.falloffTable.data();
        a.falloffTableSize = int(p.falloffTable.size());
        break;
    }
  }
  // The output shares the stride too (it is only written at the pixel's own offset).
  Padded out(p.width, p.height, 0, 0, a.stride);  // every row written up to RoundUp(width, 16)
  a.out = out.Origin();
  const bool twin = s.implementation == HbaoImplementation::kScalarTwin;
  RunRows(p.height, [&](int y0, int y1) {
    if (twin) AoRowsScalar(a, y0, y1);
    else AoRowsSimd(a, y0, y1);
  });
  Plane result(p.width, p.height);
  RunRows(p.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) std::memcpy(&result(0, y), out.Row(y), sizeof(float) * std::size_t(p.width));
  });
  return result;
}

// Joint bilateral upsampling (Kopf, Cohen, Lischinski, Uyttendaele 2007, eq. 2):
// A(p) = sum_q A_low(q) f(|p - q|) g(|D(p) - D(q)|) / k_p over the 2x2 low-resolution samples
// around p, with f the bilinear tent (the separable spatial kernel of a 2x upsampling) and g the
// relative-depth Gaussian of the blur; the full-resolution depth D guides. Written as
// A(q0) + sum w (A(q) - A(q0)) / sum w so a constant image stays exactly constant. When every
// weight vanishes (p lies on a surface none of its low-res neighbours saw) the neighbour closest
// in depth is taken.
Plane Upsample(const Plane& low, const Plane& lowDepth, const GBuffer& g, double sharpness) {
  const int W = g.Width(), H = g.Height();
  Plane out(W, H, 1.0f);
  const float k = float(sharpness);
  RunRows(H, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const int j0 = y / 2;
      const float fy = (y & 1) ? 0.5f : 0.0f;  // low-res sample (i, j) sits at full-res (2i, 2j)
      for (int x = 0; x < W; ++x) {
        if (!IsHit(g, x, y)) continue;  // sky stays 1
        const float z = g.depth(x, y);
        const int i0 = x / 2;
        const float fx = (x & 1) ? 0.5f : 0.0f;
        const int is[2] = {i0, std::min(i0 + 1, low.width - 1)};
        const int js[2] = {j0, std::min(j0 + 1, low.height - 1)};
        const float wx[2] = {1.0f - fx, fx}, wy[2] = {1.0f - fy, fy};
        float sumW = 0.0f, sumWa = 0.0f, ref = 0.0f, bestDz = INFINITY, nearest = 1.0f;
        bool haveRef = false;
        for (int b = 0; b < 2; ++b) {
          for (int c = 0; c < 2; ++c) {
            const float zq = lowDepth(is[c], js[b]);
            if (!(zq > 0.0f)) continue;
            const float aq = low(is[c], js[b]);
            const float dz = std::abs(zq - z) / z;
            if (dz < bestDz) {
              bestDz = dz;
              nearest = aq;
            }
            const float spatial = wx[c] * wy[b];
            if (!(spatial > 0.0f)) continue;
            const float dd = k * dz;
            const float e = -(dd * dd);
            const float w = e >= kWeightCutoffArg ? spatial * ExpNegScalar(e) : 0.0f;
            // The reference is the first sample that carries weight, so samples cut off to 0
            // (across a depth edge) change nothing, not even the rounding of ref + sum / sumW.
            if (!haveRef && w > 0.0f) {
              ref = aq;
              haveRef = true;
            }
            sumW += w;
            sumWa += w * (aq - ref);
          }
        }
        float v = nearest;
        if (haveRef && sumW > 1e-20f) v = ref + sumWa / sumW;  // 1e-20: far above denormals
        out(x, y) = std::min(std::max(v, 0.0f), 1.0f);
      }
    }
  });
  return out;
}

Plane Blur(const Plane& in, const GBuffer& g, const HbaoSettings& s) {
  const int W = g.Width(), H = g.Height();
  const int r = s.blurRadius;
  const int apron = int(RoundUp(std::max(r, 1), 16));
  Padded a(W, H, apron, apron), b(W, H, apron, apron), depth(W, H, apron, apron);
  // Apron: AO 1 and depth 0 (= sky, weight 0), so no tap reaches outside the image.
  RunRows(H + 2 * apron, [&](int r0, int r1) {
    for (int rr = r0; rr < r1; ++rr) {
      const int y = rr - apron;
      float* rows[3] = {a.Row(y), b.Row(y), depth.Row(y)};
      for (int q = 0; q < 3; ++q) std::fill(rows[q] - apron, rows[q] - apron + a.stride, q == 2 ? 0.0f : 1.0f);
      if (y < 0 || y >= H) continue;
      std::memcpy(rows[0], &in(0, y), sizeof(float) * std::size_t(W));
      for (int x = 0; x < W; ++x) rows[2][x] = IsHit(g, x, y) ? g.depth(x, y) : 0.0f;
    }
  });
  // Gaussian of sigma = (radius + 1) / 2, as in NVIDIA's HBAO blur (the kernel's edge at ~2 sigma).
  const double sigma = 0.5 * (r + 1);
  std::vector<float> spatial(std::size_t(r) + 1);
  for (int o = 0; o <= r; ++o) spatial[o] = float(double(o) * o / (2.0 * sigma * sigma));
  BlurKernelArgs args;
  args.width = W;
  args.height = H;
  args.stride = a.stride;
  args.depth = depth.Origin();
  args.radius = r;
  args.sharpness = float(s.blurSharpness);
  args.spatial = spatial.data();
  const bool twin = s.implementation == HbaoImplementation::kScalarTwin;
  for (int pass = 0; pass < 2; ++pass) {
    args.vertical = pass == 1;
    args.src = pass == 0 ? a.Origin() : b.Origin();
    args.dst = pass == 0 ? b.Origin() : a.Origin();
    RunRows(H, [&](int y0, int y1) {
      if (twin) BlurRowsScalar(args, y0, y1);
      else BlurRowsSimd(args, y0, y1);
    });
  }
  Plane out(W, H);
  RunRows(H, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float* row = a.Row(y);
      for (int x = 0; x < W; ++x) out(x, y) = std::min(std::max(row[x], 0.0f), 1.0f);
    }
  });
  return out;
}

}  // namespace

Plane CrossBilateralBlur(const Plane& ao, const GBuffer& gbuffer, const HbaoSettings& settings) {
  settings.Validate();
  AO_CHECK(ao.SameSize(gbuffer.depth));
  if (settings.blurRadius > 0) return Blur(ao, gbuffer, settings);
  Plane out = ao;  // radius 0 copies, but sky still comes out as 1 like every other stage
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      if (!IsHit(gbuffer, x, y)) out(x, y) = 1.0f;
  return out;
}

Plane JointBilateralUpsample(const Plane& lowAo, const GBuffer& gbuffer, const HbaoSettings& settings) {
  settings.Validate();
  const int w = (gbuffer.Width() + 1) / 2, h = (gbuffer.Height() + 1) / 2;
  AO_CHECK(lowAo.width == w && lowAo.height == h);
  Plane lowDepth(w, h, 0.0f);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) lowDepth(i, j) = IsHit(gbuffer, 2 * i, 2 * j) ? gbuffer.depth(2 * i, 2 * j) : 0.0f;
  return Upsample(lowAo, lowDepth, gbuffer, settings.blurSharpness);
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
}

HbaoResult RunHbao(const GBuffer& gbuffer, const HbaoSettings& settings) {
  settings.Validate();
  gbuffer.camera.Validate("hbao: G-buffer");
  if (gbuffer.Width() != gbuffer.camera.width || gbuffer.Height() != gbuffer.camera.height || gbuffer.depth.empty())
    throw Error("hbao: the G-buffer's depth plane does not match its camera");
  if (settings.tangent == HbaoTangent::kNormal && settings.normals == HbaoNormals::kGBuffer &&
      (!gbuffer.nx.SameSize(gbuffer.depth) || !gbuffer.ny.SameSize(gbuffer.depth) || !gbuffer.nz.SameSize(gbuffer.depth)))
    throw Error("hbao: --normals gbuffer needs the G-buffer's N channels");
  HbaoResult result;
  result.target = settings.implementation == HbaoImplementation::kScalarTwin ? "scalar-twin" : SimdTargetName();
  const double t0 = NowMs();
  const Prepared p = Prepare(gbuffer, settings);
  const double t1 = NowMs();
  result.rawAccessibility = RunAo(p, settings);
  const double t2 = NowMs();
  std::int64_t active = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) active += p.depthAo(x, y) > 0.0f ? 1 : 0;
  result.samples = active * settings.directions * settings.steps;
  Plane full;
  if (p.scale == 2) {
    full = Upsample(result.rawAccessibility, p.depthAo, gbuffer, settings.blurSharpness);
  } else {
    full = result.rawAccessibility;
  }
  const double t3 = NowMs();
  result.accessibility = settings.blurRadius > 0 ? Blur(full, gbuffer, settings) : std::move(full);
  const double t4 = NowMs();
  result.timings.prepareMs = t1 - t0;
  result.timings.aoMs = t2 - t1;
  result.timings.upsampleMs = t3 - t2;
  result.timings.blurMs = t4 - t3;
  result.timings.totalMs = t4 - t0;
  return result;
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

}  // namespace ao
