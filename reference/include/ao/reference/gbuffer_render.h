// Primary visibility with Embree: the G-buffer (ao/core/gbuffer.h) and, per pixel, the hit data
// the AO rays start from.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/gbuffer.h"
#include "ao/reference/ray_scene.h"

namespace ao {

struct GBufferOptions {
  bool shadingNormals = false;  // default false; also fill Ns (interpolated vertex normals)
};

// What AO rays need from one pixel's primary hit.
struct PrimaryHit {
  std::int32_t instance = -1;       // ao::Scene instance index (= Embree geometry/instance id); -1 sky
  std::int32_t primitive = -1;      // triangle index within the instance's mesh; -1 sky
  float u = 0.0f, v = 0.0f;         // Embree barycentrics: P = (1-u-v) v0 + u v1 + v v2
  glm::dvec3 position{0.0};         // world, rebuilt from the triangle's vertices in double
  glm::dvec3 geometricNormal{0.0};  // world, unit, facing the camera (the side AO rays leave to)
  glm::dvec3 shadingNormal{0.0};    // world, unit, same hemisphere as geometricNormal; equals it
                                    // when the mesh has no normals
  glm::vec3 aoOrigin{0.0f};         // AO ray origin in RayScene's local frame: the rebuilt point
                                    // offset along the facing geometric normal (Wächter & Binder 2019)

  bool IsSky() const { return instance < 0; }
};

struct PrimaryHits {
  int width = 0;
  int height = 0;
  std::vector<PrimaryHit> hits;  // row-major, width*height
  const PrimaryHit& At(int x, int y) const { return hits[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

// One primary ray through every pixel centre (camera.PrimaryRay), traced in rtcIntersect16
// packets over fixed 8x8 tiles with ao::ParallelFor. Fills every GBuffer plane per gbuffer.h:
// Z = linear depth of the rebuilt hit point, P = its view-space position, N = view-space geometric
// normal flipped to face the camera, Ns when options.shadingNormals, id = RayScene::PrimitiveOffset
// (instance) + triangle index (-1 sky). Sky pixels keep GBuffer::Allocate's values.
// `hitsOut` (optional) receives the per-pixel hits. Deterministic: bit-identical for any thread
// count (every pixel is computed alone). Thread-safe for concurrent calls on one RayScene.
// Throws ao::Error for an invalid camera or an Embree error.
GBuffer RenderGBuffer(const RayScene& scene, const Camera& camera, const GBufferOptions& options,
                      PrimaryHits* hitsOut = nullptr);

// The same primary hit for one pixel alone (for --debug-pixel): equals RenderGBuffer's.
PrimaryHit TracePrimary(const RayScene& scene, const Camera& camera, int x, int y);

}  // namespace ao
