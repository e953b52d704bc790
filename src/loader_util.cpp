// Helpers shared by the model loaders: the warning line and the repair of bad vertex normals.
#include "loader_util.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace ao::loader_detail {

void Warn(const std::string& message) { std::fprintf(stderr, "aoval: warning: %s\n", message.c_str()); }

std::size_t RepairNormals(Mesh* mesh, const std::string& file, const std::string& where) {
  std::size_t bad = 0;
  std::vector<std::uint8_t> isBad(mesh->normals.size(), 0);
  for (std::size_t i = 0; i < mesh->normals.size(); ++i) {
    const glm::vec3 nn = mesh->normals[i];
    const float len = glm::length(nn);
    if (std::isfinite(len) && len > 1e-20f) {
      mesh->normals[i] = nn / len;
    } else {
      isBad[i] = 1;
      ++bad;
    }
  }
  if (bad == 0) return 0;
  std::vector<glm::dvec3> sum(mesh->normals.size(), glm::dvec3(0.0));
  for (const glm::uvec3& t : mesh->triangles) {
    const glm::dvec3 a(mesh->positions[t.x]), b(mesh->positions[t.y]), c(mesh->positions[t.z]);
    const glm::dvec3 fn = glm::cross(b - a, c - a);  // length = 2 * area
    for (int k = 0; k < 3; ++k)
      if (isBad[t[k]]) sum[t[k]] += fn;
  }
  for (std::size_t i = 0; i < mesh->normals.size(); ++i) {
    if (!isBad[i]) continue;
    const double len = glm::length(sum[i]);
    mesh->normals[i] = len > 0.0 ? glm::vec3(sum[i] / len) : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  Warn(fmt::format("{}: {}: {} zero-length or non-finite normal(s) replaced by face normals", file, where, bad));
  return bad;
}

}  // namespace ao::loader_detail
