// RayScene: an ao::Scene built into a committed Embree 3 scene for primary and AO rays, with filter
// functions only on the geometries whose materials call for them (DESIGN.md §2). Embree itself
// stays private to the reference module; this header exposes no Embree type.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/manifest.h"
#include "ao/core/scene.h"

namespace ao {

// Which effects a run simulated; goes into every JSON record (key "effects").
struct EffectsUsed {
  bool alphaMask = false;               // some geometry runs an alpha test (primary and AO rays)
  bool backfaceCullingPrimary = false;  // some geometry is single-sided: primary rays cull its back
  std::string aoRaySides = "both";      // "both": AO rays hit either side; "front": AO rays also
                                        // cull the back faces of single-sided geometry
  bool instancing = false;              // some mesh is placed by Embree instances (not copied)
  int filterGeometries = 0;             // Embree geometries with a filter function (0 = none)
  bool shadingNormals = false;          // set by the command: interpolated shading normals in use
  nlohmann::json ToJson() const;
};

// The Embree scene of one ao::Scene.
//
// Geometry policy: a mesh placed by exactly one instance is transformed to world space on the CPU
// (in double, stored in float as Embree needs); a mesh placed by several instances becomes its own
// Embree scene, placed by RTC_GEOMETRY_TYPE_INSTANCE geometries (one level, as Debian's Embree 3
// allows). Embree's geometry id of instance i of the ao::Scene is i (RTC instance id for instanced
// meshes); meshes without triangles are skipped.
//
// Frame: Embree works in a local frame, local = (world - FrameOrigin()) * FrameScale(), with a
// power-of-two scale that maps the world bounds' largest half-extent into (0.5, 1] and the origin
// (subtracted in double) at `frameCentreWorld`, by default the centre of the bounds. A scene far
// from the origin or at any scale is then represented exactly like the same scene at unit size
// near the origin (power-of-two scaling is exact in float), which makes the self-intersection
// offsets scale-invariant. Float resolution falls with the distance from the frame's origin: with
// the bounds' centre as origin, a view of 1 unit on a floor of 1e6 units sees vertices, hit points
// and ray origins rounded to ~0.06 units. ViewFrameCentre(scene, camera) puts the origin at the
// camera instead, where resolution then grows with the distance like a pixel's footprint does:
// every renderer of a camera's image uses it.
//
// Sidedness: front faces are counter-clockwise seen from the front in the mesh's object space
// (glTF); a mirroring instance transform (negative determinant) keeps the front on the same side of
// the surface. Single-sided materials (Material::doubleSided false, or EffectsSpec::doubleSided
// kOff for all) make primary rays ignore back faces; AO rays ignore them too only with
// aoRaySides "front". Alpha masks (AlphaMode::kMask; with EffectsSpec::alphaMask kOn also kBlend)
// ignore a hit where baseAlpha x texture alpha (nearest texel, interpolated UVs) < alphaCutoff.
// alphaMask kOff disables alpha tests, doubleSided kOn disables culling. Geometries needing neither
// get no filter function at all.
//
// Thread safety: immutable after construction; all queries may run concurrently.
// Lifetime: `scene` is referenced (meshes, materials, textures), not copied: it must outlive this.
class RayScene {
 public:
  // Builds and commits the scene. Throws ao::Error on invalid input (an instance naming a missing
  // mesh, more than 2^31 - 1 triangles, an invalid aoRaySides) or on an Embree device error.
  RayScene(const Scene& scene, const EffectsSpec& effects,
           const std::optional<glm::dvec3>& frameCentreWorld = std::nullopt);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  const Scene& SourceScene() const;
  const EffectsUsed& Effects() const;
  // Embree geometries with an intersection or occlusion filter function installed.
  int FilterGeometryCount() const;
  // First primitive id of instance i: G-buffer ids are PrimitiveOffset(i) + triangle index, where
  // offsets are running sums of triangle counts in instance order (unique over the instanced scene).
  std::int64_t PrimitiveOffset(int instance) const;
  glm::dvec3 FrameOrigin() const;
  double FrameScale() const;

  struct Impl;  // defined in reference/ray_scene_impl.h (module-private, uses Embree)
  const Impl& GetImpl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The local frame's centre for rendering `camera`'s image: the eye for perspective cameras; for
// orthographic ones (whose footprint does not grow with distance) the point of the view axis
// nearest the centre of the scene's bounds. Finite for any valid camera.
glm::dvec3 ViewFrameCentre(const Scene& scene, const Camera& camera);

}  // namespace ao
