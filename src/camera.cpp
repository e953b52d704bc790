// Camera conventions (see camera.h): right-handed view space looking down -z, pixel (0,0) top-left.
#include "ao/core/camera.h"

#include <fmt/format.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "ao/core/error.h"

namespace ao {

Camera Camera::LookAt(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up) {
  const glm::dvec3 forward = target - eye;
  const double len = glm::length(forward);
  if (!(len > 0.0) || !std::isfinite(len)) throw Error("camera: eye and target coincide or are not finite");
  const glm::dvec3 f = forward / len;
  const glm::dvec3 side = glm::cross(f, up);
  const double sideLen = glm::length(side);
  // Relative test: up within ~1e-6 rad of the view axis leaves the frame undefined.
  if (!(sideLen > 1e-6 * glm::length(up))) throw Error("camera: up vector is parallel to the view direction");
  Camera cam;
  const glm::dvec3 right = side / sideLen;
  const glm::dvec3 trueUp = glm::cross(right, f);
  cam.cameraToWorld =
      glm::dmat4(glm::dvec4(right, 0.0), glm::dvec4(trueUp, 0.0), glm::dvec4(-f, 0.0), glm::dvec4(eye, 1.0));
  return cam;
}

glm::dmat4 Camera::WorldToCamera() const { return glm::inverse(cameraToWorld); }

glm::dmat4 Camera::ProjectionMatrix(double nearClip, double farClip) const {
  if (projection == Projection::kPerspective) return glm::perspective(yfovRad, Aspect(), nearClip, farClip);
  const double h = 0.5 * orthoHeight;
  const double w = h * Aspect();
  return glm::ortho(-w, w, -h, h, nearClip, farClip);
}

glm::dvec2 Camera::PixelToNdc(double px, double py) const {
  return {2.0 * px / double(width) - 1.0, 1.0 - 2.0 * py / double(height)};
}

glm::dvec3 Camera::ViewPosition(double px, double py, double depth) const {
  const glm::dvec2 ndc = PixelToNdc(px, py);
  if (projection == Projection::kPerspective) {
    const double t = std::tan(0.5 * yfovRad);
    return {ndc.x * t * Aspect() * depth, ndc.y * t * depth, -depth};
  }
  const double h = 0.5 * orthoHeight;
  return {ndc.x * h * Aspect(), ndc.y * h, -depth};
}

glm::dvec2 Camera::ViewToPixel(const glm::dvec3& v) const {
  glm::dvec2 ndc;
  if (projection == Projection::kPerspective) {
    const double t = std::tan(0.5 * yfovRad);
    const double depth = -v.z;
    ndc = {v.x / (t * Aspect() * depth), v.y / (t * depth)};
  } else {
    const double h = 0.5 * orthoHeight;
    ndc = {v.x / (h * Aspect()), v.y / h};
  }
  return {0.5 * (ndc.x + 1.0) * double(width), 0.5 * (1.0 - ndc.y) * double(height)};
}

Camera Camera::WithGuardBand(int guardPx) const {
  AO_CHECK(guardPx >= 0);
  Camera c = *this;
  if (guardPx == 0) return c;  // exactly this camera (2 atan(tan(a/2)) need not round back to a)
  c.width = width + 2 * guardPx;
  c.height = height + 2 * guardPx;
  const double grow = double(c.height) / double(height);  // the image plane's extent grows with the pixels
  if (projection == Projection::kPerspective)
    c.yfovRad = 2.0 * std::atan(std::tan(0.5 * yfovRad) * grow);
  else
    c.orthoHeight = orthoHeight * grow;
  return c;
}

double Camera::PixelsPerUnit(double depth) const {
  if (projection == Projection::kPerspective) return double(height) / (2.0 * std::tan(0.5 * yfovRad) * depth);
  return double(height) / orthoHeight;
}

Ray Camera::PrimaryRay(double px, double py) const {
  Ray ray;
  if (projection == Projection::kPerspective) {
    const glm::dvec3 dirView = glm::normalize(ViewPosition(px, py, 1.0));
    ray.origin = Eye();
    ray.direction = glm::normalize(glm::dvec3(cameraToWorld * glm::dvec4(dirView, 0.0)));
  } else {
    const glm::dvec3 onPlane = ViewPosition(px, py, 0.0);
    ray.origin = glm::dvec3(cameraToWorld * glm::dvec4(onPlane, 1.0));
    ray.direction = glm::normalize(glm::dvec3(cameraToWorld * glm::dvec4(0.0, 0.0, -1.0, 0.0)));
  }
  return ray;
}

void Camera::Validate(const char* what) const {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(cameraToWorld[c][r])) throw Error(fmt::format("{}: camera matrix is not finite", what));
  const glm::dmat3 rot(cameraToWorld);
  const double det = glm::determinant(rot);
  if (!(std::abs(det) > 1e-12)) throw Error(fmt::format("{}: camera matrix is singular", what));
  if (width < 1 || height < 1 || width > 65536 || height > 65536)
    throw Error(fmt::format("{}: image size {}x{} is outside 1..65536", what, width, height));
  if (projection == Projection::kPerspective && !(yfovRad > 0.0 && yfovRad < 3.14159))
    throw Error(fmt::format("{}: vertical field of view {} rad is outside (0, pi)", what, yfovRad));
  if (projection == Projection::kOrthographic && !(orthoHeight > 0.0 && std::isfinite(orthoHeight)))
    throw Error(fmt::format("{}: orthographic height {} must be positive and finite", what, orthoHeight));
}

}  // namespace ao
