#!/usr/bin/env bash
# clang-tidy as CI runs it (.ci/run), after the Release build: the checked-in .clang-tidy on
# every tracked C++ source of build/compile_commands.json (or $BUILD_DIR's) that is in scope,
# $TIDY_JOBS (default: every core) at a time, through scripts/lint.sh.
#
# Scope (scripts/tidy_scope.py reads which sources include OpenVDB from the build's record):
# every source that includes no OpenVDB header and every library source (not under tests/)
# that does; the test sources that include OpenVDB are left out. clang-tidy parses the OpenVDB
# headers again for each source that includes one and runs its checks over them, 14 to 18 s of
# CPU a source against 2 to 13 s without; the 38 such tests would add about 5 minutes on CI's
# 2 cores (README, CI's time). scripts/lint.sh still tidies every changed source, tests too.
#   TIDY_SCOPE=all   every tracked source, the tests that include OpenVDB too
# Exits 1 on any finding (clang-tidy's output above the message), 2 when it cannot run.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${TIDY_JOBS:-$(nproc)}
SCOPE=${TIDY_SCOPE:-ci}
case "$SCOPE" in
ci)
    list=$(./scripts/tidy_scope.py "$BUILD_DIR" without-openvdb) || exit 2
    vdb=$(./scripts/tidy_scope.py "$BUILD_DIR" with-openvdb) || exit 2
    list+=$'\n'$(grep -v '^tests/' <<<"$vdb" || true)
    left_out=$(grep -c '^tests/' <<<"$vdb" || true)
    what="the sources without OpenVDB and the library's with it ($left_out tests with OpenVDB left out)"
    ;;
all)
    list=$(./scripts/tidy_scope.py "$BUILD_DIR" all) || exit 2
    what="every tracked source"
    ;;
*)
    echo "tidy_check: unknown TIDY_SCOPE '$SCOPE' (ci or all)" >&2
    exit 2
    ;;
esac
mapfile -t sources < <(grep -v '^$' <<<"$list" | sort -u)
[ ${#sources[@]} -gt 0 ] || { echo "tidy_check: no source in scope in $BUILD_DIR" >&2; exit 2; }
echo "tidy_check: clang-tidy on ${#sources[@]} sources: $what"
start=$SECONDS
status=0
BUILD_DIR=$BUILD_DIR LINT_JOBS=$JOBS ./scripts/lint.sh "${sources[@]}" || status=$?
took=$((SECONDS - start))
case "$status" in
0) echo "tidy_check: ${#sources[@]} sources clean in $took s" ;;
1) echo "tidy_check: FAILED: clang-tidy findings (above) in the ${#sources[@]} sources tidied" >&2 ;;
*) echo "tidy_check: FAILED: clang-tidy could not run (above)" >&2 ;;
esac
exit "$status"
