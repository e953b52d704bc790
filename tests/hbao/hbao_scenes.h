// Analytic G-buffers for the HBAO, GTAO and SAO tests: primary rays intersected with planes, a
// crease, a floor-wall-quad scene and a compact-support heightfield in double precision, so tests
// need neither Embree nor EXR files.
#pragma once

#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <limits>
#include <optional>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/constants.h"
#include "ao/core/gbuffer.h"

namespace ao::test {

struct AnalyticHit {
  double t;           // ray parameter (world units)
  glm::dvec3 normal;  // world-space unit normal (any orientation; flipped to face the camera)
  int id;
};
using Intersector = std::function<std::optional<AnalyticHit>(const Ray&)>;

// A perspective camera looking from `eye` at `target` (up +y), w x h pixels, `fovDeg` vertical.
inline Camera Perspective(glm::dvec3 eye, glm::dvec3 target, int w, int h, double fovDeg = 60.0) {
  Camera c = Camera::LookAt(eye, target, {0.0, 1.0, 0.0});
  c.width = w;
  c.height = h;
  c.yfovRad = fovDeg * kPi / 180.0;
  return c;
}

// An orthographic camera looking from `eye` at `target` (up +y), w x h pixels, `height` world
// units of view.
inline Camera Orthographic(glm::dvec3 eye, glm::dvec3 target, int w, int h, double height) {
  Camera c = Perspective(eye, target, w, h);
  c.projection = Projection::kOrthographic;
  c.orthoHeight = height;
  return c;
}

// Fills every plane of a G-buffer from primary rays through the pixel centres.
inline GBuffer MakeGBuffer(const Camera& cam, const Intersector& intersect) {
  GBuffer g;
  g.Allocate(cam, false);
  const glm::dmat4 w2c = cam.WorldToCamera();
  const glm::dvec3 viewAxis = glm::dvec3(cam.cameraToWorld * glm::dvec4(0, 0, -1, 0));
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Ray ray = cam.PrimaryRay(x + 0.5, y + 0.5);
      const std::optional<AnalyticHit> hit = intersect(ray);
      if (!hit || !(hit->t > 0.0)) continue;
      const glm::dvec3 pw = ray.origin + hit->t * ray.direction;
      const double depth = glm::dot(pw - cam.Eye(), viewAxis);
      if (!(depth > 0.0)) continue;
      const glm::dvec3 pv = cam.ViewPosition(x + 0.5, y + 0.5, depth);
      glm::dvec3 n = glm::normalize(glm::dvec3(w2c * glm::dvec4(hit->normal, 0.0)));
      const glm::dvec3 toEye = cam.projection == Projection::kPerspective ? -pv : glm::dvec3(0, 0, 1);
      if (glm::dot(n, toEye) < 0.0) n = -n;
      g.depth(x, y) = float(depth);
      g.px(x, y) = float(pv.x);
      g.py(x, y) = float(pv.y);
      g.pz(x, y) = float(pv.z);
      g.nx(x, y) = float(n.x);
      g.ny(x, y) = float(n.y);
      g.nz(x, y) = float(n.z);
      g.id(x, y) = hit->id;
    }
  }
  return g;
}

// Infinite plane n.x = offset.
inline std::optional<AnalyticHit> HitPlane(const Ray& r, glm::dvec3 n, double offset, int id) {
  const double denom = glm::dot(n, r.direction);
  if (std::abs(denom) < 1e-300) return std::nullopt;
  const double t = (offset - glm::dot(n, r.origin)) / denom;
  if (!(t > 0.0)) return std::nullopt;
  return AnalyticHit{t, n, id};
}

// A tilted plane through the origin, normal (0.3, 1, 0.2) normalised: no dyadic angles.
inline Intersector TiltedPlane() {
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
  return [n](const Ray& r) { return HitPlane(r, n, 0.0, 0); };
}

// The tilted plane with a sphere of radius rho half sunk into it below `target`'s foot point:
// the control scene of the open-plane test (occlusion where the sphere meets the plane).
inline Intersector PlaneWithSphere(glm::dvec3 target, double rho) {
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
  const glm::dvec3 c = target - glm::dot(n, target) * n + 0.5 * rho * n;
  return [n, c, rho](const Ray& r) -> std::optional<AnalyticHit> {
    std::optional<AnalyticHit> best = HitPlane(r, n, 0.0, 0);
    const glm::dvec3 oc = r.origin - c;
    const double b = glm::dot(oc, r.direction), q = glm::dot(oc, oc) - rho * rho;
    const double disc = b * b - q;
    if (disc >= 0.0) {
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && (!best || t < best->t)) best = AnalyticHit{t, glm::normalize(r.origin + t * r.direction - c), 1};
    }
    return best;
  };
}

// A V-shaped valley along the world z axis with interior opening angle phi (rad), edge on the
// z axis, opening towards +y: face A is x <= 0, face B is x >= 0, each rising at (pi - phi)/2.
inline Intersector Crease(double phi) {
  const double rise = 0.5 * (3.14159265358979323846 - phi);
  const glm::dvec3 nA(std::sin(rise), std::cos(rise), 0.0);   // face A: y = -x tan(rise), x <= 0
  const glm::dvec3 nB(-std::sin(rise), std::cos(rise), 0.0);  // face B: y = x tan(rise), x >= 0
  return [nA, nB](const Ray& r) -> std::optional<AnalyticHit> {
    std::optional<AnalyticHit> best;
    for (int f = 0; f < 2; ++f) {
      const glm::dvec3 n = f == 0 ? nA : nB;
      std::optional<AnalyticHit> h = HitPlane(r, n, 0.0, f);
      if (!h) continue;
      const glm::dvec3 p = r.origin + h->t * r.direction;
      if ((f == 0 && p.x > 0.0) || (f == 1 && p.x < 0.0)) continue;
      if (!best || h->t < best->t) best = h;
    }
    return best;
  };
}

// Heightfield z = f(x, y) = sum of compact bumps a (1 - r^2/rho^2)^2 (C1, zero outside rho) on the
// plane z = 0. Non-dyadic parameters (DESIGN.md §5).
struct Bump {
  double cx, cy, rho, a;
};
inline std::vector<Bump> HeightfieldBumps() {
  return {{-0.37, 0.21, 0.83, 0.61}, {0.52, -0.43, 0.67, 0.47}, {0.11, 0.93, 0.59, 0.33}, {-0.29, -1.07, 0.71, 0.52}};
}
inline double HeightAt(const std::vector<Bump>& bumps, double x, double y) {
  double z = 0.0;
  for (const Bump& b : bumps) {
    const double q = 1.0 - ((x - b.cx) * (x - b.cx) + (y - b.cy) * (y - b.cy)) / (b.rho * b.rho);
    if (q > 0.0) z += b.a * q * q;
  }
  return z;
}
inline glm::dvec2 HeightGradient(const std::vector<Bump>& bumps, double x, double y) {
  glm::dvec2 g(0.0);
  for (const Bump& b : bumps) {
    const double q = 1.0 - ((x - b.cx) * (x - b.cx) + (y - b.cy) * (y - b.cy)) / (b.rho * b.rho);
    if (q > 0.0) {
      const double k = b.a * 2.0 * q * (-2.0 / (b.rho * b.rho));
      g += k * glm::dvec2(x - b.cx, y - b.cy);
    }
  }
  return g;
}

// Orthographic camera looking straight down (-z world) at the heightfield: the ray of pixel
// (x, y) hits z = f exactly at its (x, y), so the G-buffer is exact to float rounding.
inline GBuffer HeightfieldGBuffer(const Camera& cam, const std::vector<Bump>& bumps) {
  return MakeGBuffer(cam, [&bumps, &cam](const Ray& r) -> std::optional<AnalyticHit> {
    const double z = HeightAt(bumps, r.origin.x, r.origin.y);
    const glm::dvec2 g = HeightGradient(bumps, r.origin.x, r.origin.y);
    const double t = (r.origin.z - z);  // direction is (0, 0, -1)
    (void)cam;
    return AnalyticHit{t, glm::normalize(glm::dvec3(-g.x, -g.y, 1.0)), 0};
  });
}

// The SIMD, determinism and SAO tests' scene, perspective or orthographic: depth discontinuities,
// sky and the image border. The floor y = -1 (ending at z = -3), the wall z = -3 (ending at
// y = 1.3 and x = 2.1, sky beyond) and a tilted quad floating in front of the wall: non-dyadic
// sizes (DESIGN.md §5).
inline GBuffer WallScene(int w, int h, bool ortho) {
  Camera cam = Camera::LookAt({0.3, 0.2, 5.0}, {0.0, -0.1, 0.0}, {0.0, 1.0, 0.0});
  cam.width = w;
  cam.height = h;
  if (ortho) {
    cam.projection = Projection::kOrthographic;
    cam.orthoHeight = 3.7;
  }
  auto scene = [](const Ray& r) -> std::optional<AnalyticHit> {
    std::optional<AnalyticHit> best;
    auto consider = [&](std::optional<AnalyticHit> hit, auto inside) {
      if (!hit) return;
      const glm::dvec3 p = r.origin + hit->t * r.direction;
      if (inside(p) && (!best || hit->t < best->t)) best = hit;
    };
    consider(HitPlane(r, {0, 0, 1}, -3.0, 0), [](glm::dvec3 p) { return p.y < 1.3 && p.x < 2.1; });
    consider(HitPlane(r, {0, 1, 0}, -1.0, 1), [](glm::dvec3 p) { return p.z > -3.0; });
    consider(HitPlane(r, glm::normalize(glm::dvec3(0.2, 0.1, 1)), 0.7, 2),
             [](glm::dvec3 p) { return std::abs(p.x + 0.4) < 0.6 && p.y > -0.7 && p.y < 0.5; });
    return best;
  };
  return MakeGBuffer(cam, scene);
}

// WallScene plus sky holes of every kind RunHbao's geometry rule knows: id -1, depth 0, +Inf
// and NaN.
inline GBuffer HoledWallScene(int w, int h, bool ortho) {
  GBuffer g = WallScene(w, h, ortho);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int k = (x * 7 + y * 3) % 23;
      if (k == 5) g.id(x, y) = -1;
      if (k == 11) g.depth(x, y) = 0.0f;
      if (k == 17) g.depth(x, y) = std::numeric_limits<float>::infinity();
      if (k == 19) g.depth(x, y) = std::numeric_limits<float>::quiet_NaN();
    }
  return g;
}

// The orthographic top view of the bump heightfield (occlusion in the valleys between bumps), w x h
// pixels over an ortho height of 3.1 units.
inline GBuffer TopViewHeightfield(int w, int h) {
  Camera top = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  top.projection = Projection::kOrthographic;
  top.orthoHeight = 3.1;
  top.width = w;
  top.height = h;
  return HeightfieldGBuffer(top, HeightfieldBumps());
}

}  // namespace ao::test
