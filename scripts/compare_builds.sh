#!/usr/bin/env bash
# Renders every file of the shared real data with two vdbmarch binaries, for the seven filters
# in dvr and the three modes (mip and iso with trilinear and Catmull-Rom), and compares the EXR
# files byte for byte with cmp. For a change that must not alter images (a refactoring), run it
# with the binary before and after:
#
#   scripts/compare_builds.sh BEFORE_BIN AFTER_BIN [OUT_DIR] [DATA_DIR]
#
# Prints one line a render and "N identical, M different"; exits 1 if any differ or fail.
# AFTER_ARGS: more options for AFTER only, e.g. AFTER_ARGS="--zip-level 4" to compare a build
# whose EXR default is zip at level 1 with one that wrote OpenEXR's default level 4.
# PATHS: the kernel paths to render each with (default "auto"; "direct lockstep march" for a
# change to the kernels). MODE_FILTERS: the filters rendered in mip and iso too (default
# "trilinear catmull-rom"). With the test-only MC_TEST_LOCAL_MEMORY=on-chip in the environment
# (device/context.cpp) both binaries render with the march layout a GPU gets, and with
# VDBMARCH_OUTLINE_COLD=0 too they inline the rare paths as a GPU's programs do.
set -euo pipefail
before=${1:?usage: compare_builds.sh BEFORE_BIN AFTER_BIN [OUT_DIR] [DATA_DIR]}
after=${2:?usage: compare_builds.sh BEFORE_BIN AFTER_BIN [OUT_DIR] [DATA_DIR]}
out=${3:-out/compare_builds}
data=${4:-$(dirname "$0")/../../shared/data/real}
mkdir -p "$out"
files=("$data"/*.vdb)
if [ ! -e "${files[0]}" ]; then
    echo "compare_builds: no .vdb files in $data" >&2
    exit 2
fi
filters=(trilinear catmull-rom bspline gradient filtered-gradient bilateral ambient-occlusion)
read -ra paths <<< "${PATHS:-auto}"
read -ra mode_filters <<< "${MODE_FILTERS:-trilinear catmull-rom}"
same=0
differ=0
render() {  # binary, output, args...
    local bin=$1 file=$2
    shift 2
    local extra=()
    [ "$bin" = "$after" ] && [ -n "${AFTER_ARGS:-}" ] && read -ra extra <<< "$AFTER_ARGS"
    VDBMARCH_TUNED_PATHS= "$bin" render "$@" "${extra[@]}" -o "$file" --res 96x72 --quiet
}
compare() {  # name, args...
    local name=$1
    shift
    if ! render "$before" "$out/$name.before.exr" "$@" || ! render "$after" "$out/$name.after.exr" "$@"; then
        echo "FAILED    $name"
        differ=$((differ + 1))
        return
    fi
    if cmp -s "$out/$name.before.exr" "$out/$name.after.exr"; then
        echo "identical $name"
        same=$((same + 1))
    else
        echo "DIFFERENT $name"
        differ=$((differ + 1))
    fi
}
for f in "${files[@]}"; do
    base=$(basename "$f" .vdb)
    for path in "${paths[@]}"; do
        for filter in "${filters[@]}"; do
            compare "$base.$path.dvr.$filter" "$f" --filter "$filter" --path "$path"
        done
        for filter in "${mode_filters[@]}"; do
            compare "$base.$path.mip.$filter" "$f" --filter "$filter" --mode mip --path "$path"
            compare "$base.$path.iso.$filter" "$f" --filter "$filter" --mode iso --path "$path"
        done
    done
done
echo "$same identical, $differ different"
[ "$differ" -eq 0 ]
