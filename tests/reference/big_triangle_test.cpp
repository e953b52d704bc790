// Big triangles (issue: "Ground truth that holds on real scenes", part 1): a crease and a box on a
// floor, each built (a) from a few huge triangles and (b) from the same surfaces tessellated into
// small ones near the view, at face sizes 1e1 ... 1e6 around a view of fixed size. Ray origins on a
// huge triangle must be offset as little as on a small one, and no ray may re-hit its own triangle:
// (a) and (b) agree per pixel, and the crease meets its closed form (DESIGN.md §5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ao/core/constants.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

// Interior opening angle: acute, so that a ray origin lifted too far off a face near the edge ends
// up behind the other face (an obtuse crease hides such offsets: every lift stays inside it), and
// non-dyadic, so that stratified estimates cannot be exact by accident.
using test::kCreaseAngle;

// The view's half-width: 1 unit, or L/1000 for small faces so that the unlimited-radius closed form
// (infinite faces) holds to ~1e-3 (the faces' finite extent removes a solid angle ~ w/L).
double ViewHalf(double size) { return std::min(1.0, size / 1000.0); }

// Crease along the z axis: floor y = 0 for x in [0, L], wall from the edge at kCreaseAngle from the
// floor, both over z in [-L, L]. huge: one quad (2 triangles) per face; else cells that double in
// size away from the view (first cell w/16).
Scene Crease(double size, bool huge) {
  Scene s;
  s.source = huge ? "test:crease-huge" : "test:crease-tessellated";
  const glm::dvec3 wallDir(std::cos(kCreaseAngle), std::sin(kCreaseAngle), 0.0);
  const double w = ViewHalf(size);
  auto face = [&](glm::dvec3 across) {
    Mesh m;
    if (huge) {
      test::AddQuad(m, {0, 0, size}, size * across + glm::dvec3(0, 0, size), size * across - glm::dvec3(0, 0, size),
                    {0, 0, -size}, 1);
      return m;
    }
    // Graded grid over [0, L] across the edge x [-L, L] along it.
    const std::vector<double> along = test::DoublingBreaks(w / 16.0, size);
    std::vector<double> acrossBreaks{0.0};
    for (double b = w / 16.0; b < size; b *= 2.0) acrossBreaks.push_back(b);
    acrossBreaks.push_back(size);
    const auto na = unsigned(acrossBreaks.size()), nz = unsigned(along.size());
    for (double z : along)
      for (double a : acrossBreaks) m.positions.emplace_back(a * across + glm::dvec3(0, 0, -z));
    for (unsigned j = 0; j + 1 < nz; ++j)
      for (unsigned i = 0; i + 1 < na; ++i) {
        const unsigned p = j * na + i, q = p + 1, r = p + na + 1, t = p + na;
        m.triangles.emplace_back(p, q, r);
        m.triangles.emplace_back(p, r, t);
      }
    return m;
  };
  test::AddMesh(s, face({1, 0, 0}));
  test::AddMesh(s, face(wallDir));
  return s;
}

// A box of side 0.74 w standing on a floor y = 0 of half-size L: huge = 2 floor triangles and 12
// box triangles; else a graded floor and 4 x 4 cells per box face.
Scene BoxOnFloor(double size, bool huge) {
  Scene s;
  s.source = huge ? "test:box-huge" : "test:box-tessellated";
  const double w = ViewHalf(size), b = 0.37 * w;
  if (huge) {
    test::AddMesh(s, test::PlaneY(0.0, size, 1));
  } else {
    test::AddMesh(s, test::GradedPlane({0, 0, 0}, {1, 0, 0}, {0, 0, -1}, test::DoublingBreaks(w / 16.0, size)));
  }
  Mesh box;
  const int n = huge ? 1 : 4;
  const double h = 2.0 * b;
  test::AddQuad(box, {-b, 0, b}, {b, 0, b}, {b, h, b}, {-b, h, b}, n);      // +z
  test::AddQuad(box, {b, 0, -b}, {-b, 0, -b}, {-b, h, -b}, {b, h, -b}, n);  // -z
  test::AddQuad(box, {b, 0, b}, {b, 0, -b}, {b, h, -b}, {b, h, b}, n);      // +x
  test::AddQuad(box, {-b, 0, -b}, {-b, 0, b}, {-b, h, b}, {-b, h, -b}, n);  // -x
  test::AddQuad(box, {-b, h, b}, {b, h, b}, {b, h, -b}, {-b, h, -b}, n);    // top
  test::AddMesh(s, std::move(box));
  return s;
}

struct Pair {
  test::RefRun huge, fine;
};

Pair RunBoth(const Scene& huge, const Scene& fine, const Camera& cam, const ReferenceSettings& rs) {
  return {test::RunReference(huge, cam, rs), test::RunReference(fine, cam, rs)};
}

// Fraction of pixels where (a) and (b) agree within 4 sigma + 1e-3 (sigma of the difference of two
// independent estimates, sqrt(se_a^2 + se_b^2); 1e-3 covers the float-rounding differences of the
// two primary hits); both must see the same surfaces (sky in one and not the other disagrees).
double Agreement(const Pair& p, int* worstIndex = nullptr) {
  int agree = 0, total = 0;
  double worst = -1.0;
  for (std::size_t i = 0; i < p.huge.hits.hits.size(); ++i) {
    const bool skyA = p.huge.hits.hits[i].IsSky(), skyB = p.fine.hits.hits[i].IsSky();
    if (skyA && skyB) continue;
    ++total;
    if (skyA != skyB) continue;
    const double d = std::abs(double(p.huge.ref.image.accessibility.data[i]) - p.fine.ref.image.accessibility.data[i]);
    const double sa = p.huge.ref.image.stdError.data[i], sb = p.fine.ref.image.stdError.data[i];
    const double tol = 4.0 * std::sqrt(sa * sa + sb * sb) + 1e-3;
    agree += d <= tol;
    if (d > tol && std::getenv("AO_TEST_VERBOSE") != nullptr) {
      const PrimaryHit& h = p.huge.hits.hits[i];
      std::printf("pixel %zu: A huge %.4f fine %.4f (se %.4f %.4f) at (%.4g, %.4g, %.4g) instance %d/%d\n", i,
                  double(p.huge.ref.image.accessibility.data[i]), double(p.fine.ref.image.accessibility.data[i]), sa,
                  sb, h.position.x, h.position.y, h.position.z, h.instance, p.fine.hits.hits[i].instance);
    }
    if (d - tol > worst && worstIndex != nullptr) worst = d - tol, *worstIndex = int(i);
  }
  return total > 0 ? double(agree) / total : 0.0;
}

class BigTriangles : public ::testing::TestWithParam<double> {};

TEST_P(BigTriangles, CreaseAgreesWithTessellationAndClosedForm) {
  const double size = GetParam(), w = ViewHalf(size);
  // Looking into the crease along its bisector, from above and in front; the view spans ~2w.
  const double bis = 0.5 * kCreaseAngle;
  const glm::dvec3 target(0.35 * w, 0.2 * w, 0.0);
  const glm::dvec3 eye = target + 2.2 * w * glm::dvec3(std::cos(bis), std::sin(bis), 0.45);
  const Camera cam = test::LookCamera(eye, target, 48, 36, 60.0);
  ReferenceSettings rs;
  rs.definition.weighting = Weighting::kCosine;  // R = inf, no falloff, no bias
  rs.spp = 512;
  rs.seed = 91;
  const Pair p = RunBoth(Crease(size, true), Crease(size, false), cam, rs);
  int worst = -1;
  const double agreement = Agreement(p, &worst);
  EXPECT_GE(agreement, 0.995) << "size " << size << ", worst pixel " << worst;

  // Closed form O_cos = (1 + cos phi)/2 on both faces, except where the pixel's footprint
  // (distance x pixel angle, x3 for the grazing wall) reaches the edge. The tolerance: 5 sigma of
  // the pooled standard error (every pixel estimates the same integral: the directions that meet
  // the other face form the same half-space wherever the point lies) + 1e-3 for the faces' finite
  // extent (ViewHalf).
  const double truth = 1.0 - 0.5 * (1.0 + std::cos(kCreaseAngle));
  const double pixelAngle = 2.0 * std::tan(0.5 * cam.yfovRad) / cam.height;
  for (const test::RefRun* run : {&p.huge, &p.fine}) {
    double se2 = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < run->hits.hits.size(); ++i)
      if (!run->hits.hits[i].IsSky())
        se2 += double(run->ref.image.stdError.data[i]) * run->ref.image.stdError.data[i], ++n;
    ASSERT_GT(n, 1000);
    const double pooled = std::sqrt(se2 / n);
    int checked = 0, failed = 0;
    for (std::size_t i = 0; i < run->hits.hits.size(); ++i) {
      const PrimaryHit& h = run->hits.hits[i];
      if (h.IsSky()) continue;
      const double edgeDistance = std::hypot(h.position.x, h.position.y);
      if (edgeDistance < 3.0 * glm::length(h.position - eye) * pixelAngle) continue;
      ++checked;
      const double e = run->ref.image.accessibility.data[i] - truth;
      if (std::abs(e) > 5.0 * pooled + 1e-3) {
        if (++failed <= 5)
          std::printf("size %g %s pixel %zu: A %.4f truth %.4f (edge distance %.3g)\n", size,
                      run->hits.hits.size() ? "" : "", i, double(run->ref.image.accessibility.data[i]), truth,
                      edgeDistance);
      }
    }
    EXPECT_GT(checked, 900);
    EXPECT_EQ(failed, 0) << "size " << size << (run == &p.huge ? " huge" : " tessellated") << ", pooled se " << pooled;
  }
}

TEST_P(BigTriangles, BoxOnFloorAgreesWithTessellation) {
  const double size = GetParam(), w = ViewHalf(size);
  const glm::dvec3 target(0.0, 0.2 * w, 0.0);
  const glm::dvec3 eye = target + w * glm::dvec3(1.3, 1.6, 1.9);
  const Camera cam = test::LookCamera(eye, target, 48, 36, 60.0);
  ReferenceSettings rs;  // uniform weighting, radius 0.6 w with the quadratic falloff: the hbao kind
  rs.definition = PresetHbao(0.61 * w, 0.0);
  rs.spp = 512;
  rs.seed = 17;
  const Pair p = RunBoth(BoxOnFloor(size, true), BoxOnFloor(size, false), cam, rs);
  int worst = -1;
  EXPECT_GE(Agreement(p, &worst), 0.995) << "size " << size << ", worst pixel " << worst;
  // The contact shadow is there: the floor next to the box is darker than the open floor.
  double minA = 1.0;
  for (float a : p.huge.ref.image.accessibility.data) minA = std::min(minA, double(a));
  EXPECT_LT(minA, 0.8);
}

INSTANTIATE_TEST_SUITE_P(Sizes, BigTriangles, ::testing::Values(1e1, 1e2, 1e3, 1e4, 1e5, 1e6),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return "L1e" + std::to_string(int(std::lround(std::log10(p.param))));
                         });

}  // namespace
}  // namespace ao
