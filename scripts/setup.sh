#!/usr/bin/env bash
# Installs every Debian package vdbmarch needs to build, test and benchmark, and Intel's CPU
# OpenCL runtime (the tests' second OpenCL implementation, scripts/intel_opencl.sh) from PyPI
# into the project's virtual environment .venv/ (ignored by git).
# Safe to re-run: when everything is present it installs nothing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
    cmake ninja-build g++ pkg-config
    libopenvdb-dev libboost-iostreams-dev libtbb-dev libblosc-dev
    ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
    libopenexr-dev libboost-program-options-dev libgtest-dev
    nlohmann-json3-dev libpng-dev
    libopenvdb-tools
    libopenmpi-dev openmpi-bin
    clang libclang-rt-dev clang-format clang-tidy
    clang-15 libclc-15
    python3-matplotlib python3-venv python3-numpy python3-openimageio
    libcpp-httplib-dev chromium chromium-driver python3-selenium
    git util-linux dpkg-dev
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#packages[@]} packages present"
else
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    echo "setup: installing ${missing[*]}"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Intel's CPU OpenCL runtime, pinned. Nothing of it is registered system-wide: the ICD file
# lies in a private vendor folder that only scripts/intel_opencl.sh points OCL_ICD_VENDORS at,
# so Debian's PoCL stays the only implementation of every other run.
intel_packages=(intel-opencl-rt==2026.2.0 intel-cmplr-lib-rt==2026.2.1)
venv=.venv
intel=$venv/opencl-intel
if [ ! -e "$venv/lib/libintelocl.so" ] ||
    ! "$venv/bin/python" -m pip freeze 2>/dev/null | grep -qx "intel-opencl-rt==2026.2.0"; then
    echo "setup: installing ${intel_packages[*]} into $venv"
    [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check "${intel_packages[@]}"
fi
[ -e "$venv/lib/libintelocl.so" ] ||
    { echo "setup: $venv/lib/libintelocl.so missing after installing intel-opencl-rt" >&2; exit 1; }
lib=$(cd "$venv/lib" && pwd)
mkdir -p "$intel/vendors" "$intel/tbb"
# The package's own ICD file names a build machine's path; ours names the installed library.
echo "$lib/libintelocl.so" > "$intel/vendors/intel-cpu.icd"
# Only Intel's TBB goes in this folder (scripts/intel_opencl.sh puts it first in the library
# path): $venv/lib also holds an OpenCL ICD loader and other libraries that must not replace
# Debian's.
ln -sf "$lib/libtbb.so.12" "$intel/tbb/libtbb.so.12"
ln -sf "$lib/libtbbmalloc.so.2" "$intel/tbb/libtbbmalloc.so.2"
echo "setup: Intel CPU OpenCL runtime in $venv (scripts/intel_opencl.sh runs a command on it)"
