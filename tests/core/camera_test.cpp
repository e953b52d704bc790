// Camera conventions: pixel centres, view-space round trips, projection of the radius.
#include "ao/core/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ao/core/error.h"

namespace ao {
namespace {

TEST(Camera, LookAtFramesTheViewAxis) {
  Camera c = Camera::LookAt({1, 2, 3}, {1, 2, -7}, {0, 1, 0});
  const glm::dvec3 view = glm::dvec3(c.WorldToCamera() * glm::dvec4(1, 2, -7, 1));
  EXPECT_NEAR(view.x, 0.0, 1e-12);
  EXPECT_NEAR(view.y, 0.0, 1e-12);
  EXPECT_NEAR(view.z, -10.0, 1e-12);  // looking down -z, target 10 units ahead
}

TEST(Camera, DegenerateLookAtIsAnError) {
  EXPECT_THROW(Camera::LookAt({0, 0, 0}, {0, 0, 0}, {0, 1, 0}), Error);
  EXPECT_THROW(Camera::LookAt({0, 0, 0}, {0, 5, 0}, {0, 1, 0}), Error);
}

TEST(Camera, CentrePixelLooksAlongTheAxis) {
  Camera c = Camera::LookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  c.width = 4, c.height = 2;
  const Ray r = c.PrimaryRay(2.0, 1.0);  // image centre (between pixel centres)
  EXPECT_NEAR(r.direction.z, -1.0, 1e-12);
  // Pixel (0,0) is top-left: its ray points left and up.
  const Ray tl = c.PrimaryRay(0.5, 0.5);
  EXPECT_LT(tl.direction.x, 0.0);
  EXPECT_GT(tl.direction.y, 0.0);
}

TEST(Camera, ViewPositionRoundTripsBothProjections) {
  for (Projection p : {Projection::kPerspective, Projection::kOrthographic}) {
    Camera c = Camera::LookAt({0.3, 1.7, 2.9}, {0, 0, 0}, {0, 1, 0});
    c.projection = p;
    c.width = 37, c.height = 23;
    c.yfovRad = 0.83;
    c.orthoHeight = 3.1;
    const glm::dvec3 v = c.ViewPosition(11.5, 7.5, 4.25);
    EXPECT_NEAR(v.z, -4.25, 1e-12);
    const glm::dvec2 px = c.ViewToPixel(v);
    EXPECT_NEAR(px.x, 11.5, 1e-9);
    EXPECT_NEAR(px.y, 7.5, 1e-9);
    // The primary ray through the pixel passes through the view-space point.
    const Ray r = c.PrimaryRay(11.5, 7.5);
    const glm::dvec3 w = glm::dvec3(c.cameraToWorld * glm::dvec4(v, 1.0));
    const glm::dvec3 d = w - r.origin;
    EXPECT_NEAR(glm::length(glm::cross(d, r.direction)), 0.0, 1e-9);
  }
}

TEST(Camera, PixelsPerUnitMatchesProjection) {
  Camera c = Camera::LookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  c.width = 200, c.height = 100;
  c.yfovRad = 1.1;
  const double depth = 3.7;
  const glm::dvec2 a = c.ViewToPixel({0.0, 0.0, -depth});
  const glm::dvec2 b = c.ViewToPixel({0.0, 1.0, -depth});
  EXPECT_NEAR(a.y - b.y, c.PixelsPerUnit(depth), 1e-9);
}

TEST(Camera, ValidateRefusesDegenerateSettings) {
  Camera c;
  c.yfovRad = 0.0;
  EXPECT_THROW(c.Validate("test"), Error);
  c.yfovRad = 1.0;
  c.width = 0;
  EXPECT_THROW(c.Validate("test"), Error);
  c.width = 10;
  c.cameraToWorld[3][0] = std::nan("");
  EXPECT_THROW(c.Validate("test"), Error);
}

}  // namespace
}  // namespace ao

namespace ao {
namespace {

TEST(Camera, GuardBandKeepsEveryPixelsRay) {
  // Pixel (x, y) of the camera is pixel (x + g, y + g) of the widened one, for both projections;
  // 1e-12: double rounding of tan/atan.
  for (Projection p : {Projection::kPerspective, Projection::kOrthographic}) {
    Camera c = Camera::LookAt({0.3, 1.7, 4.1}, {-0.2, 0.4, 0.0}, {0.0, 1.0, 0.0});
    c.projection = p;
    c.width = 37;
    c.height = 23;
    c.yfovRad = 0.93;
    c.orthoHeight = 3.3;
    const Camera w = c.WithGuardBand(9);
    EXPECT_EQ(w.width, 55);
    EXPECT_EQ(w.height, 41);
    for (int y : {0, 11, 22})
      for (int x : {0, 18, 36}) {
        const Ray a = c.PrimaryRay(x + 0.5, y + 0.5), b = w.PrimaryRay(x + 9.5, y + 9.5);
        EXPECT_NEAR(glm::length(a.direction - b.direction), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(a.origin - b.origin), 0.0, 1e-12);
      }
    EXPECT_EQ(c.WithGuardBand(0).yfovRad, c.yfovRad);
  }
}

}  // namespace
}  // namespace ao
