#!/usr/bin/env bash
# Quick start, second command: sets up, builds and runs the whole test suite. Fails when no
# OpenCL device is usable, when the kernel does not build, when the shared real data is missing
# (all checked before the suite starts) and when any test skips outside
# tests/skip_allowlist.txt (scripts/check_tests.py).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
./scripts/check_tests.py preflight "$BUILD_DIR"
junit="$(cd "$BUILD_DIR" && pwd)/test-results.xml"
rm -f "$junit"
status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$(nproc)" \
    --output-junit "$junit" ${CTEST_ARGS:-} || status=$?
./scripts/check_tests.py results "$junit" || status=1
exit "$status"
