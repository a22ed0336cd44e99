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
#                          output)
#   MC_INTEL_ONLY=REGEX    runs the tests matching REGEX on Intel's runtime only: the first pass
#                          leaves them out and the second runs them whatever MC_INTEL_TESTS
#                          selects, so each still runs once (said in the output; .ci/run sets
#                          it to the tests that build the most program variants)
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
        --output-junit "$junit" ${CTEST_ARGS:-} "$@" || status=$?
    ./scripts/check_tests.py results "$junit" || status=1
    echo "test: $name: $([ $status -eq 0 ] && echo passed || echo FAILED)"
    return $status
}

intel_only=${MC_INTEL_ONLY:-}
if [ -n "$intel_only" ] && [ "${MC_INTEL_OPENCL:-on}" = off ]; then
    echo "test: MC_INTEL_ONLY needs the Intel pass, which MC_INTEL_OPENCL=off leaves out" >&2
    exit 2
fi
# count_tests CTEST_OPTIONS...: how many tests ctest selects.
count_tests() {
    ctest --test-dir "$BUILD_DIR" -N "$@" | sed -n 's/^Total Tests: //p'
}
if [ -n "$intel_only" ]; then
    # Each test MC_INTEL_ONLY takes from the first pass must be one the second pass runs (an
    # OpenCL or CLI test), and the expression must name some.
    only=$(count_tests -R "$intel_only")
    only_intel=$(count_tests -R "$intel_only" -L 'opencl|cli')
    if [ "${only:-0}" -eq 0 ] || [ "$only" != "$only_intel" ]; then
        echo "test: MC_INTEL_ONLY='$intel_only' selects $only tests, $only_intel of them" \
            "OpenCL or CLI tests: it must select some, all run by the Intel pass" >&2
        exit 2
    fi
    echo "test: $only tests run on Intel's runtime only (MC_INTEL_ONLY)"
fi
pocl_name="every test" pocl_exclude=()
if [ -n "$intel_only" ]; then
    pocl_name="every test but those matching '$intel_only' (MC_INTEL_ONLY)"
    pocl_exclude=(-E "$intel_only")
fi
status=0
run_pass "PoCL (Debian), $pocl_name" "$build/test-results.xml" "" "${pocl_exclude[@]}" || status=1
if [ "${MC_INTEL_OPENCL:-on}" = off ]; then
    echo "test: Intel's CPU OpenCL runtime pass LEFT OUT (MC_INTEL_OPENCL=off)"
else
    intel_subset=()
    intel_name="labels opencl and cli"
    if [ -n "${MC_INTEL_TESTS:-}" ]; then
        intel_subset=(-R "$MC_INTEL_TESTS${intel_only:+|$intel_only}")
        intel_name="$intel_name, only tests matching '$MC_INTEL_TESTS' (MC_INTEL_TESTS)"
        [ -z "$intel_only" ] || intel_name="$intel_name or '$intel_only' (MC_INTEL_ONLY)"
    elif [ -n "$intel_only" ]; then
        intel_name="$intel_name, MC_INTEL_ONLY's among them"
    fi
    if [ ${#intel_subset[@]} -gt 0 ] && [[ " ${CTEST_ARGS:-} " == *" -R "* ]]; then
        # ctest keeps only the last -R: the tests both select, by name.
        # shellcheck disable=SC2086
        names=$(ctest --test-dir "$BUILD_DIR" -N ${CTEST_ARGS} -L 'opencl|cli' |
            sed -n 's/^ *Test *#[0-9]*: //p' | { grep -E -- "${intel_subset[1]}" || true; } |
            sed 's/[][\.*^$+?(){}|]/\\&/g' | paste -sd '|' -)
        if [ -z "$names" ]; then
            echo "test: CTEST_ARGS='$CTEST_ARGS' and the Intel pass's '${intel_subset[1]}'" \
                "select no test together" >&2
            exit 2
        fi
        intel_subset=(-R "^($names)\$")
    fi
    run_pass "Intel CPU OpenCL runtime, $intel_name" "$build/test-results-intel.xml" \
        ./scripts/intel_opencl.sh -L 'opencl|cli' "${intel_subset[@]}" || status=1
fi
exit "$status"
