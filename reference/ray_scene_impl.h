// Module-private part of RayScene: the Embree handles, per-instance geometry records, the filter
// data, and the hit-point reconstruction and ray-origin offset shared by the G-buffer and the AO.
#pragma once

#include <embree3/rtcore.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ao/reference/ray_scene.h"

namespace ao {

// Which query a ray belongs to; filter functions read it from the extended context.
enum class RayKind : int { kPrimary = 0, kAo = 1 };

// Embree's documented way to pass per-query data to filters: the context struct comes first.
// AO queries name the primitive their rays leave from (all rays of one call share one origin), and
// the context filter RejectOwnPrimitive drops hits on it: a ray leaving the front or back side of a
// planar triangle cannot meet that triangle again, so such a hit is always a rounding artefact of
// the intersection test (whose error grows with |vertex - origin|, i.e. with the triangle's size).
struct RayContext {
  RTCIntersectContext embree;
  RayKind kind;
  std::int32_t originInstance = -1;   // ao::Scene instance of the origin's triangle; -1: none
  std::int32_t originPrimitive = -1;  // triangle index within that instance's mesh
};

// Context filter of AO queries (RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION is set on every scene):
// invalidates hits on the context's origin primitive. Never throws or allocates.
void RejectOwnPrimitive(const RTCFilterFunctionNArguments* args);

inline void InitRayContext(RayContext& c, RayKind kind, bool incoherent) {
  rtcInitIntersectContext(&c.embree);
  c.embree.flags = incoherent ? RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT : RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  c.kind = kind;
}

// An AO query context whose rays leave from (instance, primitive): hits on it are rejected.
inline void InitAoContext(RayContext& c, std::int32_t instance, std::int32_t primitive) {
  InitRayContext(c, RayKind::kAo, /*incoherent=*/true);
  c.originInstance = instance;
  c.originPrimitive = primitive;
  c.embree.filter = RejectOwnPrimitive;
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
  bool present = false;                  // false: mesh has no triangles, nothing attached
  bool instanced = false;                // placed by an Embree instance of a shared mesh scene
  std::vector<glm::vec3> localVertices;  // baked copies: vertices in the local frame, as Embree has them
  glm::dmat4 objectToLocal{1.0};         // instanced: object -> local frame, double
  glm::dmat4 localToObject{1.0};         // its inverse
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

// A hit rebuilt from its triangle in double: the position in the local frame where the ray meets
// the triangle's plane (Embree's float barycentrics would round it to ~1e-7 of the triangle's
// size, 0.1 units on a triangle of 1e6), the unit geometric normal (local frame == world
// orientation), and for instanced meshes the object-space data the two-stage origin offset needs.
struct RebuiltHit {
  glm::dvec3 positionLocal;
  glm::dvec3 normal;  // unit, counter-clockwise side, not yet flipped
  bool instanced = false;
  glm::dvec3 positionObject;  // instanced only
  glm::dvec3 normalObject;    // instanced only, unit
};

// `rayOrigin` (local frame) and `rayDirection` (world orientation, any length) are the ray's; a ray
// (nearly) parallel to the plane falls back to the barycentrics u, v.
RebuiltHit RebuildHit(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v,
                      const glm::dvec3& rayOrigin, const glm::dvec3& rayDirection);
// Interpolated shading normal (unit, local/world orientation); the geometric normal when the mesh
// has none or they interpolate to zero.
glm::dvec3 ShadingNormal(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v,
                         const glm::dvec3& geometricNormal);

// Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems
// (2019), ch. 6, listing 6-1, with smaller constants: move p along n by kIntScale*n units in the
// last place of each coordinate, and by kFloatScale*n for coordinates within kOrigin of zero (where
// ULPs shrink towards denormals, which the workers flush). Their constants (256 ULPs; 1/65536 near
// zero) must also cover the intersection test's error on the origin's own triangle, which grows
// with the triangle's size: on a huge ground quad they lift origins far enough to change the AO
// near every contact. Hits on the own triangle are rejected exactly instead (RejectOwnPrimitive),
// so the offset only has to put the origin on the leaving side of its own plane despite rounding
// the rebuilt point to float (<= 0.5 ULP per coordinate): 8 ULPs, and 2^-30 of the local frame's
// unit (the scene's half-extent) near zero -- both relative to the scene, hence scale-invariant
// (DESIGN.md §6). Other triangles can still be re-hit through rounding only where the origin lies
// within ~1e-7 of the scene size of them (a shared edge): a vanishing fraction of pixels. `n` must
// be unit and point to the side the rays leave to.
inline glm::vec3 OffsetRayOrigin(const glm::vec3& p, const glm::vec3& n) {
  constexpr float kOrigin = 1.0f / 1024.0f;
  constexpr float kFloatScale = 1.0f / 1073741824.0f;  // 2^-30
  constexpr float kIntScale = 8.0f;
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    const auto ofs = std::int32_t(kIntScale * n[i]);
    const auto bits = std::bit_cast<std::int32_t>(p[i]);
    const float pi = std::bit_cast<float>(bits + (p[i] < 0.0f ? -ofs : ofs));
    out[i] = std::fabs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : pi;
  }
  return out;
}

// The AO ray origin of a rebuilt hit in the local frame, on the side of `facingSign` * normal:
// instanced hits are offset in object space, transformed in double, and offset again in the local
// frame (Wächter & Binder §6.2.4: the transform adds error of the world coordinates' magnitude).
glm::vec3 AoRayOrigin(const RayScene::Impl& impl, int instance, const RebuiltHit& hit, double facingSign);

}  // namespace ao
