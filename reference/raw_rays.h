// Module-private benchmark support: the exact AO rays ComputeReference traces (fixed spp), as a
// flat stream, and raw Embree occlusion queries over them -- the baseline for the reference's
// sampling and accumulation overhead (DESIGN.md §7). Not part of the public API.
#pragma once

#include <cstdint>
#include <vector>

#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"

namespace ao {

struct RawAoRays {
  std::vector<float> ox, oy, oz, dx, dy, dz;  // RayScene local frame, padded to whole 16-ray packets
  std::vector<float> tfar;                    // local frame: the radius, or the falloff's random distance
  std::vector<int> valid;                     // -1 active lane, 0 padding (Embree's valid mask)
  std::int64_t Count() const {
    std::int64_t n = 0;
    for (int v : valid) n += v != 0;
    return n;
  }
};

// The rays of a fixed-spp reference (settings.stderrTarget ignored), in its packet order.
RawAoRays GenerateAoRays(const RayScene& scene, const PrimaryHits& hits, const ReferenceSettings& settings);
enum class RawQuery { kOcclusion, kIntersection };
// rtcOccluded16 or rtcIntersect16 over the stream in fixed chunks (ao::ParallelFor), without the
// reference's context filter; returns the number of rays that hit.
std::int64_t TraceRaw(const RayScene& scene, const RawAoRays& rays, RawQuery query);

}  // namespace ao
