#!/usr/bin/env bash
# Installs every build, test and benchmark dependency of vdbmarch from Debian 12 packages.
# Run as root or with sudo. Idempotent: does nothing when all packages are present.
set -euo pipefail
PACKAGES=(
  cmake ninja-build g++ pkg-config git
  libboost-iostreams-dev libopenvdb-dev libopenvdb-tools libnanovdb-dev libnanovdb-tools
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev
  libopencolorio-dev opencolorio-tools
  libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev libblosc-dev zlib1g-dev liblog4cplus-dev
  clang libclang-rt-14-dev hyperfine python3
  slurm-wlm munge dpkg-dev file
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "installing: ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
