// G-buffer rendering: primary rays through pixel centres in rtcIntersect16 packets over fixed tiles;
// hits rebuilt from triangle vertices in double (see ray_scene_impl.h).
#include "ao/reference/gbuffer_render.h"

#include <cmath>

#include "ao/core/error.h"
#include "ao/core/parallel.h"
#include "denormals.h"
#include "ray_scene_impl.h"

namespace ao {

namespace {

constexpr int kTile = 8;  // 8x8 pixel tiles = four 16-ray packets of 8x2 pixels

PrimaryHit ResolveHit(const RayScene::Impl& impl, const glm::dvec3& originLocal, const glm::dvec3& dirWorld,
                      unsigned geomID, unsigned instID, unsigned primID, float u, float v) {
  PrimaryHit hit;
  hit.instance = RayScene::Impl::InstanceOfHit(geomID, instID);
  hit.primitive = std::int32_t(primID);
  hit.u = u;
  hit.v = v;
  RebuiltHit rh = RebuildHit(impl, hit.instance, primID, u, v, originLocal, dirWorld);
  if (rh.normal == glm::dvec3(0.0)) {  // degenerate triangle: face the camera, no object-space offset
    rh.normal = -dirWorld;
    rh.normalObject = glm::dvec3(0.0);
  }
  const double sign = glm::dot(rh.normal, dirWorld) > 0.0 ? -1.0 : 1.0;
  hit.geometricNormal = sign * rh.normal;
  hit.position = impl.ToWorld(rh.positionLocal);
  hit.aoOrigin = AoRayOrigin(impl, hit.instance, rh, sign);
  glm::dvec3 ns = ShadingNormal(impl, hit.instance, primID, u, v, hit.geometricNormal);
  if (glm::dot(ns, hit.geometricNormal) < 0.0) ns = -ns;
  hit.shadingNormal = ns;
  return hit;
}

// Traces up to 16 primary rays; lanes with valid[i] == 0 are skipped.
void TracePacket(const RayScene::Impl& impl, const Camera& camera, const int* px, const int* py, const int* valid,
                 PrimaryHit* out) {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int v16[16];
  glm::dvec3 dirs[16], origins[16];
  for (int i = 0; i < 16; ++i) {
    v16[i] = valid[i] ? -1 : 0;
    Ray r{};
    if (valid[i]) r = camera.PrimaryRay(px[i] + 0.5, py[i] + 0.5);
    dirs[i] = r.direction;
    origins[i] = glm::dvec3(glm::vec3(impl.ToLocal(r.origin)));  // the float origin Embree traced
    const glm::vec3 o(origins[i]);
    rh.ray.org_x[i] = o.x;
    rh.ray.org_y[i] = o.y;
    rh.ray.org_z[i] = o.z;
    rh.ray.dir_x[i] = float(r.direction.x);
    rh.ray.dir_y[i] = float(r.direction.y);
    rh.ray.dir_z[i] = float(r.direction.z);
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
  }
  RayContext ctx;
  InitRayContext(ctx, RayKind::kPrimary, /*incoherent=*/false);
  rtcIntersect16(v16, impl.top, &ctx.embree, &rh);
  for (int i = 0; i < 16; ++i) {
    if (!valid[i]) continue;
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      out[i] = PrimaryHit{};
      continue;
    }
    out[i] = ResolveHit(impl, origins[i], glm::dvec3(glm::vec3(dirs[i])), rh.hit.geomID[i], rh.hit.instID[0][i],
                        rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i]);
  }
}

}  // namespace

PrimaryHit TracePrimary(const RayScene& scene, const Camera& camera, int x, int y) {
  camera.Validate("debug pixel camera");
  DenormalsFlushed ftz;
  int px[16] = {x}, py[16] = {y}, valid[16] = {1};
  PrimaryHit out[16];
  TracePacket(scene.GetImpl(), camera, px, py, valid, out);
  scene.GetImpl().ThrowIfDeviceError("tracing a primary ray");
  return out[0];
}

GBuffer RenderGBuffer(const RayScene& scene, const Camera& camera, const GBufferOptions& options,
                      PrimaryHits* hitsOut) {
  camera.Validate("G-buffer camera");
  const RayScene::Impl& impl = scene.GetImpl();
  const int w = camera.width, h = camera.height;
  GBuffer g;
  g.Allocate(camera, options.shadingNormals);
  PrimaryHits hits;
  hits.width = w;
  hits.height = h;
  hits.hits.assign(std::size_t(w) * std::size_t(h), PrimaryHit{});
  const glm::dmat4 worldToCamera = camera.WorldToCamera();
  const glm::dmat3 rotToCamera(worldToCamera);
  const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
  ParallelFor(0, std::int64_t(tilesX) * tilesY, 1, [&](std::int64_t t0, std::int64_t t1) {
    DenormalsFlushed ftz;
    for (std::int64_t t = t0; t < t1; ++t) {
      const int tx = int(t % tilesX) * kTile, ty = int(t / tilesX) * kTile;
      for (int row = 0; row < kTile; row += 2) {
        int px[16], py[16], valid[16];
        for (int i = 0; i < 16; ++i) {
          px[i] = tx + (i % 8);
          py[i] = ty + row + i / 8;
          valid[i] = px[i] < w && py[i] < h;
        }
        PrimaryHit out[16];
        TracePacket(impl, camera, px, py, valid, out);
        for (int i = 0; i < 16; ++i) {
          if (!valid[i]) continue;
          const int x = px[i], y = py[i];
          hits.hits[std::size_t(y) * std::size_t(w) + std::size_t(x)] = out[i];
          const PrimaryHit& hit = out[i];
          if (hit.IsSky()) continue;
          const glm::dvec3 p(worldToCamera * glm::dvec4(hit.position, 1.0));
          const glm::dvec3 n = glm::normalize(rotToCamera * hit.geometricNormal);
          g.depth(x, y) = float(-p.z);
          g.px(x, y) = float(p.x);
          g.py(x, y) = float(p.y);
          g.pz(x, y) = float(p.z);
          g.nx(x, y) = float(n.x);
          g.ny(x, y) = float(n.y);
          g.nz(x, y) = float(n.z);
          g.id(x, y) = std::int32_t(impl.instances[std::size_t(hit.instance)].primitiveOffset + hit.primitive);
          if (options.shadingNormals) {
            const glm::dvec3 s = glm::normalize(rotToCamera * hit.shadingNormal);
            g.snx(x, y) = float(s.x);
            g.sny(x, y) = float(s.y);
            g.snz(x, y) = float(s.z);
          }
        }
      }
    }
  });
  impl.ThrowIfDeviceError("tracing primary rays");
  if (hitsOut != nullptr) *hitsOut = std::move(hits);
  return g;
}

}  // namespace ao
