#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds aoval and runs every test.
#   AOVAL_TEST_PRESETS  presets to build and test, in order (default "ci"; CI uses "ci asan":
#                       release with -Werror, then ASan+UBSan)
#   AOVAL_FUZZ=1        also build the libFuzzer harnesses and run each for AOVAL_FUZZ_SECONDS
# The last line printed is CTest's summary of the last preset.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage says when it starts, in seconds since this script did (where CI's time goes).
stage() { echo "== aoval: $* (at ${SECONDS} s)" >&2; }
tools/setup.sh
# The house format (.clang-format, Debian 12's clang-format 14) over every tracked C++ file: a
# change that is not formatted fails here, before anything builds.
stage "clang-format --dry-run -Werror"
git ls-files -z '*.cpp' '*.h' | xargs -0 clang-format --dry-run -Werror
presets=${AOVAL_TEST_PRESETS:-ci}
jobs=$(nproc)
if [[ ${AOVAL_FUZZ:-0} == 1 ]]; then
  stage "fuzzing"
  tools/fuzz.sh
fi
for preset in $presets; do
  stage "configure and build with preset '$preset'"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  stage "test with preset '$preset'"
  # Under ASan everything runs but the Chromium test, which that build leaves out
  # (tests/report/CMakeLists.txt).
  ctest --preset "$preset" -j "$jobs"
done
