// Helpers shared by the model loaders (obj_loader.cpp, gltf_loader.cpp); internal to ao_core, not
// a public header.
#pragma once

#include <cstddef>
#include <string>

#include "ao/core/scene.h"

namespace ao::loader_detail {

// Prints "aoval: warning: <message>" on stderr. Loaders warn about input they accept but change.
void Warn(const std::string& message);

// Normalises mesh->normals in place; a zero-length or non-finite one is replaced by the
// area-weighted normal of the vertex's triangles (+z for a vertex on no non-degenerate triangle),
// so shading normals are always unit length. Warns once, naming `file` and `where` (the mesh or
// primitive), when any were replaced. Returns how many were replaced. Requires triangle indices
// in range of mesh->positions and normals empty or of the same size.
std::size_t RepairNormals(Mesh* mesh, const std::string& file, const std::string& where);

}  // namespace ao::loader_detail
