// Scenes for the SAO tests: a floor, a wall and a floating quad (depth edges, sky, the image
// border), and the same with sky holes of every kind RunHbao's geometry rule knows.
#pragma once

#include <cmath>
#include <limits>
#include <optional>

#include "ao/core/camera.h"
#include "ao/core/gbuffer.h"
#include "hbao_scenes.h"

namespace ao::test {

// The floor y = -1 (ending at z = -3), the wall z = -3 (ending at y = 1.3 and x = 2.1, sky beyond)
// and a tilted quad floating in front of the wall: non-dyadic sizes (DESIGN.md §5).
inline GBuffer SaoScene(int w, int h, bool ortho) {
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

// SaoScene plus sky holes: id -1, depth 0, +Inf and NaN.
inline GBuffer SaoHoledScene(int w, int h, bool ortho) {
  GBuffer g = SaoScene(w, h, ortho);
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

}  // namespace ao::test
