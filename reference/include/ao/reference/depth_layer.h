// The depth-layer truth of the error budget (DESIGN.md §8, R_layer): the same estimator as the
// scene reference when the only occluder is the G-buffer's depth layer taken as a heightfield --
// the exact AO a perfect single-layer screen-space method could reach. Needs only a G-buffer, so
// it also runs on an engine's own.
#pragma once

#include "ao/core/gbuffer.h"
#include "ao/core/scene.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"

namespace ao {

// The depth layer as a Scene: one mesh in the G-buffer camera's view space (one vertex per non-sky
// pixel, at its view-space position P) placed by the camera-to-world transform, with two
// triangles per 2x2 block of pixels that are all non-sky -- across depth discontinuities too, so
// that what lies behind a silhouette is solid -- and nothing outside the screen. Opaque, double-
// sided. Throws ao::Error when the G-buffer has fewer than 2x2 pixels.
Scene DepthLayerScene(const GBuffer& gbuffer);

// Every pixel's AO rays for `layer` (a RayScene of DepthLayerScene(gbuffer)): they start at the
// pixel's own vertex, around the G-buffer's normal N (and Ns as the shading normal when present),
// exactly as the scene reference's start at the primary hit, lifted along N by the same few ULPs
// (OffsetRayOrigin). The vertex lies on up to eight of the layer's triangles; a ray leaving it
// meets one only where it rises above the tangent plane (a concave corner), at t > 0 from the
// lifted origin, as it should. No triangle is rejected as the ray's own. (A lift of 1% of a
// footprint instead made the layer 0.002 lighter on a bumpy heightfield: grazing rays passed over
// the concave neighbours.) Sky pixels are sky. The result feeds ComputeReference(layer, hits, gbuffer.camera,
// settings).
PrimaryHits DepthLayerHits(const RayScene& layer, const GBuffer& gbuffer);

}  // namespace ao
