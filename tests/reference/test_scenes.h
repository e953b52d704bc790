// Small hand-built ao::Scene geometry for the reference tests (independent of the built-ins, so the
// tests know every vertex): tessellated quads, planes, UV spheres.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/constants.h"
#include "ao/core/scene.h"

namespace ao::test {

// Appends a quad p0 p1 p2 p3 (counter-clockwise seen from the front) split into n x n cells, with
// UVs (0,0) at p0 and (1,1) at p2, to `mesh`.
inline void AddQuad(Mesh& mesh, glm::dvec3 p0, glm::dvec3 p1, glm::dvec3 p2, glm::dvec3 p3, int n = 1) {
  const auto base = unsigned(mesh.positions.size());
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n, t = double(j) / n;
      const glm::dvec3 p = (1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3;
      mesh.positions.emplace_back(p);
      mesh.uvs.emplace_back(float(s), float(t));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const unsigned a = base + unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n + 1) + 1,
                     d = a + unsigned(n + 1);
      mesh.triangles.emplace_back(a, b, c);
      mesh.triangles.emplace_back(a, c, d);
    }
  }
}

// The plane through `origin` spanned by unit axes u, v (front side u x v), cut at the coordinates
// `breaks` (ascending, same list for u and v): a graded grid with small cells where breaks are dense.
inline Mesh GradedPlane(glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v, const std::vector<double>& breaks) {
  Mesh m;
  m.name = "graded-plane";
  const auto n = unsigned(breaks.size());
  for (double bv : breaks)
    for (double bu : breaks) m.positions.emplace_back(origin + bu * u + bv * v);
  for (unsigned j = 0; j + 1 < n; ++j) {
    for (unsigned i = 0; i + 1 < n; ++i) {
      const unsigned a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  }
  return m;
}

// Symmetric breaks 0, +-first, +-2 first, +-4 first, ... up to +-limit (doubling cell sizes).
inline std::vector<double> DoublingBreaks(double first, double limit) {
  std::vector<double> pos;
  for (double b = first; b < limit; b *= 2.0) pos.push_back(b);
  pos.push_back(limit);
  std::vector<double> out;
  for (auto it = pos.rbegin(); it != pos.rend(); ++it) out.push_back(-*it);
  out.push_back(0.0);
  out.insert(out.end(), pos.begin(), pos.end());
  return out;
}

// Adds `mesh` to the scene with one identity instance (or `objectToWorld`); returns the mesh index.
inline int AddMesh(Scene& scene, Mesh mesh, const glm::dmat4& objectToWorld = glm::dmat4(1.0)) {
  scene.meshes.push_back(std::move(mesh));
  const int m = int(scene.meshes.size()) - 1;
  scene.instances.push_back(Instance{m, objectToWorld, scene.meshes.back().name});
  return m;
}

// The plane y = height over [-half, half]^2 in x and z, front (+y) up, n x n cells.
inline Mesh PlaneY(double height, double half, int n) {
  Mesh m;
  m.name = "plane";
  AddQuad(m, {-half, height, half}, {half, height, half}, {half, height, -half}, {-half, height, -half}, n);
  return m;
}

// Floor y = 0 (instance 0, double-sided, front +y) under a single-sided ceiling y = height
// (instance 1, material 0 with doubleSided false) whose front faces down (towards the floor) or up
// (away from it); both are squares of half-size `half` in x and z, 6 x 6 cells.
inline Scene ParallelPlanes(double height, bool ceilingFacesDown, double half = 3.0) {
  Scene s;
  s.source = ceilingFacesDown ? "test:parallel-down" : "test:parallel-up";
  Material single;
  single.doubleSided = false;
  s.materials.push_back(single);
  AddMesh(s, PlaneY(0.0, half, 6));
  Mesh ceiling;
  if (ceilingFacesDown) {
    AddQuad(ceiling, {-half, height, -half}, {half, height, -half}, {half, height, half}, {-half, height, half}, 6);
  } else {
    ceiling = PlaneY(height, half, 6);
  }
  ceiling.name = "ceiling";
  ceiling.material = 0;
  AddMesh(s, std::move(ceiling));
  return s;
}

// UV sphere, outward counter-clockwise faces, `seg` segments around and `rings` rings.
inline Mesh Sphere(glm::dvec3 centre, double r, int seg, int rings) {
  Mesh m;
  m.name = "sphere";
  for (int j = 0; j <= rings; ++j) {
    const double th = kPi * j / rings;
    for (int i = 0; i <= seg; ++i) {
      const double ph = 2 * kPi * i / seg;
      m.positions.emplace_back(centre +
                               r * glm::dvec3(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph)));
    }
  }
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < seg; ++i) {
      const unsigned a = unsigned(j * (seg + 1) + i), b = a + 1, c = a + unsigned(seg + 1), d = c + 1;
      if (j != 0) m.triangles.emplace_back(a, c, b);
      if (j != rings - 1) m.triangles.emplace_back(b, c, d);
    }
  }
  return m;
}

// A camera at `eye` looking at `target` (up +y unless the view is vertical, then -z).
inline Camera LookCamera(glm::dvec3 eye, glm::dvec3 target, int w, int h, double yfovDeg = 60.0) {
  const glm::dvec3 f = glm::normalize(target - eye);
  const glm::dvec3 up = std::abs(f.y) > 0.99 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
  Camera c = Camera::LookAt(eye, target, up);
  c.width = w;
  c.height = h;
  c.yfovRad = yfovDeg * 3.14159265358979323846 / 180.0;
  return c;
}

// Shared by the closed-form tests. The image: 1728 pixels, so an image mean's standard error is
// ~1e-4..1e-3 at 256 spp. The parallel planes' ceiling height and the crease's opening angle:
// non-dyadic (DESIGN.md §5), so stratification cannot make a result exact by luck.
inline constexpr int kW = 48, kH = 36;
inline constexpr double kHeight = 0.37;
inline constexpr double kCreaseAngle = 73.0 * kPi / 180.0;

}  // namespace ao::test
