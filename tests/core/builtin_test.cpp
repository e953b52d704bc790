// Built-in scenes: listing, parameters, transforms and refusal of bad specs.
#include "ao/core/builtin.h"

#include <gtest/gtest.h>

#include "ao/core/error.h"

namespace ao {
namespace {

TEST(Builtin, EveryListedSceneBuildsWithTriangles) {
  ASSERT_GE(Builtins().size(), 8u);
  for (const BuiltinInfo& info : Builtins()) {
    SCOPED_TRACE(info.name);
    const BuiltinScene s = MakeBuiltin(info.name, {});
    EXPECT_GT(s.scene.TriangleCount(), 0u);
    EXPECT_GT(s.radiusWorld, 0.0);
    EXPECT_NO_THROW(s.camera.Validate(info.name.c_str()));
    for (const Mesh& m : s.scene.meshes)
      for (const glm::uvec3& t : m.triangles)
        for (int k = 0; k < 3; ++k) EXPECT_LT(t[k], m.positions.size());
  }
}

TEST(Builtin, SpecParsingAndErrors) {
  const BuiltinScene s = MakeBuiltinFromSpec("builtin:crease?angle_deg=60&size=7");
  EXPECT_DOUBLE_EQ(s.params.at("angle_deg"), 60.0);
  EXPECT_DOUBLE_EQ(s.params.at("size"), 7.0);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:nosuch"), Error);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:crease?angle=60"), Error);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:crease?angle_deg=abc"), Error);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:crease?angle_deg=200"), Error);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:crease?angle_deg"), Error);
  EXPECT_THROW(MakeBuiltinFromSpec("builtin:plane?scale=0"), Error);
}

TEST(Builtin, ScaleAndOffsetMoveGeometryCameraAndRadiusTogether) {
  const BuiltinScene a = MakeBuiltin("wall", {});
  const BuiltinScene b = MakeBuiltin("wall", {{"scale", 1e-3}, {"tx", 1e5}});
  EXPECT_DOUBLE_EQ(b.radiusWorld, a.radiusWorld * 1e-3);
  const glm::dvec3 ea = a.camera.Eye(), eb = b.camera.Eye();
  EXPECT_NEAR(eb.x, ea.x * 1e-3 + 1e5, 1e-9);
  const glm::vec3 pa = a.scene.meshes[0].positions[1], pb = b.scene.meshes[0].positions[1];
  EXPECT_NEAR(pb.x, float(double(pa.x) * 1e-3 + 1e5), 0.01f);  // float at 1e5 has ulp 0.0078
}

TEST(Builtin, CreaseFaceMakesItsInteriorAngle) {
  const BuiltinScene s = MakeBuiltin("crease", {{"angle_deg", 71.0}});
  const Mesh& face = s.scene.meshes[1];
  // Find the vertex farthest from the edge: its direction from the z axis makes the angle.
  glm::dvec2 far{0.0};
  for (const glm::vec3& p : face.positions)
    if (glm::length(glm::dvec2(p.x, p.y)) > glm::length(far)) far = {p.x, p.y};
  EXPECT_NEAR(std::atan2(far.y, far.x) * 180.0 / 3.14159265358979323846, 71.0, 1e-4);
}

}  // namespace
}  // namespace ao
