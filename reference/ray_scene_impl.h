// Module-private part of RayScene: the Embree handles, per-instance geometry records, the filter
// data, and the hit-point reconstruction and ray-origin offset shared by the G-buffer and the AO.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "ao/reference/ray_scene.h"

namespace ao {

// Which query a ray belongs to; filter functions read it from the extended context.
enum class RayKind : int { kPrimary = 0, kAo = 1 };

// Embree's documented way to pass per-query data to filters: the context struct comes first.
struct RayContext {
  RTCIntersectContext embree;
  RayKind kind;
};

inline void InitRayContext(RayContext& c, RayKind kind, bool incoherent) {
  rtcInitIntersectContext(&c.embree);
  c.embree.flags = incoherent ? RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT : RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  c.kind = kind;
}

struct FilterData {
  const Mesh* mesh = nullptr;
  const Material* material = nullptr;
  const AlphaTexture* texture = nullptr;  // nullptr: only baseAlpha
  bool alphaTest = false;
  bool cullPrimary = false;  // single-sided: primary rays ignore back faces
  bool cullAo = false;       // single-sided and aoRaySides "front"
  float frontSign = 1.0f;    // +1: front where dot(dir, Embree Ng) < 0; -1 for mirrored baked copies
};

// One ao::Scene instance as Embree sees it.
struct InstanceRecord {
  int mesh = -1;
  bool present = false;    // false: mesh has no triangles, nothing attached
  bool instanced = false;  // placed by an Embree instance of a shared mesh scene
  std::vector<glm::vec3> localVertices;  // baked copies: vertices in the local frame, as Embree has them
  glm::dmat4 objectToLocal{1.0};         // instanced: object -> local frame, double
  glm::dmat3 normalToLocal{1.0};         // inverse transpose of objectToLocal's 3x3 (shading normals)
  std::int64_t primitiveOffset = 0;
};

struct RayScene::Impl {
  const Scene* scene = nullptr;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> meshScenes;  // per mesh; non-null when instanced
  std::vector<InstanceRecord> instances;
  std::vector<std::unique_ptr<FilterData>> filters;
  glm::dvec3 frameOrigin{0.0};
  double frameScale = 1.0;
  EffectsUsed effects;
  mutable std::mutex errorMutex;
  mutable std::string deviceError;  // first Embree error since the last check

  ~Impl();
  void ThrowIfDeviceError(const char* what) const;

  glm::dvec3 ToLocal(const glm::dvec3& world) const { return (world - frameOrigin) * frameScale; }
  glm::dvec3 ToWorld(const glm::dvec3& local) const { return local / frameScale + frameOrigin; }

  // Instance index of a hit: Embree's instance id for instanced meshes, else the geometry id.
  static int InstanceOfHit(unsigned geomID, unsigned instID) {
    return instID != RTC_INVALID_GEOMETRY_ID ? int(instID) : int(geomID);
  }
};

// A hit rebuilt from its triangle: position in the local frame from the vertices and barycentrics
// in double, the unit geometric normal (local frame == world orientation), and for instanced
// meshes the object-space data the two-stage origin offset needs.
struct RebuiltHit {
  glm::dvec3 positionLocal;
  glm::dvec3 normal;  // unit, counter-clockwise side, not yet flipped
  bool instanced = false;
  glm::dvec3 positionObject;  // instanced only
  glm::dvec3 normalObject;    // instanced only, unit
  double magnitudeLocal = 0.0;   // largest |coordinate| of the triangle's vertices, local frame
  double magnitudeObject = 0.0;  // the same in object space (instanced only)
};

RebuiltHit RebuildHit(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v);
// Interpolated shading normal (unit, local/world orientation); the geometric normal when the mesh
// has none or they interpolate to zero.
glm::dvec3 ShadingNormal(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v,
                         const glm::dvec3& geometricNormal);

// Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems
// (2019), ch. 6, listing 6-1: move p along n by int_scale*n units in the last place of each
// coordinate (so the offset scales with the coordinate's magnitude), and by float_scale*n for
// coordinates within `origin` of zero, where ULPs shrink towards denormals. Their constants are
// origin 1/32, float_scale 1/65536, int_scale 256, absolute for a scene of unit size. Deviation
// (stated): we multiply origin and float_scale by `magnitude`, the largest absolute coordinate of
// the hit triangle's vertices -- the size of the numbers Embree's intersection subtracts, which sets
// its rounding error -- so the near-zero branch scales with the geometry and the offset is the same
// (relative to the scene) at any scale (DESIGN.md §6). `n` must be unit and point to the side the
// rays leave to.
inline glm::vec3 OffsetRayOrigin(const glm::vec3& p, const glm::vec3& n, float magnitude) {
  constexpr float kOrigin = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 256.0f;
  const float m = magnitude > 0.0f ? magnitude : 1.0f;
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    const auto ofs = std::int32_t(kIntScale * n[i]);
    const auto bits = std::bit_cast<std::int32_t>(p[i]);
    const float pi = std::bit_cast<float>(bits + (p[i] < 0.0f ? -ofs : ofs));
    out[i] = std::fabs(p[i]) < kOrigin * m ? p[i] + kFloatScale * m * n[i] : pi;
  }
  return out;
}

// The AO ray origin of a rebuilt hit in the local frame, on the side of `facingSign` * normal:
// instanced hits are offset in object space, transformed in double, and offset again in the local
// frame (Wächter & Binder §6.2.4: the transform adds error of the world coordinates' magnitude).
glm::vec3 AoRayOrigin(const RayScene::Impl& impl, int instance, const RebuiltHit& hit, double facingSign);

}  // namespace ao
