// Scene queries and alpha-texture lookup.
#include "ao/core/scene.h"

#include <algorithm>
#include <cmath>

namespace ao {

float AlphaTexture::Sample(float u, float v) const {
  if (width <= 0 || height <= 0) return 1.0f;
  auto wrap = [this](float c, int n) {
    float t = c * float(n);
    if (!std::isfinite(t)) t = 0.0f;
    int i = int(std::floor(t));
    if (wrapRepeat) {
      i %= n;
      if (i < 0) i += n;
    } else {
      i = std::clamp(i, 0, n - 1);
    }
    return i;
  };
  const int x = wrap(u, width);
  const int y = wrap(v, height);
  return alpha[std::size_t(y) * std::size_t(width) + std::size_t(x)];
}

Bounds Scene::WorldBounds() const {
  Bounds b;
  for (const Instance& inst : instances) {
    for (const glm::vec3& p : meshes[std::size_t(inst.mesh)].positions)
      b.Extend(glm::dvec3(inst.objectToWorld * glm::dvec4(glm::dvec3(p), 1.0)));
  }
  return b;
}

std::size_t Scene::TriangleCount() const {
  std::size_t n = 0;
  for (const Instance& inst : instances) n += meshes[std::size_t(inst.mesh)].triangles.size();
  return n;
}

namespace {
template <class Pred>
bool AnyInstanced(const Scene& s, Pred pred) {
  return std::any_of(s.instances.begin(), s.instances.end(), [&](const Instance& inst) {
    const int m = s.meshes[std::size_t(inst.mesh)].material;
    return m >= 0 && pred(s.materials[std::size_t(m)]);
  });
}
}  // namespace

bool Scene::HasAlphaMasks() const {
  return AnyInstanced(*this, [](const Material& m) { return m.IsMasked(); });
}
bool Scene::HasSingleSided() const {
  return AnyInstanced(*this, [](const Material& m) { return !m.doubleSided; });
}

}  // namespace ao
