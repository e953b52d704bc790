#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds aoval (release preset) and runs the main job,
# `aoval run`, on the built-in default scene (builtin:demo). Extra arguments go to `aoval run`.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
# Only what the main job needs (aoval and the image module it opens): not the tests and benchmarks.
cmake --build --preset release -j "$(nproc)" --target aoval
out=${AOVAL_OUT:-out/demo}
build/release/tools/aoval/aoval run builtin:demo --out "$out" "$@"
echo "aoval: results in $out (open $out/report.html)" >&2
