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

// Non-overlapping occurrences of `what` in `s` (elements of a page, an SVG).
std::size_t CountOf(const std::string& s, const std::string& what);

// A fixed pseudo-random sequence in [0, 1) (Knuth's MMIX LCG), the same on every machine.
struct Lcg {
  std::uint64_t state;
  double Next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  }
};

// LoadModel(path) must throw ao::Error naming the file and containing `what`.
void ExpectModelRefused(const std::string& path, const std::string& what);

}  // namespace ao::test
