#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer into ./build-fuzz (or $FUZZ_BUILD_DIR), and runs each for a bounded
# time: $FUZZ_SECONDS seconds (default 60) per target. Seeds come from tests/fuzz/corpus/<name>
# (read only); new inputs go to build-fuzz/corpus/<name>, crashes to build-fuzz/artifacts/.
# Exits non-zero when a target found a crash, a leak-free sanitizer report, or a timeout.
#   scripts/fuzz.sh                 # both targets, 60 s each
#   FUZZ_SECONDS=600 scripts/fuzz.sh fuzz_vdb_file
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-60}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(fuzz_vdb_file fuzz_options); fi

CLANGXX=${CLANGXX:-$(command -v clang++-14 || command -v clang++ || true)}
CLANGC=${CLANGC:-$(command -v clang-14 || command -v clang || true)}
if [ -z "$CLANGXX" ]; then
    echo "fuzz: clang++ not found (Debian: apt-get install clang libclang-rt-dev)" >&2
    exit 3
fi

mkdir -p "$BUILD_DIR"
CC="$CLANGC" CXX="$CLANGXX" cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMC_BUILD_TESTS=OFF -DMC_FUZZ=ON -DMC_SANITIZE="address;undefined" \
    -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" > "$BUILD_DIR/configure.log" 2>&1 ||
    { cat "$BUILD_DIR/configure.log" >&2; exit 1; }
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${targets[@]}"

status=0
mkdir -p "$BUILD_DIR/artifacts"
for t in "${targets[@]}"; do
    seeds=tests/fuzz/corpus/${t#fuzz_}
    work="$BUILD_DIR/corpus/${t#fuzz_}"
    mkdir -p "$work"
    echo "fuzz: $t for $SECONDS_PER_TARGET s (seeds: $seeds)"
    # OpenCL runtimes and OpenVDB keep allocations until exit: no leak checking. A single
    # input may take 5 s and 2 GB before it counts as a finding.
    if ! ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$BUILD_DIR/tests/fuzz/$t" "$work" "$seeds" -max_total_time="$SECONDS_PER_TARGET" \
        -timeout=5 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
        -artifact_prefix="$BUILD_DIR/artifacts/$t-" 2> "$BUILD_DIR/$t.log"; then
        status=1
        echo "fuzz: $t FOUND A PROBLEM (see $BUILD_DIR/$t.log and $BUILD_DIR/artifacts/)"
        grep -E "ERROR|SUMMARY|Test unit written" "$BUILD_DIR/$t.log" | head -20 || true
    fi
    grep -E "^stat::number_of_executed_units|^stat::new_units_added|^stat::peak_rss_mb" \
        "$BUILD_DIR/$t.log" | sed "s/^/fuzz: $t /" || true
done
exit $status
