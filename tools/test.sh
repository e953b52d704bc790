#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds aoval with the ci preset (-Werror) and runs every
# test. AOVAL_TEST_PRESETS="ci asan" (the default in CI) also runs the suite under ASan+UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
presets=${AOVAL_TEST_PRESETS:-ci}
jobs=$(nproc)
for preset in $presets; do
  echo "== aoval: configure, build and test with preset '$preset'" >&2
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
