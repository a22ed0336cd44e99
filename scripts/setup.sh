#!/usr/bin/env bash
# Installs every Debian package vdbmarch needs to build, test and benchmark.
# Safe to re-run: when everything is present it installs nothing.
set -euo pipefail

packages=(
    cmake ninja-build g++ pkg-config
    libopenvdb-dev libboost-iostreams-dev libtbb-dev libblosc-dev
    ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
    libopenexr-dev libboost-program-options-dev libgtest-dev
    nlohmann-json3-dev libpng-dev
    libopenvdb-tools
    libopenmpi-dev openmpi-bin
    clang libclang-rt-dev
    clang-15 libclc-15
    python3-matplotlib
    libcpp-httplib-dev chromium chromium-driver python3-selenium
    git util-linux
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#packages[@]} packages present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
