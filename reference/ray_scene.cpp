// RayScene: builds the Embree scene of an ao::Scene (baked copies or instances, filter functions
// only where materials call for them) and rebuilds hits from triangle vertices in double.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_inverse.hpp>
#include <limits>

#include "ao/core/error.h"
#include "ray_scene_impl.h"

namespace ao {

nlohmann::json EffectsUsed::ToJson() const {
  return nlohmann::json{{"alpha_mask", alphaMask},
                        {"backface_culling_primary", backfaceCullingPrimary},
                        {"ao_ray_sides", aoRaySides},
                        {"instancing", instancing},
                        {"filter_geometries", filterGeometries},
                        {"shading_normals", shadingNormals}};
}

namespace {

// Embree's unnormalised hit normal Ng points to the side from which a triangle's vertices appear
// counter-clockwise (observed with Debian's Embree 3.13 and pinned by the test
// GBuffer.SingleSidedCullsBackFacesOfPrimaryRays), so a ray meets the front face when dot(dir, Ng) < 0.
constexpr float kEmbreeNgSign = 1.0f;

void ErrorCallback(void* userPtr, RTCError code, const char* message) {
  auto* impl = static_cast<RayScene::Impl*>(userPtr);
  std::lock_guard<std::mutex> lock(impl->errorMutex);
  if (impl->deviceError.empty())
    impl->deviceError = fmt::format("Embree error {}: {}", int(code), message ? message : "(no message)");
}

// Filter for alpha-masked and single-sided geometry (DESIGN.md §2). Runs for primary and AO rays;
// the extended context says which. Never throws or allocates.
void FilterFunction(const RTCFilterFunctionNArguments* args) {
  const auto* fd = static_cast<const FilterData*>(args->geometryUserPtr);
  const auto* ctx = reinterpret_cast<const RayContext*>(args->context);
  const bool cull = ctx->kind == RayKind::kPrimary ? fd->cullPrimary : fd->cullAo;
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    if (cull) {
      const float d = RTCRayN_dir_x(args->ray, n, i) * RTCHitN_Ng_x(args->hit, n, i) +
                      RTCRayN_dir_y(args->ray, n, i) * RTCHitN_Ng_y(args->hit, n, i) +
                      RTCRayN_dir_z(args->ray, n, i) * RTCHitN_Ng_z(args->hit, n, i);
      // Front face: dir opposes the counter-clockwise normal = kEmbreeNgSign * Ng.
      if (kEmbreeNgSign * fd->frontSign * d >= 0.0f) {
        args->valid[i] = 0;
        continue;
      }
    }
    if (fd->alphaTest) {
      float alpha = fd->material->baseAlpha;
      if (fd->texture != nullptr) {
        const glm::uvec3 tri = fd->mesh->triangles[RTCHitN_primID(args->hit, n, i)];
        const float u = RTCHitN_u(args->hit, n, i), v = RTCHitN_v(args->hit, n, i);
        glm::vec2 uv(0.0f);
        if (!fd->mesh->uvs.empty())
          uv = (1.0f - u - v) * fd->mesh->uvs[tri.x] + u * fd->mesh->uvs[tri.y] + v * fd->mesh->uvs[tri.z];
        alpha *= fd->texture->Sample(uv.x, uv.y);
      }
      if (alpha < fd->material->alphaCutoff) args->valid[i] = 0;
    }
  }
}

}  // namespace

void RejectOwnPrimitive(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const RayContext*>(args->context);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    if (std::int32_t(RTCHitN_primID(args->hit, n, i)) != ctx->originPrimitive) continue;
    const int instance =
        RayScene::Impl::InstanceOfHit(RTCHitN_geomID(args->hit, n, i), RTCHitN_instID(args->hit, n, i, 0));
    if (instance == ctx->originInstance) args->valid[i] = 0;
  }
}

namespace {

RTCGeometry NewTriangles(RTCDevice device, const std::vector<glm::vec3>& vertices, const Mesh& mesh) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), mesh.triangles.size()));
  if (vb == nullptr || ib == nullptr) return g;  // the device error is reported by the caller
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    vb[3 * i + 0] = vertices[i].x;
    vb[3 * i + 1] = vertices[i].y;
    vb[3 * i + 2] = vertices[i].z;
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    ib[3 * t + 0] = mesh.triangles[t].x;
    ib[3 * t + 1] = mesh.triangles[t].y;
    ib[3 * t + 2] = mesh.triangles[t].z;
  }
  return g;
}

}  // namespace

RayScene::Impl::~Impl() {
  if (top != nullptr) rtcReleaseScene(top);
  for (RTCScene s : meshScenes)
    if (s != nullptr) rtcReleaseScene(s);
  if (device != nullptr) rtcReleaseDevice(device);
}

void RayScene::Impl::ThrowIfDeviceError(const char* what) const {
  std::lock_guard<std::mutex> lock(errorMutex);
  if (deviceError.empty()) return;
  const std::string msg = fmt::format("{}: {} while {}", scene->source, deviceError, what);
  deviceError.clear();
  throw Error(msg);
}

glm::dvec3 ViewFrameCentre(const Scene& scene, const Camera& camera) {
  const glm::dvec3 eye = camera.Eye();
  if (camera.projection == Projection::kPerspective) return eye;
  const Bounds b = scene.WorldBounds();
  if (b.Empty()) return eye;
  const glm::dvec3 forward = -glm::dvec3(camera.cameraToWorld[2]);  // camera looks down -z
  return eye + glm::dot(b.Centre() - eye, forward) * forward;
}

RayScene::RayScene(const Scene& scene, const EffectsSpec& effects, const std::optional<glm::dvec3>& frameCentreWorld)
    : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.scene = &scene;
  if (effects.aoRaySides != "both" && effects.aoRaySides != "front")
    throw Error(
        fmt::format("{}: effects.ao_ray_sides '{}' is not one of both, front", scene.source, effects.aoRaySides));
  const bool aoFront = effects.aoRaySides == "front";
  im.effects.aoRaySides = effects.aoRaySides;

  std::vector<int> uses(scene.meshes.size(), 0);
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const int m = scene.instances[i].mesh;
    if (m < 0 || std::size_t(m) >= scene.meshes.size())
      throw Error(fmt::format("{}: instance {} ('{}') names mesh {} of {}", scene.source, i, scene.instances[i].node, m,
                              scene.meshes.size()));
    ++uses[std::size_t(m)];
  }

  // Local frame: the given centre or that of the bounds, power-of-two scale (see ray_scene.h).
  const Bounds b = scene.WorldBounds();
  if (frameCentreWorld) {
    if (!std::isfinite(frameCentreWorld->x) || !std::isfinite(frameCentreWorld->y) ||
        !std::isfinite(frameCentreWorld->z))
      throw Error(fmt::format("{}: the ray-tracing frame's centre is not finite", scene.source));
    im.frameOrigin = *frameCentreWorld;
  }
  if (!b.Empty()) {
    if (!frameCentreWorld) im.frameOrigin = b.Centre();
    const glm::dvec3 half = 0.5 * (b.hi - b.lo);
    const double h = std::max({half.x, half.y, half.z});
    if (h > 0.0 && std::isfinite(h)) {
      int e = 0;
      std::frexp(h, &e);  // h = m * 2^e, m in [0.5, 1)
      im.frameScale = std::ldexp(1.0, -e);
    }
  }

  im.device = rtcNewDevice(nullptr);
  if (im.device == nullptr)
    throw Error(
        fmt::format("{}: cannot create an Embree device (error {})", scene.source, int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(im.device, ErrorCallback, &im);
  im.top = rtcNewScene(im.device);
  // Context filters: AO queries reject hits on their own triangle (RejectOwnPrimitive); Embree
  // invokes a context's filter only in scenes built with this flag, instanced ones included.
  const RTCSceneFlags kSceneFlags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
  rtcSetSceneFlags(im.top, kSceneFlags);
  rtcSetSceneBuildQuality(im.top, RTC_BUILD_QUALITY_HIGH);
  im.meshScenes.assign(scene.meshes.size(), nullptr);
  im.instances.resize(scene.instances.size());

  // Which materials need a filter.
  auto filterFor = [&](const Mesh& mesh, float frontSign) -> std::unique_ptr<FilterData> {
    Material defaultMaterial;
    const Material* mat = mesh.material >= 0 ? &scene.materials.at(std::size_t(mesh.material)) : nullptr;
    auto fd = std::make_unique<FilterData>();
    fd->mesh = &mesh;
    fd->material = mat;
    const bool maskedMode =
        mat != nullptr && (mat->alphaMode == AlphaMode::kMask ||
                           (effects.alphaMask == Tristate::kOn && mat->alphaMode == AlphaMode::kBlend));
    fd->alphaTest = effects.alphaMask != Tristate::kOff && maskedMode;
    if (fd->alphaTest && mat->alphaTexture >= 0) {
      if (std::size_t(mat->alphaTexture) >= scene.textures.size())
        throw Error(fmt::format("{}: material '{}' names texture {} of {}", scene.source, mat->name, mat->alphaTexture,
                                scene.textures.size()));
      fd->texture = &scene.textures[std::size_t(mat->alphaTexture)];
    }
    const bool singleSided = effects.doubleSided == Tristate::kOff ||
                             (effects.doubleSided == Tristate::kAuto && mat != nullptr && !mat->doubleSided);
    fd->cullPrimary = singleSided;
    fd->cullAo = singleSided && aoFront;
    fd->frontSign = frontSign;
    if (!fd->alphaTest && !fd->cullPrimary && !fd->cullAo) return nullptr;
    return fd;
  };
  auto install = [&](RTCGeometry g, std::unique_ptr<FilterData> fd) {
    if (!fd) return;
    im.effects.alphaMask |= fd->alphaTest;
    im.effects.backfaceCullingPrimary |= fd->cullPrimary;
    rtcSetGeometryUserData(g, fd.get());
    rtcSetGeometryIntersectFilterFunction(g, FilterFunction);
    rtcSetGeometryOccludedFilterFunction(g, FilterFunction);
    ++im.effects.filterGeometries;
    im.filters.push_back(std::move(fd));
  };

  std::int64_t offset = 0;
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[std::size_t(inst.mesh)];
    InstanceRecord& rec = im.instances[i];
    rec.mesh = inst.mesh;
    rec.primitiveOffset = offset;
    offset += std::int64_t(mesh.triangles.size());
    if (offset > std::int64_t(std::numeric_limits<std::int32_t>::max()))
      throw Error(fmt::format("{}: more than 2^31-1 triangles after instancing", scene.source));
    if (mesh.triangles.empty() || mesh.positions.empty()) continue;
    rec.present = true;
    // object -> local: scale * (M p - origin).
    glm::dmat4 toLocal = inst.objectToWorld;
    toLocal[3] = glm::dvec4(glm::dvec3(inst.objectToWorld[3]) - im.frameOrigin, 1.0);
    for (int c = 0; c < 4; ++c) toLocal[c] = glm::dvec4(glm::dvec3(toLocal[c]) * im.frameScale, c == 3 ? 1.0 : 0.0);
    rec.objectToLocal = toLocal;
    rec.localToObject = glm::inverse(toLocal);
    rec.normalToLocal = glm::inverseTranspose(glm::dmat3(toLocal));
    const double det = glm::determinant(glm::dmat3(toLocal));
    RTCGeometry g = nullptr;
    if (uses[std::size_t(inst.mesh)] > 1) {
      rec.instanced = true;
      im.effects.instancing = true;
      RTCScene& ms = im.meshScenes[std::size_t(inst.mesh)];
      if (ms == nullptr) {
        ms = rtcNewScene(im.device);
        rtcSetSceneFlags(ms, kSceneFlags);
        rtcSetSceneBuildQuality(ms, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry mg = NewTriangles(im.device, mesh.positions, mesh);
        // In an instance, Embree runs filters on the object-space ray and normal, where the
        // counter-clockwise rule holds whatever the instance's determinant.
        install(mg, filterFor(mesh, 1.0f));
        rtcCommitGeometry(mg);
        rtcAttachGeometry(ms, mg);
        rtcReleaseGeometry(mg);
        rtcCommitScene(ms);
        im.ThrowIfDeviceError("building a mesh scene");
      }
      g = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, ms);
      float xfm[12];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) xfm[c * 3 + r] = float(toLocal[c][r]);
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    } else {
      rec.localVertices.resize(mesh.positions.size());
      for (std::size_t v = 0; v < mesh.positions.size(); ++v)
        rec.localVertices[v] = glm::vec3(glm::dvec3(toLocal * glm::dvec4(glm::dvec3(mesh.positions[v]), 1.0)));
      g = NewTriangles(im.device, rec.localVertices, mesh);
      // A mirroring transform flips the winding of the baked copy; keep the front where it was.
      install(g, filterFor(mesh, det < 0.0 ? -1.0f : 1.0f));
    }
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(im.top, g, unsigned(i));
    rtcReleaseGeometry(g);
    im.ThrowIfDeviceError("adding geometry");
  }
  rtcCommitScene(im.top);
  im.ThrowIfDeviceError("committing the scene");
}

RayScene::~RayScene() = default;

const Scene& RayScene::SourceScene() const { return *impl_->scene; }
const EffectsUsed& RayScene::Effects() const { return impl_->effects; }
int RayScene::FilterGeometryCount() const { return impl_->effects.filterGeometries; }
std::int64_t RayScene::PrimitiveOffset(int instance) const {
  return impl_->instances.at(std::size_t(instance)).primitiveOffset;
}
glm::dvec3 RayScene::FrameOrigin() const { return impl_->frameOrigin; }
double RayScene::FrameScale() const { return impl_->frameScale; }

namespace {
// The point where the ray o + t d meets the plane of (a, b, c), in double; `fallback` when the
// ray runs (nearly) parallel to it (|cos| < 1e-9) or the triangle is degenerate.
glm::dvec3 RayPlanePoint(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& o,
                         const glm::dvec3& d, const glm::dvec3& fallback) {
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double denom = glm::dot(d, n);
  const double scale = glm::length(n) * glm::length(d);
  if (!(std::abs(denom) > 1e-9 * scale)) return fallback;
  const glm::dvec3 p = o + (glm::dot(a - o, n) / denom) * d;
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) ? p : fallback;
}
}  // namespace

RebuiltHit RebuildHit(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v,
                      const glm::dvec3& rayOrigin, const glm::dvec3& rayDirection) {
  const InstanceRecord& rec = impl.instances[std::size_t(instance)];
  const Mesh& mesh = impl.scene->meshes[std::size_t(rec.mesh)];
  const glm::uvec3 tri = mesh.triangles[prim];
  const double bu = u, bv = v, bw = 1.0 - bu - bv;
  RebuiltHit h;
  auto unit = [](const glm::dvec3& c) {
    const double len = glm::length(c);
    return len > 0.0 ? c / len : glm::dvec3(0.0);
  };
  if (!rec.instanced) {
    const glm::dvec3 a(rec.localVertices[tri.x]), b(rec.localVertices[tri.y]), c(rec.localVertices[tri.z]);
    h.positionLocal = RayPlanePoint(a, b, c, rayOrigin, rayDirection, bw * a + bu * b + bv * c);
    h.normal = unit(glm::cross(b - a, c - a));
    return h;
  }
  const glm::dvec3 a(mesh.positions[tri.x]), b(mesh.positions[tri.y]), c(mesh.positions[tri.z]);
  h.instanced = true;
  const glm::dvec3 oObject(rec.localToObject * glm::dvec4(rayOrigin, 1.0));
  const glm::dvec3 dObject(glm::dmat3(rec.localToObject) * rayDirection);
  h.positionObject = RayPlanePoint(a, b, c, oObject, dObject, bw * a + bu * b + bv * c);
  h.normalObject = unit(glm::cross(b - a, c - a));
  h.positionLocal = glm::dvec3(rec.objectToLocal * glm::dvec4(h.positionObject, 1.0));
  h.normal = unit(rec.normalToLocal * h.normalObject);
  return h;
}

glm::dvec3 ShadingNormal(const RayScene::Impl& impl, int instance, unsigned prim, float u, float v,
                         const glm::dvec3& geometricNormal) {
  const InstanceRecord& rec = impl.instances[std::size_t(instance)];
  const Mesh& mesh = impl.scene->meshes[std::size_t(rec.mesh)];
  if (mesh.normals.empty()) return geometricNormal;
  const glm::uvec3 tri = mesh.triangles[prim];
  const double bu = u, bv = v, bw = 1.0 - bu - bv;
  const glm::dvec3 n = bw * glm::dvec3(mesh.normals[tri.x]) + bu * glm::dvec3(mesh.normals[tri.y]) +
                       bv * glm::dvec3(mesh.normals[tri.z]);
  // The instance's normal matrix; for baked copies the same matrix (their vertices were moved by it).
  const glm::dvec3 w = rec.normalToLocal * n;
  const double len = glm::length(w);
  if (!(len > 0.0) || !std::isfinite(len)) return geometricNormal;
  return w / len;
}

glm::vec3 AoRayOrigin(const RayScene::Impl& impl, int instance, const RebuiltHit& hit, double facingSign) {
  const glm::vec3 n(facingSign * hit.normal);
  if (!hit.instanced) return OffsetRayOrigin(glm::vec3(hit.positionLocal), n);
  const InstanceRecord& rec = impl.instances[std::size_t(instance)];
  const glm::vec3 po = OffsetRayOrigin(glm::vec3(hit.positionObject), glm::vec3(facingSign * hit.normalObject));
  const glm::dvec3 pl(rec.objectToLocal * glm::dvec4(glm::dvec3(po), 1.0));
  return OffsetRayOrigin(glm::vec3(pl), n);
}

}  // namespace ao
