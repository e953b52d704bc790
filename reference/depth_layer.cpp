// The G-buffer's depth layer as an occluder (DESIGN.md §8): heightfield mesh and its AO ray origins.
#include "ao/reference/depth_layer.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "ao/core/error.h"
#include "ray_scene_impl.h"

namespace ao {

Scene DepthLayerScene(const GBuffer& g) {
  const int w = g.Width(), h = g.Height();
  if (w < 2 || h < 2) throw Error(fmt::format("depth layer: a {}x{} G-buffer has no 2x2 block", w, h));
  Scene s;
  s.source = "depth layer";
  Mesh m;
  m.name = "depth-layer";
  std::vector<std::uint32_t> vertexOf(std::size_t(w) * std::size_t(h), std::numeric_limits<std::uint32_t>::max());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (g.IsSky(x, y)) continue;
      vertexOf[std::size_t(y) * std::size_t(w) + std::size_t(x)] = std::uint32_t(m.positions.size());
      m.positions.emplace_back(g.px(x, y), g.py(x, y), g.pz(x, y));
    }
  const auto at = [&](int x, int y) { return vertexOf[std::size_t(y) * std::size_t(w) + std::size_t(x)]; };
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  for (int y = 0; y + 1 < h; ++y)
    for (int x = 0; x + 1 < w; ++x) {
      const std::uint32_t a = at(x, y), b = at(x + 1, y), c = at(x + 1, y + 1), d = at(x, y + 1);
      if (a == kNone || b == kNone || c == kNone || d == kNone) continue;
      // Counter-clockwise seen from the camera (image y grows down, view y up).
      m.triangles.emplace_back(a, d, c);
      m.triangles.emplace_back(a, c, b);
    }
  s.meshes.push_back(std::move(m));
  s.instances.push_back(Instance{0, g.camera.cameraToWorld, "depth-layer"});
  return s;
}

PrimaryHits DepthLayerHits(const RayScene& layer, const GBuffer& g) {
  const RayScene::Impl& impl = layer.GetImpl();
  const Camera& cam = g.camera;
  const glm::dmat3 rotation(cam.cameraToWorld);
  PrimaryHits out;
  out.width = g.Width();
  out.height = g.Height();
  out.hits.assign(std::size_t(out.width) * std::size_t(out.height), PrimaryHit{});
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      if (g.IsSky(x, y)) continue;
      PrimaryHit& hit = out.hits[std::size_t(y) * std::size_t(out.width) + std::size_t(x)];
      const glm::dvec3 view(g.px(x, y), g.py(x, y), g.pz(x, y));
      const glm::dvec3 n = glm::normalize(rotation * glm::dvec3(g.nx(x, y), g.ny(x, y), g.nz(x, y)));
      hit.instance = 0;
      hit.primitive = -1;  // a vertex, not one triangle: no own-triangle rejection (see the header)
      hit.position = glm::dvec3(cam.cameraToWorld * glm::dvec4(view, 1.0));
      hit.geometricNormal = n;
      hit.shadingNormal = n;
      if (g.HasShadingNormals()) {
        const glm::dvec3 ns = rotation * glm::dvec3(g.snx(x, y), g.sny(x, y), g.snz(x, y));
        if (glm::length(ns) > 0.0) hit.shadingNormal = glm::normalize(ns);
      }
      hit.aoOrigin = OffsetRayOrigin(glm::vec3(impl.ToLocal(hit.position)), glm::vec3(n));
    }
  return out;
}

}  // namespace ao
