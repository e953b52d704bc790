// Model loaders: glTF 2.0 (.gltf, .glb) through tinygltf and OBJ/MTL through tinyobjloader.
// Everything that cannot be handled is refused with an ao::Error naming the file and element.
#pragma once

#include <string>

#include "ao/core/scene.h"

namespace ao {

// glTF 2.0: TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitives, indexed (u8/u16/u32) or not;
// the default scene's node hierarchy (matrix or TRS); meshes used by several nodes become one
// Mesh with several Instances; perspective and orthographic cameras; materials' doubleSided,
// alphaMode, alphaCutoff, base-colour factor alpha and base-colour texture alpha (with its
// TEXCOORD set). Refused: Draco or other required extensions, primitives without triangles,
// out-of-range indices, non-finite positions, recursive nodes, missing buffers or images.
// Primitives of other modes (points, lines) are skipped with a warning on stderr.
Scene LoadGltf(const std::string& path);

// OBJ with its MTL: one Mesh per (shape, material) pair, one identity Instance each; `map_d`
// becomes an alpha mask (alphaMode kMask, cutoff 0.5), loaded relative to the MTL.
Scene LoadObj(const std::string& path);

// Dispatches on the extension (.gltf, .glb, .obj; case-insensitive). Throws ao::Error otherwise.
Scene LoadModel(const std::string& path);

// Loads the alpha channel of an image file (PNG, TGA, EXR, ... via OpenImageIO); images without
// alpha give alpha 1. Throws ao::Error naming the file.
AlphaTexture LoadAlphaTexture(const std::string& path);
// The same from an encoded image in memory (glTF buffer views); `name` is for messages.
AlphaTexture LoadAlphaTextureFromMemory(const std::string& name, const unsigned char* data, std::size_t size);

}  // namespace ao
