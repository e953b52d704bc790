// Camera conventions, stated once: view space is right-handed with the camera looking down -z and
// +y up; depth is the positive distance along the view axis (-z_view). Pixel (0,0) is the
// top-left, pixel centres at +0.5; x grows right, y grows down.
#pragma once

#include <glm/glm.hpp>

namespace ao {

enum class Projection { kPerspective, kOrthographic };

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit length
};

// A pinhole or orthographic camera with its image size. Plain value type, thread-safe to read.
struct Camera {
  Projection projection = Projection::kPerspective;
  glm::dmat4 cameraToWorld{1.0};        // rigid transform (rotation + translation), no scale
  double yfovRad = 1.0471975511965976;  // perspective: full vertical field of view, (0, pi); default 60 deg
  double orthoHeight = 2.0;             // orthographic: full vertical extent, world units, > 0
  int width = 640;                      // pixels, >= 1
  int height = 480;                     // pixels, >= 1

  // Builds a camera at `eye` looking at `target`; `up` need not be orthogonal to the view axis.
  // Throws ao::Error when eye == target or up is parallel to the view axis (degenerate camera).
  static Camera LookAt(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up);

  double Aspect() const { return double(width) / double(height); }
  glm::dmat4 WorldToCamera() const;
  glm::dvec3 Eye() const { return glm::dvec3(cameraToWorld[3]); }

  // Camera-to-clip projection (OpenGL style, NDC in [-1,1]^3) with the given clip distances.
  glm::dmat4 ProjectionMatrix(double nearClip, double farClip) const;

  // (px, py) in continuous pixel coordinates (centre of pixel (x,y) is (x+0.5, y+0.5)) to NDC
  // x right, y up in [-1, 1].
  glm::dvec2 PixelToNdc(double px, double py) const;

  // View-space point seen at (px, py) at linear depth `depth` (> 0).
  glm::dvec3 ViewPosition(double px, double py, double depth) const;

  // Continuous pixel coordinates of a view-space point (its depth must be > 0 for perspective).
  glm::dvec2 ViewToPixel(const glm::dvec3& view) const;

  // Pixels covered by one world unit at linear depth `depth` (> 0), vertically.
  double PixelsPerUnit(double depth) const;

  // Primary ray through (px, py) in world space. For orthographic cameras the origin lies on the
  // image plane through the eye.
  Ray PrimaryRay(double px, double py) const;

  // The same camera with `guardPx` more pixels on each side (a widened frustum, same pixel size
  // and centre): pixel (x, y) of this camera is pixel (x + guardPx, y + guardPx) of the result.
  // guardPx >= 0.
  Camera WithGuardBand(int guardPx) const;

  // Throws ao::Error naming `what` when the camera is degenerate (non-finite matrix, fov outside
  // (0, pi), non-positive ortho height, image size outside [1, 65536]).
  void Validate(const char* what) const;
};

}  // namespace ao
