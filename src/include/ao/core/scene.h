// The in-memory scene: triangle meshes, instances that place them, materials with alpha masks,
// and the cameras a model file carries. Loaders (glTF, OBJ, built-ins) produce it; the reference
// module turns it into an Embree scene. World units are whatever the model uses.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ao/core/camera.h"

namespace ao {

enum class AlphaMode { kOpaque, kMask, kBlend };

// Alpha channel of a texture, for cut-out masks. Row 0 is the top of the image (v = 0 in glTF's
// convention; OBJ loaders flip v to match).
struct AlphaTexture {
  std::string name;  // file or "<file>#image N", for messages
  int width = 0;
  int height = 0;
  std::vector<float> alpha;  // width*height values in [0,1]
  bool wrapRepeat = true;    // repeat (glTF default) or clamp to edge

  // Nearest-texel lookup at texture coordinate (u, v); deterministic.
  float Sample(float u, float v) const;
};

struct Material {
  std::string name;
  bool doubleSided = true;  // glTF default is false; OBJ has no notion and uses true
  AlphaMode alphaMode = AlphaMode::kOpaque;
  float alphaCutoff = 0.5f;  // glTF default; a texel with alpha < cutoff is a hole
  float baseAlpha = 1.0f;    // base-colour factor alpha, multiplies the texture
  int alphaTexture = -1;     // index into Scene::textures, or -1
  int texCoordSet = 0;       // which UV set the alpha texture uses (0 or 1)

  // True when primary and AO rays must run an alpha test on this material.
  bool IsMasked() const { return alphaMode == AlphaMode::kMask; }
};

// One triangle mesh with one material. Indices are validated by the loader (< positions.size()).
struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;  // object space, all finite
  std::vector<glm::vec3> normals;    // per vertex, empty or positions.size()
  std::vector<glm::vec2> uvs;        // per vertex, empty or positions.size(); set `texCoordSet`
  std::vector<glm::uvec3> triangles;
  int material = -1;  // index into Scene::materials, or -1 (opaque, double-sided)
};

// A placement of a mesh in the world. Several instances may share one mesh.
struct Instance {
  int mesh = 0;
  glm::dmat4 objectToWorld{1.0};
  std::string node;  // node name or path, for messages
};

struct Bounds {
  glm::dvec3 lo{1e300};
  glm::dvec3 hi{-1e300};
  bool Empty() const { return lo.x > hi.x; }
  void Extend(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  glm::dvec3 Centre() const { return 0.5 * (lo + hi); }
  double Diagonal() const { return Empty() ? 0.0 : glm::length(hi - lo); }
};

// A camera stored in a model file (glTF cameras); the image size comes from the run.
struct ModelCamera {
  std::string name;
  Projection projection = Projection::kPerspective;
  glm::dmat4 cameraToWorld{1.0};
  double yfovRad = 1.0;
  double orthoHeight = 2.0;
  std::optional<double> aspect;  // the model's aspect ratio, if it states one
};

struct Scene {
  std::string source;  // file path or "builtin:..." for messages
  std::vector<Mesh> meshes;
  std::vector<Instance> instances;
  std::vector<Material> materials;
  std::vector<AlphaTexture> textures;
  std::vector<ModelCamera> cameras;

  // World-space bounds over all instances.
  Bounds WorldBounds() const;
  // Triangles after instancing.
  std::size_t TriangleCount() const;
  // True if any instanced mesh uses a masked material.
  bool HasAlphaMasks() const;
  // True if any instanced mesh uses a single-sided material.
  bool HasSingleSided() const;
};

}  // namespace ao
