// The reference tests' shared setup: builtin:heightfield framed exactly by an orthographic camera
// looking straight down (nothing off-screen, so HBAO and GTAO run with the `unoccluded` policy),
// its Embree G-buffer and reference AO, and the mean |A - A_ref| over its geometry pixels.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>

#include "ao/core/builtin.h"
#include "ao/core/camera.h"
#include "ao/core/gbuffer.h"
#include "ao/core/image.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"

namespace ao::test {

struct HeightfieldReferenceSpec {
  int pixels = 96;         // image width = height; the terrain's [-2, 2]^2 spans it
  double amplitude = 0.0;  // > 0 overrides the builtin's bump amplitude (0.37)
  Weighting weighting = Weighting::kUniform;
  double radiusWorld = 1.0;     // the reference's R (no falloff, no angle bias)
  double stderrTarget = 0.003;  // the reference's adaptive per-pixel standard error
  std::int64_t spp = 1 << 16;   // its cap
  std::uint64_t seed = 1;
};

struct HeightfieldReference {
  Camera cam;
  GBuffer g;
  ReferenceResult ref;
};

inline HeightfieldReference MakeHeightfieldReference(const HeightfieldReferenceSpec& spec) {
  std::map<std::string, double> params = {{"size", 2.0}, {"grid", 96.0}};
  if (spec.amplitude > 0.0) params["amplitude"] = spec.amplitude;
  const BuiltinScene b = MakeBuiltin("heightfield", params);
  HeightfieldReference h;
  h.cam = Camera::LookAt({0.0, 10.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  h.cam.projection = Projection::kOrthographic;
  h.cam.orthoHeight = 4.0;
  h.cam.width = spec.pixels;
  h.cam.height = spec.pixels;
  const RayScene rays(b.scene, EffectsSpec{}, ViewFrameCentre(b.scene, h.cam));
  PrimaryHits hits;
  h.g = RenderGBuffer(rays, h.cam, GBufferOptions{}, &hits);
  ReferenceSettings rs;
  rs.definition.weighting = spec.weighting;
  rs.definition.radiusWorld = spec.radiusWorld;
  rs.definition.falloff = Falloff{};
  rs.definition.angleBiasRad = 0.0;
  rs.stderrTarget = spec.stderrTarget;
  rs.spp = spec.spp;
  rs.seed = spec.seed;
  h.ref = ComputeReference(rays, hits, h.cam, rs);
  return h;
}

// Mean over the geometry pixels of |a - A_ref| and of A_ref; n counts those pixels.
struct ReferenceDistance {
  double meanAbs = 0.0, meanRef = 0.0;
  int n = 0;
};
inline ReferenceDistance DistanceToReference(const Plane& a, const HeightfieldReference& h) {
  ReferenceDistance d;
  for (int y = 0; y < h.cam.height; ++y)
    for (int x = 0; x < h.cam.width; ++x) {
      if (h.g.IsSky(x, y)) continue;
      d.meanAbs += std::abs(double(a(x, y)) - h.ref.image.accessibility(x, y));
      d.meanRef += h.ref.image.accessibility(x, y);
      ++d.n;
    }
  if (d.n > 0) {
    d.meanAbs /= d.n;
    d.meanRef /= d.n;
  }
  return d;
}

}  // namespace ao::test
