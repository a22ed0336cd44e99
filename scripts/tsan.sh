#!/usr/bin/env bash
# Builds the project with ThreadSanitizer into ./build-tsan (or $TSAN_BUILD_DIR) and runs the
# host-side tests there (label "unit", none on an OpenCL device: brick extraction, the
# reference renderer, the schedule, image output, the viewer's frame queue and PNG encoder),
# with the checks of scripts/sanitize.sh: only the targets of the selected tests built
# (scripts/test_targets.py), the same preflight (a usable device, the shared data), no skip
# outside tests/skip_allowlist.txt. A report stops its test (halt_on_error) and fails it.
#   TSAN_CTEST_ARGS="-L unit -R Brick"   another selection (ctest's arguments, split at spaces)
#   TSAN_JOBS=1                         build and test jobs (default: nproc)
# Left out by default: the OpenCL tests (PoCL is not instrumented, its own threads run the
# kernels); FrontToBack (brick_order_test), which runs no parallel code and takes minutes under
# TSan; FuzzCorpus, which runs none of the project's threads, only OpenVDB's (below).
#
# Debian's libtbb is not instrumented, and TSan sees none of the synchronisation inside it (a
# task spawned on one thread and run on another, a task object freed and reused): with it, every
# parallel_for reports races, on TBB's task objects and on the data its body reads (brick_test:
# 173 reports, all of that kind). So the script first builds libtbb.so.12 itself, with
# -fsanitize=thread, from Debian's source of the installed version (apt-get source, through a
# deb-src list of its own in $BUILD_DIR/tbb, from the repositories apt already uses; once per
# version), and the tests load it in place of the system's (LD_LIBRARY_PATH). OpenVDB and
# OpenEXR stay uninstrumented: their compiled code is not checked, while the templates of
# OpenVDB that the project instantiates (trees, accessors) are. tests/tsan_suppressions.txt
# names what their uninstrumented code makes TSan report, and why. The parallel algorithms
# compiled into libopenvdb (activeVoxelCount, for one) run TBB's inline code uninstrumented:
# TSan misses their end, and the caller's next use of the stack or of their memory can show
# as a race with a TBB worker (FuzzCorpus does, twice a run: the reason it is left out).
# Flags: -O1 -g1 as in scripts/sanitize.sh; NDEBUG as in the Release build.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${TSAN_BUILD_DIR:-build-tsan}
JOBS=${TSAN_JOBS:-$(nproc)}
read -ra ctest_args <<<"${TSAN_CTEST_ARGS:--L unit -E ^(FrontToBack|FuzzCorpus)[.]}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DMC_SANITIZE=thread

# libtbb.so.12 with -fsanitize=thread, the installed version (its package's source version).
tbb=$(cd "$BUILD_DIR" && pwd)/tbb
tbb_lib=$tbb/build/tsan_relwithdebinfo
version=$(dpkg-query -W -f='${source:Package}=${source:Version}' libtbb12)
if [ ! -e "$tbb_lib/libtbb.so.12" ] || [ "$(cat "$tbb/version" 2>/dev/null)" != "$version" ]; then
    echo "tsan: building $version with -fsanitize=thread in $tbb"
    start=$SECONDS
    rm -rf "$tbb"
    mkdir -p "$tbb/apt/lists/partial" "$tbb/src"
    # shellcheck disable=SC2016 # $(...) are apt's placeholders, not the shell's
    apt-get indextargets --format '$(REPO_URI) $(RELEASE) $(COMPONENT)' 'Created-By: Packages' |
        sort -u | sed 's/^/deb-src /' >"$tbb/apt/sources.list"
    [ -s "$tbb/apt/sources.list" ] || { echo "tsan: apt names no repository" >&2; exit 1; }
    apt=(-o Dir::Etc::SourceList="$tbb/apt/sources.list" -o Dir::Etc::SourceParts=/dev/null
        -o Dir::State::Lists="$tbb/apt/lists" -o Dir::Cache::pkgcache= -o Dir::Cache::srcpkgcache=
        -o APT::Sandbox::User=root)
    apt-get -qq "${apt[@]}" update
    (cd "$tbb/src" && apt-get -qq "${apt[@]}" source "$version")
    src=$(find "$tbb/src" -mindepth 1 -maxdepth 1 -type d)
    cmake -S "$src" -B "$tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DTBB_SANITIZE=thread \
        -DTBB_OUTPUT_DIR_BASE=tsan -DTBB_TEST=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF \
        -DTBB_ENABLE_IPO=OFF -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON
    cmake --build "$tbb/build" -j "$JOBS" --target tbb
    echo "$version" >"$tbb/version"
    echo "tsan: libtbb built in $((SECONDS - start)) s"
fi
export LD_LIBRARY_PATH=$tbb_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}

list=$(./scripts/test_targets.py targets "$BUILD_DIR" "${ctest_args[@]}") ||
    { echo "tsan: cannot tell which targets the tests need (above)" >&2; exit 1; }
mapfile -t targets <<<"$list"
echo "tsan: building ${targets[*]}"
start=$SECONDS
cmake --build "$BUILD_DIR" -j "$JOBS" --target "${targets[@]}"
echo "tsan: built in $((SECONDS - start)) s"
./scripts/test_targets.py check "$BUILD_DIR" "${ctest_args[@]}"
# The instrumented libtbb, not the system's, in every test executable (and in vdbmarch).
exe=$BUILD_DIR/vdbmarch
loaded=$(ldd "$exe" | awk '$1 == "libtbb.so.12" { print $3 }')
[ "$loaded" = "$tbb_lib/libtbb.so.12" ] ||
    { echo "tsan: $exe loads libtbb.so.12 from '${loaded}', not $tbb_lib" >&2; exit 1; }
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan_suppressions.txt"
./scripts/check_tests.py preflight "$BUILD_DIR"
junit="$(cd "$BUILD_DIR" && pwd)/test-results.xml"
rm -f "$junit"
status=0
start=$SECONDS
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j "$JOBS" \
    --output-junit "$junit" "${ctest_args[@]}" || status=$?
echo "tsan: ctest took $((SECONDS - start)) s"
./scripts/check_tests.py results "$junit" || status=1
exit "$status"
