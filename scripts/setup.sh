#!/usr/bin/env bash
# One-command set-up on a fresh Debian 12: installs Debian's packages, configures and builds
# molten (Release) into ./build. Safe to re-run. Needs root (or sudo) for apt-get.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config ccache python3
  libtbb-dev nlohmann-json3-dev libcli11-dev libfmt-dev libpng-dev
  libgtest-dev libbenchmark-dev
  ffmpeg
  pybind11-dev python3-dev python3-numpy python3-pytest blender xvfb xauth
  libopenvdb-dev libboost-iostreams-dev zlib1g-dev
  slurm-wlm slurm-client munge
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# ccache keys on paths relative to the checkout, so clones in other folders (CI) share the cache.
export CCACHE_BASEDIR="$PWD"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3
cmake --build build -j"$(nproc)"
echo "setup: built ./build/molten"
