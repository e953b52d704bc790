#!/usr/bin/env bash
# Installs exactly the Debian 12 packages aoval needs to build, test and fuzz.
# Idempotent: prints nothing and touches nothing when every package is already installed.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config clang-format
  libembree-dev
  libopenimageio-dev openimageio-tools libopencv-core-dev  # OIIO's CMake config names opencv4 headers
  libopenexr-dev libglm-dev libtinygltf-dev libtinyobjloader-dev
  libtbb-dev libhwy-dev libbenchmark-dev libgtest-dev libgmock-dev googletest
  libcli11-dev nlohmann-json3-dev libfmt-dev
  clang libclang-rt-14-dev  # libFuzzer harnesses and sanitizer runtime
  slurm-wlm munge           # tests/cluster: a one-node Slurm started by the test itself
  chromium fonts-dejavu-core  # tests/report: report.html rendered headless (plot text sized for DejaVu Sans)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]} == 0)) && exit 0

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "aoval setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
