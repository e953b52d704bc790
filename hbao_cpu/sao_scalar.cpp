// Scalar twin of the SAO-family estimator (hbao_kernels.h, SaoParams): the
// plain C++ statement of the kernel, in the same operation order as
// sao_simd.cpp so both give bit-identical floats (built with -ffp-contract=off;
// MinF/MaxF as x86's MINPS/MAXPS).
#include <cmath>
#include <cstdint>

#include "ao_pixel.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

// McGuire, Mara, Luebke 2012, "Scalable Ambient Obscurance" (HPG), eq. 9 in the
// per-sample form of HBAO+, ASSAO and CACAO: for the N samples S_i of a
// screen-space spiral around P, v = S_i - P,
//   O = (intensity / N) sum_i max(0, n.v/|v| - bias) max(0, 1 - |v|^2 / R^2),
//   A = sat(1 - O).
// The normal n = normalize(cross(dP/du, dP/dv)) of the tangent frame
// (TangentArgs), turned towards the eye. With dP/du = a_u + r zu, dP/dv = a_v +
// r zv and a_u = (kx g, 0, 0), a_v = (0, ky g, 0) (g = depth, or 1 for ortho, r
// = (rx, ry, -1) or (0, 0, -1)) the cross product expands (r x r = 0) to
//   cross = kx ky g^2 (su, sv, 1 + rx su + ry sv),  su = zu / (kx g), sv = zv /
//   (ky g),
// whose dot product with the eye direction (-rx, -ry, 1) (or (0, 0, 1)) is kx
// ky g^2 times 1: n ~ (su, sv, 1 + rx su + ry sv) faces the eye whatever the
// signs of kx, ky, has no cancelling terms and no scale (su, sv are depth
// slopes per lateral footprint), so it neither underflows for tiny scenes nor
// needs a flip test.
//
// Float noise on an exact plane (why the default bias 0.1 hides it, and the
// bias floor): the stored depths carry a relative rounding u = 2^-24, which
// moves S and P along their rays by u D |r| (D the pixel's depth, |r| = |(rx,
// ry, -1)| <= 1.6 for a 60 deg 16:9 view); against |v| >= F (the pixel
// footprint; every counted sample is >= 1 texel away) that tilts v^ out of the
// plane by <= 2u |r| (D/F + 1). The gradient normal, from the same rounded
// depths, tilts by
// <= 4u |r| D/F; the arithmetic adds ~10u (v is formed from offsets, never from
// absolute positions). Total |n.v^| <= (6 |r| + 10) u (D/F + 1), ~20u (D/F + 1)
// (measured: <= 3.8u on tilted, grazing and orthographic planes), below the
// floor kSaoGuardPerEpsilon x 8u (D/F + 1) = 32u (D/F + 1) (hbao_kernels.h) for
// |r| < 3.6, and below 0.1 for any D/F < 8e4 (perspective: H / (2 tan(fov/2)) <
// 8e4 rows; orthographic: a camera closer than 8e4 footprints to the surface).
// Beyond that the G-buffer's own depth rounding is coarser than the bias, and
// no kernel can tell a plane from a bump.
void SaoRowsScalar(const AoKernelArgs& a, const SaoParams& p, int y0, int y1) {
  const std::ptrdiff_t stride = a.stride;
  const int ns = a.directions;
  const float nsF = float(ns);
  ForEachAoPixel(a, y0, y1, [&](const AoPixel& px, std::int64_t& rowSamples) {
    rowSamples += ns;  // every sample is taken, whether or not it finds geometry
    const float stepPx = px.radiusPx / nsF;
    const float g = a.perspective ? px.depth : 1.0f;
    const float su = a.zu[px.c] / (a.kx * g), sv = a.zv[px.c] / (a.ky * g);
    const float mx = su, my = sv, mz = 1.0f + (px.rx * su + px.ry * sv);
    const float invLen = 1.0f / std::sqrt(MaxF(mx * mx + my * my + mz * mz, kMinLength2));
    const float nx = mx * invLen, ny = my * invLen, nz = mz * invLen;
    const float bias = MaxF(PixelEpsilon(a, px.depth) * kSaoGuardPerEpsilon, p.bias);
    const float jit = PixelJitter(a, px);
    float sum = 0.0f;
    for (int i = 0; i < ns; ++i) {
      const std::ptrdiff_t t = DirectionIndex(a, px, i);
      const float dc = a.dirCos[t], ds = a.dirSin[t];
      const float r = (float(i) + jit) * stepPx;  // (i + u) / N of the radius
      // Snap to the texel whose centre is nearest to the sample (texel-centre
      // snapping).
      const float fox = std::floor(0.5f + r * dc);
      const float foy = std::floor(0.5f + r * ds);
      const float sd = a.depth[px.c + std::ptrdiff_t(foy) * stride + std::ptrdiff_t(fox)];
      const Vec3f v = SampleOffset(a, px, fox, foy, sd);  // v = S - P (as HBAO's H)
      const float v2 = v.x * v.x + v.y * v.y + v.z * v.z;
      // sd = 0: sky or the unoccluded apron; v2 = 0: the sample snapped onto P
      // itself.
      if (!(sd > 0.0f && v2 > 0.0f)) continue;
      const float cosV = (nx * v.x + ny * v.y + nz * v.z) / std::sqrt(MaxF(v2, kMinLength2));
      const float term = MaxF(cosV - bias, 0.0f) * MaxF(1.0f - v2 * a.invRadius2, 0.0f);
      sum = sum + term;
    }
    return 1.0f - p.intensityOverN * sum;
  });
}

}  // namespace ao::hbao_detail
