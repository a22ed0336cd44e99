#!/usr/bin/env bash
# Builds the project with AddressSanitizer and UndefinedBehaviorSanitizer into ./build-asan (or
# $ASAN_BUILD_DIR) and runs the whole test suite there, with the checks of scripts/test.sh (a
# usable device and the shared data first, no skip outside tests/skip_allowlist.txt). Leak
# checking is off: the OpenCL runtime keeps allocations until exit.
#   SANITIZE_CTEST_ARGS="-L unit|cli"   a subset (ctest's arguments, split at spaces), same checks
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMC_SANITIZE="address;undefined"
cmake --build "$BUILD_DIR" -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1
./scripts/check_tests.py preflight "$BUILD_DIR"
junit="$(cd "$BUILD_DIR" && pwd)/test-results.xml"
rm -f "$junit"
status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$(nproc)" \
    --output-junit "$junit" ${SANITIZE_CTEST_ARGS:-} || status=$?
./scripts/check_tests.py results "$junit" || status=1
exit "$status"
