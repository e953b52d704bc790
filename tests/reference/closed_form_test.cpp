// Every closed form of DESIGN.md §5 (plus derived falloff/bias variants), under both weightings and
// finite/infinite radius, within 4 standard errors at a fixed seed.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "ao/core/constants.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

using test::AddMesh;
using test::Compare;
using test::ExpectMatches;
using test::LookCamera;
using test::RunReference;
using test::Truth;

using test::kH;
using test::kW;
using test::OnFloorNearCentre;

ReferenceSettings Settings(Weighting w, double radius, Falloff::Kind falloff = Falloff::Kind::kNone,
                           double biasDeg = 0.0, std::int64_t spp = 256) {
  ReferenceSettings s;
  s.definition.weighting = w;
  s.definition.radiusWorld = radius;
  s.definition.falloff.kind = falloff;
  s.definition.angleBiasRad = biasDeg * kPi / 180.0;
  s.spp = spp;
  s.seed = 20240607;
  return s;
}

// --- Parallel plane: floor y = 0, single-sided ceiling y = h facing down. The camera above the
// ceiling sees through its back (primary rays cull it), AO rays are blocked by both sides. The
// planes (half-size 3) reach beyond R = 1 from every compared pixel (|x|, |z| <= 1.5): no
// tessellation allowance.
constexpr double kH0 = 0.37;
Scene ParallelPlanes() {
  Scene s;
  s.source = "test:parallel";
  Material single;
  single.doubleSided = false;
  s.materials.push_back(single);
  AddMesh(s, test::PlaneY(0.0, 3.0, 6));
  Mesh ceiling;
  test::AddQuad(ceiling, {-3, kH0, -3}, {3, kH0, -3}, {3, kH0, 3}, {-3, kH0, 3}, 6);  // faces -y
  ceiling.material = 0;
  AddMesh(s, std::move(ceiling));
  return s;
}

TEST(ClosedForm, ParallelPlane) {
  const Scene s = ParallelPlanes();
  const Camera cam = LookCamera({0.1, 3.0, 0.7}, {0.0, 0.0, 0.0}, kW, kH, 45.0);
  const double k = kH0 / 1.0;
  struct Case {
    const char* name;
    Weighting w;
    Falloff::Kind f;
    double biasDeg;
    double o;
  } cases[] = {
      {"uniform", Weighting::kUniform, Falloff::Kind::kNone, 0.0, 1.0 - k},
      {"cosine", Weighting::kCosine, Falloff::Kind::kNone, 0.0, 1.0 - k * k},
      // Derived: W = 1 - (t/R)^2 with t = h/cos(theta): int_k^1 (1 - k^2/c^2) dc = (1-k)^2.
      {"uniform+quadratic", Weighting::kUniform, Falloff::Kind::kQuadratic, 0.0, (1.0 - k) * (1.0 - k)},
      // 2 int_k^1 (1 - k^2/c^2) c dc = 1 - k^2 + 2 k^2 ln k.
      {"cosine+quadratic", Weighting::kCosine, Falloff::Kind::kQuadratic, 0.0, 1.0 - k * k + 2 * k * k * std::log(k)},
      // Bias 30 deg: only cos(theta) >= sin 30 = 0.5 counts: int_0.5^1 (1 - k^2/c^2) dc = 0.5 - k^2.
      {"uniform+quadratic+bias30", Weighting::kUniform, Falloff::Kind::kQuadratic, 30.0, 0.5 - k * k},
      // Linear falloff, uniform: int_k^1 (1 - k/c) dc = 1 - k + k ln k.
      {"uniform+linear", Weighting::kUniform, Falloff::Kind::kLinear, 0.0, 1.0 - k + k * std::log(k)},
  };
  for (const Case& c : cases) {
    const auto run = RunReference(s, cam, Settings(c.w, 1.0, c.f, c.biasDeg));
    ExpectMatches(Compare(run, [&](const PrimaryHit& h) { return OnFloorNearCentre(h, 1.0 - c.o); }), c.name);
  }
}

// --- Wall x = 0 (facing +x) on the floor x >= 0; compared pixels at 0.05 <= x <= 1.5, |z| <= 1.5;
// the meshes reach 3 units, beyond R = 1 from all of them.
TEST(ClosedForm, WallWithFiniteRadius) {
  Scene s;
  s.source = "test:wall";
  Mesh floor;
  test::AddQuad(floor, {0, 0, 3}, {3, 0, 3}, {3, 0, -3}, {0, 0, -3}, 6);
  AddMesh(s, std::move(floor));
  Mesh wall;
  test::AddQuad(wall, {0, 0, 3}, {0, 0, -3}, {0, 3, -3}, {0, 3, 3}, 6);
  AddMesh(s, std::move(wall));
  const Camera cam = LookCamera({2.2, 2.4, 0.3}, {0.7, 0.0, 0.0}, kW, kH, 60.0);
  const double r = 1.0;
  for (Weighting w : {Weighting::kCosine, Weighting::kUniform}) {
    const auto run = RunReference(s, cam, Settings(w, r));
    const auto c = Compare(run, [&](const PrimaryHit& h) -> std::optional<Truth> {
      const double x = h.position.x;
      if (h.instance != 0 || x < 0.05 || x > 1.5 || std::abs(h.position.z) > 1.5) return std::nullopt;
      const double k = std::min(x / r, 1.0);
      // Cosine: DESIGN.md §5. Uniform (derived): the directions reaching the wall plane within R form
      // a cap of half-angle acos k around -x; half of it lies above the floor: O = (1 - k)/2.
      const double o = w == Weighting::kCosine ? (std::acos(k) - k * std::sqrt(1 - k * k)) / kPi : 0.5 * (1 - k);
      return Truth{1.0 - o};
    });
    ExpectMatches(c, Name(w));
  }
}

// --- Crease with interior opening angle phi = 70 deg (non-dyadic), R infinite. Two planes crossing
// at the edge (the z axis), each extending L = 1e4 both ways; the parts beyond the edge lie behind
// the other face or below the tangent plane of every compared pixel (on face A, x > 0, inside the
// wedge), so they never occlude -- and they centre the scene on the edge, where the float frame is
// finest. Cells double in size away from the edge (0.125 at the edge), so the triangles under the
// compared pixels are small. Finite faces stand in for half-planes: from a pixel at distance x <= 1
// from the edge, the directions that would meet face B beyond the mesh hit its plane farther than
// D ~ L - 2, a fraction <= h_B/D of the hemisphere (uniform) and <= 2 h_B/D (cosine), h_B = x sin phi
// the distance to that plane: the tessellation allowance (~1e-4).
TEST(ClosedForm, CreaseInfiniteRadius) {
  const double phi = 70.0 * kPi / 180.0, L = 1e4;
  Scene s;
  s.source = "test:crease";
  const std::vector<double> breaks = test::DoublingBreaks(0.125, L);
  const glm::dvec3 dirB(std::cos(phi), std::sin(phi), 0.0);
  AddMesh(s, test::GradedPlane({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, breaks));  // y = 0, front +y
  AddMesh(s, test::GradedPlane({0, 0, 0}, dirB, {0, 0, 1}, breaks));
  // Inside the wedge, looking at the floor near the edge.
  const Camera cam = LookCamera({1.6, 0.9, 0.2}, {0.45, 0.0, 0.0}, kW, kH, 50.0);
  for (Weighting w : {Weighting::kUniform, Weighting::kCosine}) {
    const double o = w == Weighting::kCosine ? 0.5 * (1.0 + std::cos(phi)) : 1.0 - phi / kPi;
    const auto run = RunReference(s, cam, Settings(w, std::numeric_limits<double>::infinity()));
    const auto c = Compare(run, [&](const PrimaryHit& h) -> std::optional<Truth> {
      const double x = h.position.x;
      if (h.instance != 0 || x > 1.0 || std::abs(h.position.z) > 1.0) return std::nullopt;
      const double hb = x * std::sin(phi), d = L - 2.0;
      return Truth{1.0 - o, (w == Weighting::kCosine ? 2.0 : 1.0) * hb / d};
    });
    ExpectMatches(c, Name(w));
  }
}

// --- Sphere of radius r above the floor: O_cos = cos(theta) (r/d)^2, O_uni = 1 - sqrt(1 - (r/d)^2),
// with d, theta per pixel. The UV sphere (96 x 48) lies between its inscribed sphere, radius
// >= r cos(pi/96) cos(pi/48), and the true one; O grows with the occluder, so the truth lies in
// [O(r_in), O(r)]: compared against the midpoint with half the gap as the allowance.
TEST(ClosedForm, SphereAbovePlane) {
  const double r = 0.37;
  const glm::dvec3 c(0.13, 0.83, -0.21);
  Scene s;
  s.source = "test:sphere";
  AddMesh(s, test::PlaneY(0.0, 4.0, 4));
  AddMesh(s, test::Sphere(c, r, 96, 48));
  const double rIn = r * std::cos(kPi / 96) * std::cos(kPi / 48);
  const Camera cam = LookCamera({0.4, 3.2, 2.0}, {0.1, 0.0, -0.1}, kW, kH, 50.0);
  for (double radius : {std::numeric_limits<double>::infinity(), 3.1}) {  // 3.1 > d + r for compared pixels
    for (Weighting w : {Weighting::kCosine, Weighting::kUniform}) {
      const auto run = RunReference(s, cam, Settings(w, radius));
      const auto cmp = Compare(run, [&](const PrimaryHit& h) -> std::optional<Truth> {
        if (h.instance != 0) return std::nullopt;
        const glm::dvec3 v = c - h.position;
        const double d = glm::length(v);
        if (d + r > 3.0 || v.y < r * 1.05) return std::nullopt;  // wholly above the tangent plane, within R
        auto o = [&](double rr) {
          const double q = (rr / d) * (rr / d);
          return w == Weighting::kCosine ? (v.y / d) * q : 1.0 - std::sqrt(1.0 - q);
        };
        const double hi = o(r), lo = o(rIn);
        return Truth{1.0 - 0.5 * (hi + lo), 0.5 * (hi - lo)};
      });
      ExpectMatches(cmp, Name(w));
    }
  }
}

// --- Open plane, several orientations/offsets: no occluder in reach, so A == 1 exactly for every
// pixel under every definition (self-occlusion acne would make some pixel < 1).
TEST(ClosedForm, OpenPlaneIsExactlyOneEverywhere) {
  const glm::dmat4 tilt = glm::rotate(glm::dmat4(1.0), 0.6133, glm::normalize(glm::dvec3(0.3, 0.2, 0.9)));
  for (const glm::dmat4& xf :
       {glm::dmat4(1.0), tilt, glm::translate(glm::dmat4(1.0), glm::dvec3(1e5, -3e4, 7e4)) * tilt}) {
    Scene s;
    s.source = "test:open-plane";
    AddMesh(s, test::PlaneY(0.0, 50.0, 37), xf);  // many small non-axis-aligned triangles after the tilt
    const glm::dvec3 target(xf * glm::dvec4(0.3, 0, -0.2, 1)), eye(xf * glm::dvec4(1.1, 2.3, 3.4, 1));
    const Camera cam = LookCamera(eye, target, kW, kH, 70.0);
    for (Weighting w : {Weighting::kUniform, Weighting::kCosine}) {
      for (double radius : {std::numeric_limits<double>::infinity(), 2.7}) {
        const auto run = RunReference(s, cam, Settings(w, radius, Falloff::Kind::kQuadratic, 0.0, 64));
        int lit = 0;
        for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
          if (run.hits.hits[i].IsSky()) continue;
          ++lit;
          ASSERT_EQ(run.ref.image.accessibility.data[i], 1.0f) << "acne at pixel " << i;
          ASSERT_EQ(run.ref.image.stdError.data[i], 0.0f);
        }
        EXPECT_GT(lit, kW * kH / 2);
      }
    }
  }
}

}  // namespace
}  // namespace ao
