#!/usr/bin/env bash
# Builds the project with AddressSanitizer and UndefinedBehaviorSanitizer into ./build-asan (or
# $ASAN_BUILD_DIR) and runs the whole test suite there, with the checks of scripts/test.sh (a
# usable device and the shared data first, no skip outside tests/skip_allowlist.txt). Leak
# checking is off: the OpenCL runtime keeps allocations until exit.
#   SANITIZE_CTEST_ARGS="-L unit|cli"   a subset (ctest's arguments, split at spaces), same checks
#   BUILD_DIR_RELEASE=DIR               the Release build whose PoCL kernel cache the tests use
#                                       (default: build; below)
#
# It builds only what the selected tests run when the selection is by label (-L, -LE): ctest
# lists an executable that is not built yet as a placeholder with the executable's label
# (tests/CMakeLists.txt), so scripts/test_targets.py reads the targets from ctest's own
# selection; a selection by name alone (-R) builds everything. After the build a selected test
# that is still a placeholder fails the pass (and would be "Not Run" in ctest, a failure too).
# Flags: -O1 (ASan's recommended level) and -g1 (line tables, all the sanitizers' stack
# traces need), not RelWithDebInfo's -O2 -g; NDEBUG as in the Release build. A unity build
# (CMake's, 8 sources a unit): every source that includes OpenVDB compiles the inline virtual
# members of its headers' classes again, instrumented, and that, not our code, was most of
# this build's time (README, CI's time). The Release build stays one object a source, which
# clang-tidy reads.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
read -ra ctest_args <<<"${SANITIZE_CTEST_ARGS:-}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DMC_SANITIZE="address;undefined" \
    -DCMAKE_UNITY_BUILD=ON
list=$(./scripts/test_targets.py targets "$BUILD_DIR" "${ctest_args[@]}") ||
    { echo "sanitize: cannot tell which targets the tests need (above)" >&2; exit 1; }
mapfile -t targets <<<"$list"
echo "sanitize: building ${targets[*]}"
start=$SECONDS
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${targets[@]}"
echo "sanitize: built in $((SECONDS - start)) s"
./scripts/test_targets.py check "$BUILD_DIR" "${ctest_args[@]}"
# use_sigaltstack=0: the program is built, and the device found, on threads of their own
# (device::Raycaster::setProgram, vdbmarch render), where the driver's compiler (LLVM, in PoCL)
# replaces the thread's alternate signal stack with one it allocates with malloc; when the thread
# ends, ASan unmaps the stack it takes for its own, fails on that heap block and aborts the
# process. Without its own alternate stack ASan leaves it alone (it reports a stack overflow less
# well, nothing else).
export ASAN_OPTIONS=detect_leaks=0:use_sigaltstack=0 UBSAN_OPTIONS=print_stacktrace=1
# PoCL's kernel cache of the Release build's tests, when it has one (in CI the PoCL pass has just
# filled it): the kernels are the same programs, and the tests here would otherwise compile them
# all again in a cache of their own ($ASAN_BUILD_DIR/tests/xdg-cache).
release_cache="$(pwd)/${BUILD_DIR_RELEASE:-build}/tests/xdg-cache/pocl/kcache"
if [ -z "${POCL_CACHE_DIR:-}" ] && [ -d "$release_cache" ]; then
    export POCL_CACHE_DIR=$release_cache
    echo "sanitize: PoCL's kernel cache: $release_cache"
fi
./scripts/check_tests.py preflight "$BUILD_DIR"
junit="$(cd "$BUILD_DIR" && pwd)/test-results.xml"
rm -f "$junit"
status=0
start=$SECONDS
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$(nproc)" \
    --output-junit "$junit" "${ctest_args[@]}" || status=$?
echo "sanitize: ctest took $((SECONDS - start)) s"
./scripts/check_tests.py results "$junit" || status=1
exit "$status"
