#!/usr/bin/env bash
# Quick start, second command: sets up, builds and runs the whole test suite on Debian's PoCL,
# then the OpenCL tests (labels opencl and cli: every *_cl_test and the CLI tests, which
# render) a second time on Intel's CPU OpenCL runtime (scripts/intel_opencl.sh). Each pass
# fails when its OpenCL device is not usable, when the kernel does not build there, when the
# shared real data is missing (all checked before its tests start) and when any test skips
# outside tests/skip_allowlist.txt (scripts/check_tests.py).
#   CTEST_ARGS="-R NAME"   a subset, in both passes
#   MC_INTEL_OPENCL=off    leaves the second pass out (said in the output; CI never sets it)
#   MC_INTEL_TESTS=REGEX   narrows the second pass to the tests matching REGEX (said in the
#                          output; .ci/run sets it to the bit-for-bit path tests)
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
build=$(cd "$BUILD_DIR" && pwd)

# run_pass NAME JUNIT RUNNER [CTEST_OPTIONS...]: the preflight and ctest under RUNNER ("" for
# none), then the check of the results; returns non-zero when any of them fails.
run_pass() {
    local name=$1 junit=$2 runner=$3
    shift 3
    echo "test: $name"
    rm -f "$junit"
    # shellcheck disable=SC2086
    if ! $runner ./scripts/check_tests.py preflight "$BUILD_DIR"; then
        echo "test: $name: preflight failed, its tests were not run" >&2
        return 1
    fi
    local status=0
    # shellcheck disable=SC2086
    $runner ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$(nproc)" \
        --output-junit "$junit" "$@" ${CTEST_ARGS:-} || status=$?
    ./scripts/check_tests.py results "$junit" || status=1
    echo "test: $name: $([ $status -eq 0 ] && echo passed || echo FAILED)"
    return $status
}

status=0
run_pass "PoCL (Debian), every test" "$build/test-results.xml" "" || status=1
if [ "${MC_INTEL_OPENCL:-on}" = off ]; then
    echo "test: Intel's CPU OpenCL runtime pass LEFT OUT (MC_INTEL_OPENCL=off)"
else
    intel_subset=()
    intel_name="labels opencl and cli"
    if [ -n "${MC_INTEL_TESTS:-}" ]; then
        intel_subset=(-R "$MC_INTEL_TESTS")
        intel_name="$intel_name, only tests matching '$MC_INTEL_TESTS' (MC_INTEL_TESTS)"
    fi
    run_pass "Intel CPU OpenCL runtime, $intel_name" "$build/test-results-intel.xml" \
        ./scripts/intel_opencl.sh -L 'opencl|cli' "${intel_subset[@]}" || status=1
fi
exit "$status"
