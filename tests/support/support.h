// Shared test helpers: paths to the source tree and ../shared/scenes, and scratch folders.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ao::test {

// ../shared/scenes beside the checkout (AO_SHARED_SCENES at configure time).
std::string SharedScenes();
// The source tree (scenes/, reports/ live there).
std::string SourceDir();
// A fresh empty folder under the build tree, private to the running test (and `name`), removed
// and recreated on each call.
std::string ScratchDir(const std::string& name);
// Path of the aoval executable in the build tree.
std::string AovalExe();
// Writes an 8-bit PNG of w x h texels with `channels` interleaved bytes each (`px`, row-major
// from the top), through the OpenImageIO module. Fails the test on error.
void WritePng8(const std::string& path, int w, int h, int channels, const std::vector<std::uint8_t>& px);

}  // namespace ao::test
