// Shared test helpers: paths to the source tree and ../shared/scenes, and scratch folders.
#pragma once

#include <string>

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

}  // namespace ao::test
