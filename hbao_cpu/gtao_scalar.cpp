// Scalar twin of the GTAO kernels (hbao_kernels.h, GtaoParams): horizon-based
// GTAO (Jimenez, Wu, Pesce, Jarabo 2016, "Practical Real-Time Strategies for
// Accurate Indirect Occlusion") and its visibility-bitmask variant (Therrien,
// Levesque, Gilet 2023, "Screen Space Indirect Lighting with Visibility
// Bitmask"), in the same operation order as gtao_simd.cpp (built with
// -ffp-contract=off).
#include <cmath>
#include <cstdint>

#include "ao_pixel.h"
#include "gtao_math.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

// Per working pixel P, view vector V = normalize(-P) (perspective) or (0, 0, 1)
// (orthographic), normal n = normalize(cross(dP/du, dP/dv)) turned to face V.
// Slice d: the plane through V and the view-space direction D = (kx dc, ky ds,
// 0) of the screen vector (dc, ds) (the plane of every point that projects onto
// that screen line), with in-plane axis U = normalize(D - (D.V) V). n projects
// to n_p = nu U + nv V (nu = n.U, nv = n.V >= 0); |n_p| sin g = nu, |n_p| cos g
// = nv (eq. 6's gamma: the angle of n_p from V, towards U). Angles h in the
// slice are measured from V towards +U; the hemisphere around n_p is [g - pi/2,
// g + pi/2], whose ends have cos = -sin g on the + side and +sin g on the -
// side. Horizon search: `steps` steps along +(dc, ds) and -(dc, ds) (HBAO's
// step rule, jitter and texel snapping); a sample S with H = S - P, 0 < |H|^2
// <= R^2 has cos h = H.V / |H|. Snapping moves S off the slice, so (as HBAO's
// kernel does with sin h) its cosine is transported from its own azimuth to the
// slice's: c = cos h - cos q + c_lim, q the angle of the tangent-plane point Q
// = dP/du ox + dP/dv oy of the same texel and c_lim the side's hemisphere end.
// On a plane H is parallel to Q (TangentArgs), so c = c_lim to float rounding;
// a sample registers only when c > c_lim + epsilon, epsilon the kernel's
// sinEpsilon (kSinEpsilonUlps: cos h is the component of the unit vector H /
// |H| along a fixed unit vector, V instead of z, so the same depth-rounding
// derivation applies), and an open plane keeps c = c_lim bit for bit. Horizon
// variant: per side the largest registered c (else c_lim), so h1 = acos c1 <= g
// + pi/2 and h0 = -acos c0 >= g - pi/2 hold without a clamp; the slice's
// visibility is eq. 10's |n_p| (a(h0) + a(h1)), a(h) = (cos g + 2 h sin g -
// cos(2h - g)) / 4, evaluated (times 2) in the cosines as gtao::SliceWeight;
// u_d is the same function at (c_lim-, c_lim+). Bitmask variant: the half
// circle [g - pi/2, g + pi/2] is cut into N sectors of equal cosine-weighted
// measure (sector k = fractions [k/N, (k+1)/N] of the CDF F, 2 |n_p| u F(h) =
// measure from g - pi/2 to h, gtao::SideMeasure); a registered sample occludes
// the arc between its front point S and its back point S + thickness * (the
// unit view ray at S, away from the eye; (0, 0, -1) orthographic), both
// transported like c; sector k is occluded when that arc's F-interval [lo, hi]
// contains the sector's centre (k + 1/2)/N, i.e. k in [ceil(lo N - 1/2),
// floor(hi N - 1/2)]. v_d = u_d (N - popcount) / N.
// Self-normalised: A = sum_d v_d / sum_d u_d (each mean over slices of u_d / (2
// |n|) is exactly 1 in the continuum: (1/pi) Int_0^pi |n_p| (cos g + g sin g)
// dphi = 1 for every unit n), so an unoccluded pixel gives exactly A = 1 and A
// converges to the cosine-weighted AO.
void GtaoRowsScalar(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1) {
  const std::ptrdiff_t stride = a.stride;
  const int nd = a.directions;
  const float sectorsF = float(g.sectors);
  const float invThickness = 1.0f / g.thickness;  // 0 for thickness = inf
  ForEachAoPixel(a, y0, y1, [&](const AoPixel& p, std::int64_t& rowSamples) {
    const float depth = p.depth, rx = p.rx, ry = p.ry;
    const AoSteps steps = StepRule(a, p.radiusPx);
    rowSamples += std::int64_t(2) * nd * steps.n;
    const TangentFrame tf = PixelTangents(a, p);
    const float jit = PixelJitter(a, p);
    const float eps = PixelEpsilon(a, depth);
    // V = -P / |P| = (-rx, -ry, 1) / |.| (perspective), (0, 0, 1)
    // (orthographic).
    float vx = 0.0f, vy = 0.0f, vz = 1.0f;
    if (a.perspective) {
      const float iv = 1.0f / std::sqrt(rx * rx + ry * ry + 1.0f);
      vx = (0.0f - rx) * iv;
      vy = (0.0f - ry) * iv;
      vz = iv;
    }
    // n = cross(dP/du, dP/dv), normalised, facing V.
    float nx = tf.uy * tf.vz - tf.uz * tf.vy;
    float ny = tf.uz * tf.vx - tf.ux * tf.vz;
    float nz = tf.ux * tf.vy - tf.uy * tf.vx;
    const float in = 1.0f / std::sqrt(MaxF(nx * nx + ny * ny + nz * nz, kMinLength2));
    nx = nx * in;
    ny = ny * in;
    nz = nz * in;
    const float ndv = nx * vx + ny * vy + nz * vz;
    if (ndv < 0.0f) {
      nx = -nx;
      ny = -ny;
      nz = -nz;
    }
    const float nv = ndv < 0.0f ? -ndv : ndv;
    float sumV = 0.0f, sumU = 0.0f;
    for (int d = 0; d < nd; ++d) {
      const std::ptrdiff_t t = DirectionIndex(a, p, d);
      const float dc = a.dirCos[t], ds = a.dirSin[t];
      const float px = a.kx * dc, py = a.ky * ds;  // D (its z is 0)
      const float dv = px * vx + py * vy;
      float ux = px - dv * vx, uy = py - dv * vy, uz = 0.0f - dv * vz;
      const float iu = 1.0f / std::sqrt(MaxF(ux * ux + uy * uy + uz * uz, kMinLength2));
      ux = ux * iu;
      uy = uy * iu;
      uz = uz * iu;
      const float nu = nx * ux + ny * uy + nz * uz;
      const float sinG = nu / std::sqrt(MaxF(nu * nu + nv * nv, kMinLength2));
      const float cLimPlus = 0.0f - sinG, cLimMinus = sinG;
      const float uW = gtao::SliceWeight(nu, nv, cLimMinus, cLimPlus);
      // Bitmask: F numerators are measured from g - pi/2 (the - side's end);
      // scale = N / u.
      const float base = g.bitmask ? gtao::SideMeasure(nu, nv, cLimMinus, true) : 0.0f;
      const float scale = g.bitmask ? sectorsF / MaxF(uW, gtao::kMinWeight) : 0.0f;
      std::uint32_t bits = 0;
      float cMax[2] = {cLimPlus, cLimMinus};
      for (int side = 0; side < 2; ++side) {
        const bool minus = side == 1;
        const float sdc = minus ? -dc : dc, sds = minus ? -ds : ds;
        const float cLim = minus ? cLimMinus : cLimPlus;
        const float threshold = cLim + eps;
        float cm = cLim;
        for (int k = 0; k < steps.n; ++k) {
          const float r = (float(k) + jit) * steps.stepPx;
          const int ox = static_cast<int>(std::floor(0.5f + r * sdc));
          const int oy = static_cast<int>(std::floor(0.5f + r * sds));
          const float sd = a.depth[p.c + std::ptrdiff_t(oy) * stride + ox];
          const float fox = float(ox), foy = float(oy);
          const Vec3f h = SampleOffset(a, p, fox, foy, sd);
          const float hx = h.x, hy = h.y, hz = h.z;
          const float h2 = hx * hx + hy * hy + hz * hz;
          const float lenH = std::sqrt(MaxF(h2, kMinLength2));
          const Vec3f q = TangentPoint(tf, fox, foy);
          const float lenQ = std::sqrt(MaxF(q.x * q.x + q.y * q.y + q.z * q.z, kMinLength2));
          const float hv = hx * vx + hy * vy + hz * vz;
          const float qv = q.x * vx + q.y * vy + q.z * vz;
          // cos h - cos q + c_lim over one division.
          const float cf = (hv * lenQ - qv * lenH) / (lenH * lenQ) + cLim;
          const bool valid = sd > 0.0f && h2 > 0.0f && h2 <= a.radius2 && cf > threshold;
          // The transport can carry c past 1 (a sample near V whose texel's
          // tangent point lies well below the slice's limit): the arc ends at V
          // then.
          const float cFront = MinF(cf, 1.0f);
          if (!g.bitmask) {
            if (valid && cFront > cm) cm = cFront;
            continue;
          }
          if (!valid) continue;
          // Back point B = S + thickness w, w the unit ray at S: (B - P) /
          // thickness = H / thickness + w.
          float wx = 0.0f, wy = 0.0f, wz = -1.0f;
          if (a.perspective) {
            const float sx = rx + a.kx * fox, sy = ry + a.ky * foy;
            const float iw = 1.0f / std::sqrt(sx * sx + sy * sy + 1.0f);
            wx = sx * iw;
            wy = sy * iw;
            wz = 0.0f - iw;
          }
          const float bx = hx * invThickness + wx, by = hy * invThickness + wy, bz = hz * invThickness + wz;
          const float lenB = std::sqrt(MaxF(bx * bx + by * by + bz * bz, kMinLength2));
          const float bv = bx * vx + by * vy + bz * vz;
          const float cb = (bv * lenQ - qv * lenB) / (lenB * lenQ) + cLim;
          const float cBack = MinF(MaxF(cb, cLim), 1.0f);
          const float mFront = gtao::SideMeasure(nu, nv, cFront, minus);
          const float mBack = gtao::SideMeasure(nu, nv, cBack, minus);
          const float fFront = minus ? base - mFront : base + mFront;
          const float fBack = minus ? base - mBack : base + mBack;
          const float lo = std::ceil(MinF(fFront, fBack) * scale - 0.5f);
          const float hi = std::floor(MaxF(fFront, fBack) * scale - 0.5f);
          const bool any = lo <= hi && hi >= 0.0f && lo <= sectorsF - 1.0f;
          const float kLo = MinF(MaxF(lo, 0.0f), sectorsF - 1.0f);
          const float kHi = MinF(MaxF(hi, 0.0f), sectorsF - 1.0f);
          const std::uint32_t mask =
              (0xFFFFFFFFu >> (31 - static_cast<int>(kHi))) & (0xFFFFFFFFu << static_cast<int>(kLo));
          if (any) bits |= mask;
        }
        cMax[side] = cm;
      }
      float vW;
      if (g.bitmask) {
        const float pop = float(__builtin_popcount(bits));
        vW = uW * ((sectorsF - pop) / sectorsF);
      } else {
        vW = gtao::SliceWeight(nu, nv, cMax[1], cMax[0]);
      }
      sumV = sumV + vW;
      sumU = sumU + uW;
    }
    return sumU > 0.0f ? sumV / sumU : 1.0f;
  });
}

}  // namespace ao::hbao_detail
