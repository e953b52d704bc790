// The G-buffer: what primary visibility saw through every pixel centre, in view space.
// EXR channels (DESIGN.md §3): Z, N.X N.Y N.Z, P.X P.Y P.Z, id, and optionally the interpolated
// shading normal Ns.X Ns.Y Ns.Z. The camera travels in the EXR header.
#pragma once

#include <optional>
#include <string>

#include "ao/core/camera.h"
#include "ao/core/image.h"

namespace ao {

struct GBuffer {
  Camera camera;        // width/height equal the planes' size
  Plane depth;          // Z: linear depth (> 0) for hits; 0 for sky
  Plane nx, ny, nz;     // N: view-space unit geometric normal, facing the camera; 0 on sky
  Plane px, py, pz;     // P: view-space position; 0 on sky
  Plane snx, sny, snz;  // Ns: view-space unit shading normal; empty when absent
  IdPlane id;           // primitive id (unique over the instanced scene), -1 for sky
  // The scene's AO radius R in world units (> 0, may be +inf), header attribute aoval:aoRadius
  // (a float); `aoval gbuffer`/`aoval run` record it so `aoval hbao` uses the scene's scale.
  // Empty when unknown (an engine's G-buffer without the attribute).
  std::optional<double> aoRadiusWorld;

  int Width() const { return depth.width; }
  int Height() const { return depth.height; }
  bool IsSky(int x, int y) const { return id(x, y) < 0; }
  bool HasShadingNormals() const { return !snx.empty(); }

  // Allocates every plane (shading normals only if `withShading`) with sky values.
  void Allocate(const Camera& cam, bool withShading);
};

// Writes one multichannel float EXR (atomically: temporary name, then rename). The header holds
// worldToCamera and worldToNDC (OpenEXR standard attributes) plus aoval:projection,
// aoval:yfovRad and aoval:orthoHeight, and aoval:aoRadius when aoRadiusWorld is set. Throws
// ao::Error on I/O failure.
void WriteGBuffer(const std::string& path, const GBuffer& gbuffer);

// Reads a G-buffer EXR written by WriteGBuffer or by a user's engine. Required: Z and a camera
// (aoval attributes, or worldToCamera + worldToNDC). Optional: N, P (reconstructed from Z and the
// camera when absent), id (derived from Z when absent), Ns, aoval:aoRadius (must be > 0 or +inf).
// Z that is +Inf or <= 0 marks sky;
// NaN anywhere, non-finite N/P on a non-sky pixel, or a degenerate camera is an ao::Error naming
// the file, channel and pixel.
GBuffer ReadGBuffer(const std::string& path);

}  // namespace ao
