#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds aoval and runs every test.
#   AOVAL_TEST_PRESETS  presets to build and test, in order (default "ci"; CI uses "ci asan":
#                       release with -Werror, then ASan+UBSan)
#   AOVAL_FUZZ=1        also build the libFuzzer harnesses and run each for AOVAL_FUZZ_SECONDS
# The last line printed is CTest's summary of the last preset.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
presets=${AOVAL_TEST_PRESETS:-ci}
jobs=$(nproc)
if [[ ${AOVAL_FUZZ:-0} == 1 ]]; then
  echo "== aoval: fuzzing" >&2
  tools/fuzz.sh
fi
for preset in $presets; do
  echo "== aoval: configure, build and test with preset '$preset'" >&2
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
