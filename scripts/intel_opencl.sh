#!/usr/bin/env bash
# Runs a command with Intel's CPU OpenCL runtime as the only OpenCL implementation, e.g.
#   scripts/intel_opencl.sh build/vdbmarch info --devices
#   scripts/intel_opencl.sh ctest --test-dir build -L opencl
# scripts/setup.sh installs the runtime (PyPI intel-opencl-rt) into .venv/ and writes the
# private vendor folder used here. For this command only:
# - OCL_ICD_VENDORS names that folder, so the ICD loader finds Intel's runtime and not PoCL;
# - MC_TEST_DEVICE selects Intel's platform for the tests (tests/support/test_support.h);
# - Intel's own libtbb.so.12 comes first in the library path. vdbmarch and the tests link
#   Debian's oneTBB 2021.8 (through OpenVDB), which the dynamic loader loads at start-up. A
#   library's soname is loaded once per process, so when the ICD loader later opens
#   libintelocl.so, its libtbb.so.12 resolves to Debian's older copy; Intel's runtime then
#   fails to start its TBB-based device and its platform lists no device at all, without an
#   error (clinfo, which links no TBB, shows the device). With Intel's newer oneTBB loaded
#   from the start, both use it: oneTBB keeps the libtbb.so.12 interface backward compatible,
#   so OpenVDB runs on it unchanged. Only the two TBB libraries are put first, not the
#   runtime's whole lib folder, which also holds an ICD loader (libOpenCL.so.1) and other
#   libraries that must not replace Debian's.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
intel=$root/.venv/opencl-intel
if [ ! -r "$intel/vendors/intel-cpu.icd" ] || [ ! -e "$intel/tbb/libtbb.so.12" ]; then
    echo "intel_opencl: Intel's CPU OpenCL runtime is not set up ($intel missing):" \
        "run scripts/setup.sh" >&2
    exit 3
fi
if [ $# -eq 0 ]; then
    echo "usage: scripts/intel_opencl.sh COMMAND [ARGS...]" >&2
    exit 2
fi
export OCL_ICD_VENDORS=$intel/vendors
unset OCL_ICD_FILENAMES
export MC_TEST_DEVICE="Intel(R) OpenCL"
export LD_LIBRARY_PATH=$intel/tbb${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
exec "$@"
