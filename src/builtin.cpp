// Built-in procedural scenes (builtin:NAME?k=v). Y is up in every scene. The closed-form scenes
// follow DESIGN.md §5; their default parameters are deliberately non-dyadic (0.37, not 0.5), so
// stratified estimates cannot be exact by accident. Every scene takes the generic parameters
// `scale` and `tx`, `ty`, `tz`: geometry, camera and radius are scaled about the origin and then
// translated, which the invariance tests use (DESIGN.md §6); `flip=1` reverses every winding.
#include "ao/core/builtin.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <utility>

#include "ao/core/constants.h"
#include "ao/core/error.h"

namespace ao {

namespace {

double Deg(double d) { return d * kPi / 180.0; }

// Geometry is built in double and rounded to float once, after the generic scale and offset.
struct Builder {
  Scene scene;
  std::vector<std::vector<glm::dvec3>> positions;  // per mesh, double precision until Finish

  int NewMesh(const std::string& name) {
    scene.meshes.push_back(Mesh{});
    scene.meshes.back().name = name;
    positions.emplace_back();
    return int(scene.meshes.size()) - 1;
  }
  std::uint32_t Vertex(int m, glm::dvec3 p) {
    positions[std::size_t(m)].push_back(p);
    return std::uint32_t(positions[std::size_t(m)].size() - 1);
  }
  void Tri(int m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    scene.meshes[std::size_t(m)].triangles.emplace_back(a, b, c);
  }
  // Quad a-b-c-d (counter-clockwise seen from the side its normal faces) as an n×n grid.
  void Quad(int m, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 d, int n = 1) {
    const std::uint32_t base = std::uint32_t(positions[std::size_t(m)].size());
    for (int j = 0; j <= n; ++j) {
      const double v = double(j) / n;
      for (int i = 0; i <= n; ++i) {
        const double u = double(i) / n;
        Vertex(m, (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * d + u * c));
      }
    }
    const std::uint32_t row = std::uint32_t(n + 1);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::uint32_t k = base + std::uint32_t(j) * row + std::uint32_t(i);
        Tri(m, k, k + 1, k + row + 1);
        Tri(m, k, k + row + 1, k + row);
      }
  }
  // Axis-aligned box, outward-facing.
  void Box(int m, glm::dvec3 lo, glm::dvec3 hi) {
    const glm::dvec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                             {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    Quad(m, p[4], p[5], p[6], p[7]);  // +z
    Quad(m, p[1], p[0], p[3], p[2]);  // -z
    Quad(m, p[5], p[1], p[2], p[6]);  // +x
    Quad(m, p[0], p[4], p[7], p[3]);  // -x
    Quad(m, p[7], p[6], p[2], p[3]);  // +y
    Quad(m, p[0], p[1], p[5], p[4]);  // -y
  }
  // UV sphere with `slices` around y and `stacks` from pole to pole, outward-facing.
  void Sphere(int m, glm::dvec3 c, double r, int slices, int stacks) {
    const std::uint32_t base = std::uint32_t(positions[std::size_t(m)].size());
    for (int j = 0; j <= stacks; ++j) {
      const double th = kPi * j / stacks;
      for (int i = 0; i <= slices; ++i) {
        const double ph = 2 * kPi * i / slices;
        Vertex(m, c + r * glm::dvec3(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph)));
      }
    }
    const std::uint32_t row = std::uint32_t(slices + 1);
    for (int j = 0; j < stacks; ++j)
      for (int i = 0; i < slices; ++i) {
        const std::uint32_t k = base + std::uint32_t(j) * row + std::uint32_t(i);
        if (j != 0) Tri(m, k, k + row, k + 1);
        if (j != stacks - 1) Tri(m, k + 1, k + row, k + row + 1);
      }
  }
  // Vertical cylinder (closed) standing on y = y0.
  void Cylinder(int m, glm::dvec3 base, double r, double h, int slices) {
    const std::uint32_t b0 = std::uint32_t(positions[std::size_t(m)].size());
    for (int i = 0; i < slices; ++i) {
      const double ph = 2 * kPi * i / slices;
      const glm::dvec3 d(std::cos(ph) * r, 0, -std::sin(ph) * r);
      Vertex(m, base + d);
      Vertex(m, base + d + glm::dvec3(0, h, 0));
    }
    const std::uint32_t cb = Vertex(m, base), ct = Vertex(m, base + glm::dvec3(0, h, 0));
    for (int i = 0; i < slices; ++i) {
      const std::uint32_t a = b0 + 2 * std::uint32_t(i), b = b0 + 2 * std::uint32_t((i + 1) % slices);
      Tri(m, a, b, b + 1);
      Tri(m, a, b + 1, a + 1);
      Tri(m, cb, b, a);
      Tri(m, ct, a + 1, b + 1);
    }
  }
  Scene Finish(double scale, glm::dvec3 offset, bool flipWinding) {
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
      if (flipWinding)
        for (glm::uvec3& t : scene.meshes[m].triangles) std::swap(t.y, t.z);
      auto& out = scene.meshes[m].positions;
      out.clear();
      for (const glm::dvec3& p : positions[m]) out.push_back(glm::vec3(p * scale + offset));
      scene.instances.push_back(Instance{int(m), glm::dmat4(1.0), scene.meshes[m].name});
    }
    return std::move(scene);
  }
};

using Params = std::map<std::string, double>;

struct Spec {
  BuiltinInfo info;
  int width = 320, height = 240;
  // Builds geometry in unscaled units and returns the camera (LookAt + projection) and radius.
  std::function<void(Builder&, const Params&, Camera&, double&)> build;
};

double P(const Params& p, const char* k) { return p.at(k); }

Camera Persp(glm::dvec3 eye, glm::dvec3 target, double fovDeg) {
  Camera c = Camera::LookAt(eye, target, {0, 1, 0});
  c.yfovRad = Deg(fovDeg);
  return c;
}

const std::vector<Spec>& Specs() {
  static const std::vector<Spec> specs = [] {
    std::vector<Spec> s;
    s.push_back({{"plane",
                  "open plane y = 0 (A = 1 under every definition)",
                  {{"size", 400.0, "half-width of the square, world units"},
                   {"yfov_deg", 50.0, "vertical field of view, degrees"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double L = P(p, "size");
                   const int m = b.NewMesh("plane");
                   b.Quad(m, {-L, 0, L}, {L, 0, L}, {L, 0, -L}, {-L, 0, -L}, 4);
                   cam = Persp({0.0, 1.7, 3.1}, {0.0, 0.0, -0.6}, P(p, "yfov_deg"));
                   radius = 1.0;
                 }});
    s.push_back({{"crease",
                  "floor y = 0 (x >= 0) and a second face at interior angle phi about the z axis; "
                  "O_cos = (1 + cos phi)/2, O_uni = 1 - phi/pi",
                  {{"angle_deg", 90.0, "interior opening angle phi, degrees, (0, 180]"},
                   {"size", 400.0, "extent of each face from the edge, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double phi = Deg(P(p, "angle_deg"));
                   if (!(phi > 0.0 && phi <= kPi)) throw Error("builtin:crease: angle_deg must be in (0, 180]");
                   const double L = P(p, "size");
                   const glm::dvec3 d(std::cos(phi), std::sin(phi), 0.0);
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {0, 0, L}, {L, 0, L}, {L, 0, -L}, {0, 0, -L}, 4);
                   const int w = b.NewMesh("face");
                   b.Quad(w, d * L + glm::dvec3(0, 0, L), glm::dvec3(0, 0, L), glm::dvec3(0, 0, -L),
                          d * L + glm::dvec3(0, 0, -L), 4);
                   // Look along the bisector into the crease, from a point inside it.
                   const glm::dvec3 bis(std::cos(0.5 * phi), std::sin(0.5 * phi), 0.0);
                   cam = Persp(bis * 2.3 + glm::dvec3(0, 0, 1.9), bis * 0.35, 55.0);
                   radius = 1.0;
                 }});
    s.push_back({{"parallel_plane",
                  "floor y = 0 under a parallel ceiling at height h; R > h: "
                  "O_cos = 1 - (h/R)^2, O_uni = 1 - h/R",
                  {{"height", 0.37, "ceiling height h, world units"},
                   {"size", 400.0, "half-width of both planes, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double h = P(p, "height"), L = P(p, "size");
                   if (!(h > 0.0)) throw Error("builtin:parallel_plane: height must be positive");
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {-L, 0, L}, {L, 0, L}, {L, 0, -L}, {-L, 0, -L}, 4);
                   const int c = b.NewMesh("ceiling");
                   b.Quad(c, {-L, h, -L}, {L, h, -L}, {L, h, L}, {-L, h, L}, 4);
                   cam = Persp({0, 0.8 * h, 0}, {0, 0, -1.2 * h}, 70.0);
                   radius = 1.0;
                 }});
    s.push_back({{"wall",
                  "floor y = 0 meeting a wall x = 0 (x >= 0 side); point at distance x, k = x/R < 1: "
                  "O_cos = (acos k - k sqrt(1 - k^2))/pi",
                  {{"size", 400.0, "extent of floor and wall, world units"},
                   {"radius", 1.0, "default AO radius R, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double L = P(p, "size");
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {0, 0, L}, {L, 0, L}, {L, 0, -L}, {0, 0, -L}, 4);
                   const int w = b.NewMesh("wall");
                   b.Quad(w, {0, L, L}, {0, 0, L}, {0, 0, -L}, {0, L, -L}, 4);
                   radius = P(p, "radius");
                   cam = Persp({1.9 * radius, 1.3 * radius, 0.0}, {0.4 * radius, 0.0, 0.0}, 60.0);
                 }});
    s.push_back({{"sphere",
                  "sphere of radius r, centre at height c above the plane y = 0 (c > r); "
                  "O_cos = cos(theta) (r/d)^2, O_uni = 1 - sqrt(1 - (r/d)^2)",
                  {{"radius", 0.37, "sphere radius r, world units"},
                   {"centre_height", 0.93, "height c of the sphere's centre, world units"},
                   {"slices", 256.0, "tessellation around the vertical axis"},
                   {"size", 400.0, "half-width of the plane, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double r = P(p, "radius"), c = P(p, "centre_height"), L = P(p, "size");
                   const int slices = int(P(p, "slices"));
                   if (!(r > 0.0 && c > r)) throw Error("builtin:sphere: needs radius > 0 and centre_height > radius");
                   if (slices < 8 || slices > 4096) throw Error("builtin:sphere: slices must be in [8, 4096]");
                   const int f = b.NewMesh("plane");
                   b.Quad(f, {-L, 0, L}, {L, 0, L}, {L, 0, -L}, {-L, 0, -L}, 4);
                   const int s2 = b.NewMesh("sphere");
                   b.Sphere(s2, {0, c, 0}, r, slices, slices / 2);
                   cam = Persp({0, 3.2 * c, 2.6 * c}, {0, 0, 0}, 55.0);
                   radius = std::numeric_limits<double>::infinity();
                 }});
    s.push_back({{"heightfield",
                  "terrain y = f(x, z) from a sum of sines on a grid; orthographic camera "
                  "straight down the y axis (HBAO integrates its uniform AO exactly)",
                  {{"size", 4.0, "half-width of the terrain, world units"},
                   {"amplitude", 0.37, "height scale, world units"},
                   {"grid", 256.0, "quads per side"}}},
                 256,
                 256,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double L = P(p, "size"), a = P(p, "amplitude");
                   const int n = int(P(p, "grid"));
                   if (n < 2 || n > 4096) throw Error("builtin:heightfield: grid must be in [2, 4096]");
                   const int m = b.NewMesh("terrain");
                   auto height = [&](double x, double z) {
                     return a * (0.6 * std::sin(1.3 * x + 0.4) * std::cos(1.1 * z - 0.3) +
                                 0.3 * std::sin(2.9 * x - 1.7 * z + 1.1) + 0.17 * std::cos(4.3 * z + 0.7 * x));
                   };
                   for (int j = 0; j <= n; ++j)
                     for (int i = 0; i <= n; ++i) {
                       const double x = -L + 2 * L * i / n, z = -L + 2 * L * j / n;
                       b.Vertex(m, {x, height(x, z), z});
                     }
                   const std::uint32_t row = std::uint32_t(n + 1);
                   for (int j = 0; j < n; ++j)
                     for (int i = 0; i < n; ++i) {
                       const std::uint32_t k = std::uint32_t(j) * row + std::uint32_t(i);
                       b.Tri(m, k, k + row, k + row + 1);
                       b.Tri(m, k, k + row + 1, k + 1);
                     }
                   cam = Camera::LookAt({0, 10 * a + 2, 0}, {0, 0, 0}, {0, 0, -1});
                   cam.projection = Projection::kOrthographic;
                   cam.orthoHeight = 1.2 * L;
                   radius = 1.0;
                 }});
    s.push_back({{"box_room",
                  "closed room with a table-like block and a pillar; camera inside",
                  {{"width", 4.7, "room width (x), world units"},
                   {"depth", 6.1, "room depth (z), world units"},
                   {"height", 2.9, "room height, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double W = 0.5 * P(p, "width"), D = 0.5 * P(p, "depth"), H = P(p, "height");
                   const int r = b.NewMesh("room");
                   b.Quad(r, {-W, 0, -D}, {W, 0, -D}, {W, 0, D}, {-W, 0, D},
                          8);  // floor; the room is double-sided, winding is irrelevant
                   b.Quad(r, {-W, H, D}, {W, H, D}, {W, H, -D}, {-W, H, -D}, 8);    // ceiling
                   b.Quad(r, {-W, 0, -D}, {-W, H, -D}, {W, H, -D}, {W, 0, -D}, 8);  // back wall
                   b.Quad(r, {W, 0, D}, {W, H, D}, {-W, H, D}, {-W, 0, D}, 8);      // front wall
                   b.Quad(r, {-W, 0, D}, {-W, H, D}, {-W, H, -D}, {-W, 0, -D}, 8);  // left wall
                   b.Quad(r, {W, 0, -D}, {W, H, -D}, {W, H, D}, {W, 0, D}, 8);      // right wall
                   const int t = b.NewMesh("block");
                   b.Box(t, {-0.9, 0, -1.9}, {0.7, 0.73, -0.8});
                   const int c = b.NewMesh("pillar");
                   b.Cylinder(c, {1.4, 0, -2.2}, 0.23, H, 48);
                   cam = Persp({0.3, 1.6, 0.9 * D}, {-0.1, 0.5, -D}, 65.0);
                   radius = 0.75;
                 }});
    s.push_back({{"demo",
                  "objects resting on a floor in a corner: a sphere, boxes, a pillar, a thin fin "
                  "floating in front of a wall (halos), a low-poly cylinder",
                  {}},
                 480,
                 320,
                 [](Builder& b, const Params&, Camera& cam, double& radius) {
                   const double L = 6.0;
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {-L, 0, L}, {L, 0, L}, {L, 0, -3.0}, {-L, 0, -3.0}, 8);
                   const int w = b.NewMesh("back_wall");
                   b.Quad(w, {-L, 0, -3.0}, {L, 0, -3.0}, {L, 3.3, -3.0}, {-L, 3.3, -3.0}, 8);
                   const int w2 = b.NewMesh("side_wall");
                   b.Quad(w2, {-3.1, 0, L}, {-3.1, 0, -3.0}, {-3.1, 3.3, -3.0}, {-3.1, 3.3, L}, 8);
                   const int s1 = b.NewMesh("sphere");
                   b.Sphere(s1, {0.35, 0.63, -0.9}, 0.63, 96, 48);
                   const int bx = b.NewMesh("box");
                   b.Box(bx, {-2.3, 0, -2.6}, {-1.1, 1.13, -1.4});
                   const int bx2 = b.NewMesh("small_box");
                   b.Box(bx2, {1.2, 0, -0.3}, {1.75, 0.41, 0.29});
                   const int c = b.NewMesh("pillar");
                   b.Cylinder(c, {2.1, 0, -2.2}, 0.31, 3.3, 64);
                   const int lp = b.NewMesh("lowpoly_cylinder");
                   b.Cylinder(lp, {-0.9, 0, 0.6}, 0.37, 0.53, 7);
                   const int fin = b.NewMesh("fin");
                   b.Box(fin, {-0.7, 0.9, -2.45}, {0.9, 1.0, -2.38});  // thin slab floating in front of the wall
                   cam = Persp({1.2, 2.2, 4.3}, {-0.3, 0.55, -1.2}, 50.0);
                   radius = 0.8;
                 }});
    s.push_back({{"fence",
                  "thin occluders on a floor: a row of poles, a picket fence and a fin a few pixels wide",
                  {{"pole_radius", 0.023, "radius of the poles, world units"},
                   {"fin_thickness", 0.011, "thickness of the fin and the pickets, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double r = P(p, "pole_radius"), t = P(p, "fin_thickness");
                   if (!(r > 0.0 && t > 0.0))
                     throw Error("builtin:fence: pole_radius and fin_thickness must be positive");
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8}, 8);
                   const int poles = b.NewMesh("poles");
                   for (int i = 0; i < 7; ++i) b.Cylinder(poles, {-1.9 + 0.31 * i, 0, -0.6}, r, 1.1, 12);
                   const int fence = b.NewMesh("pickets");
                   for (int i = 0; i < 19; ++i) {
                     const double x = -0.1 + 0.097 * i;
                     b.Box(fence, {x, 0, 0.3}, {x + 0.041, 0.67, 0.3 + t});
                   }
                   b.Box(fence, {-0.1, 0.47, 0.3 + t}, {1.75, 0.53, 0.3 + 2 * t});  // rail
                   const int fin = b.NewMesh("fin");
                   b.Box(fin, {-1.3, 0, 0.9}, {-1.3 + t, 0.83, 1.7});
                   cam = Persp({0.2, 1.4, 3.3}, {0.0, 0.3, 0.0}, 55.0);
                   radius = 0.5;
                 }});
    s.push_back({{"halo",
                  "a slab floating in front of a wall and a sphere hovering over the floor: depth "
                  "discontinuities where screen-space AO draws halos",
                  {{"gap", 0.37, "distance of the slab from the wall, world units"}}},
                 320,
                 240,
                 [](Builder& b, const Params& p, Camera& cam, double& radius) {
                   const double gap = P(p, "gap");
                   if (!(gap > 0.0)) throw Error("builtin:halo: gap must be positive");
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {-6, 0, 6}, {6, 0, 6}, {6, 0, -2}, {-6, 0, -2}, 8);
                   const int w = b.NewMesh("wall");
                   b.Quad(w, {-6, 0, -2}, {6, 0, -2}, {6, 4, -2}, {-6, 4, -2}, 8);
                   const int slab = b.NewMesh("slab");
                   b.Box(slab, {-1.4, 0.9, -2 + gap}, {0.3, 2.1, -2 + gap + 0.13});
                   const int sp = b.NewMesh("sphere");
                   b.Sphere(sp, {1.1, 0.71, -0.3}, 0.41, 64, 32);
                   cam = Persp({0.0, 1.5, 3.7}, {0.0, 1.0, -1.5}, 55.0);
                   radius = 0.9;
                 }});
    s.push_back({{"degenerate",
                  "a floor whose tessellation includes zero-area triangles (repeated vertices, "
                  "collinear vertices) and needle-thin slivers, under a box",
                  {}},
                 320,
                 240,
                 [](Builder& b, const Params&, Camera& cam, double& radius) {
                   const int f = b.NewMesh("floor");
                   b.Quad(f, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, {-5, 0, -5}, 16);
                   // Zero-area triangles: a repeated vertex and three collinear vertices.
                   const std::uint32_t a = b.Vertex(f, {0.3, 0, 0.2}), c = b.Vertex(f, {0.9, 0, 0.2});
                   const std::uint32_t mid = b.Vertex(f, {0.6, 0, 0.2});
                   b.Tri(f, a, a, c);
                   b.Tri(f, a, mid, c);
                   // Slivers lying in the floor plane (coplanar overlap, 1e-6 wide).
                   for (int i = 0; i < 8; ++i) {
                     const double z = -1.0 + 0.27 * i;
                     const std::uint32_t v0 = b.Vertex(f, {-2, 0, z});
                     const std::uint32_t v1 = b.Vertex(f, {2, 0, z + 1e-6});
                     const std::uint32_t v2 = b.Vertex(f, {2, 0, z});
                     b.Tri(f, v0, v1, v2);
                   }
                   const int bx = b.NewMesh("box");
                   b.Box(bx, {-0.7, 0, -0.9}, {0.5, 0.61, 0.1});
                   cam = Persp({0.9, 1.6, 2.6}, {0.0, 0.0, -0.2}, 55.0);
                   radius = 0.7;
                 }});
    return s;
  }();
  return specs;
}

const Spec& FindSpec(const std::string& name) {
  for (const Spec& s : Specs())
    if (s.info.name == name) return s;
  std::string names;
  for (const Spec& s : Specs()) names += (names.empty() ? "" : ", ") + s.info.name;
  throw Error(fmt::format("builtin:{}: unknown built-in scene (known: {})", name, names));
}

}  // namespace

const std::vector<BuiltinInfo>& Builtins() {
  static const std::vector<BuiltinInfo> infos = [] {
    std::vector<BuiltinInfo> v;
    for (const Spec& s : Specs()) {
      BuiltinInfo info = s.info;
      info.params.push_back({"scale", 1.0, "uniform scale of geometry, camera and radius about the origin"});
      info.params.push_back({"tx", 0.0, "translation x after scaling, world units"});
      info.params.push_back({"ty", 0.0, "translation y after scaling, world units"});
      info.params.push_back({"tz", 0.0, "translation z after scaling, world units"});
      info.params.push_back({"flip", 0.0, "1 reverses the winding of every triangle"});
      v.push_back(std::move(info));
    }
    return v;
  }();
  return infos;
}

BuiltinScene MakeBuiltin(const std::string& name, const std::map<std::string, double>& params) {
  const Spec& spec = FindSpec(name);
  const BuiltinInfo* info = nullptr;
  for (const BuiltinInfo& i : Builtins())
    if (i.name == name) info = &i;
  AO_CHECK(info != nullptr);
  Params resolved;
  for (const BuiltinParam& p : info->params) resolved[p.name] = p.defaultValue;
  for (const auto& [k, v] : params) {
    if (!resolved.count(k)) {
      std::string known;
      for (const BuiltinParam& p : info->params) known += (known.empty() ? "" : ", ") + p.name;
      throw Error(fmt::format("builtin:{}: unknown parameter '{}' (known: {})", name, k, known));
    }
    if (!std::isfinite(v)) throw Error(fmt::format("builtin:{}: parameter '{}' is not finite", name, k));
    resolved[k] = v;
  }
  const double scale = resolved["scale"];
  if (!(scale > 0.0)) throw Error(fmt::format("builtin:{}: scale must be positive", name));
  for (const BuiltinParam& p : info->params)
    if (p.name == "size" && !(resolved[p.name] > 0.0))
      throw Error(fmt::format("builtin:{}: size must be positive", name));
  const glm::dvec3 offset(resolved["tx"], resolved["ty"], resolved["tz"]);

  Builder b;
  Camera cam;
  double radius = 1.0;
  spec.build(b, resolved, cam, radius);
  BuiltinScene out;
  out.scene = b.Finish(scale, offset, resolved["flip"] != 0.0);
  out.scene.source = "builtin:" + name;
  // Scale and translate the camera with the scene: rotation unchanged, eye moved.
  cam.cameraToWorld[3] = glm::dvec4(glm::dvec3(cam.cameraToWorld[3]) * scale + offset, 1.0);
  cam.orthoHeight *= scale;
  cam.width = spec.width;
  cam.height = spec.height;
  out.camera = cam;
  out.radiusWorld = radius * scale;
  out.params = resolved;
  return out;
}

BuiltinScene MakeBuiltinFromSpec(const std::string& text) {
  constexpr const char* kPrefix = "builtin:";
  if (text.rfind(kPrefix, 0) != 0) throw Error(fmt::format("'{}' does not start with builtin:", text));
  const std::string rest = text.substr(8);
  const std::size_t q = rest.find('?');
  const std::string name = rest.substr(0, q);
  std::map<std::string, double> params;
  if (q != std::string::npos) {
    std::string query = rest.substr(q + 1);
    std::size_t pos = 0;
    while (pos <= query.size()) {
      const std::size_t amp = std::min(query.find('&', pos), query.size());
      const std::string kv = query.substr(pos, amp - pos);
      const std::size_t eq = kv.find('=');
      if (kv.empty() || eq == std::string::npos || eq == 0)
        throw Error(fmt::format("{}: parameter '{}' is not key=value", text, kv));
      const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || end != value.c_str() + value.size())
        throw Error(fmt::format("{}: parameter {} = '{}' is not a number", text, key, value));
      if (params.count(key)) throw Error(fmt::format("{}: parameter {} given twice", text, key));
      params[key] = v;
      pos = amp + 1;
    }
  }
  return MakeBuiltin(name, params);
}

}  // namespace ao
