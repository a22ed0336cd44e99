#!/usr/bin/env bash
# Benchmarks vdbmarch against OpenVDB's vdb_render on the same frames, and compares their alpha.
#
# What it does
#   1. Side by side: for two fog volumes of the shared data set (the CT head and the Houdini
#      smoke), at 512x512 and 1920x1080, renders the same frame with
#        vdb_render IN OUT.exr -res WxH -translate X,Y,Z -lookat X,Y,Z -step 1
#                   -scatter 0,0,0 -absorb S,S,S -shadowstep 1e9 -cutoff 0
#        vdbmarch render IN -o OUT.exr --res WxH --translate X,Y,Z --lookat X,Y,Z --step 1
#                   --transfer density --tf-range 0,M --density-scale S --cutoff 0
#                   --filter trilinear --stats-json FILE
#      With no scattering, vdb_render's alpha is pure absorption, 1 - prod exp(-S * d * step),
#      and vdbmarch's density preset over [0, M] (M >= the grid's maximum) has
#      sigma = S * value per voxel of path length: both integrate the same extinction.
#   2. Kernel paths: vdbmarch alone on the CT head at 1920x1080 with --path direct, lockstep
#      and march, each with --filter trilinear and catmull-rom.
#   3. Accuracy controls (untimed, CONTROLS=1): the same frames rendered
#        a. by vdbmarch with --fov set to the field of view vdb_render really uses
#           (50 mm focal length, 41.2136 mm aperture: 2*atan(0.412136) = 44.7966 degrees;
#           vdbmarch's default is 44.8), and
#        b. by vdb_render from a copy of the grid whose topology is dilated by one voxel with
#           zero values (same field; vdb_render's leaf-level ray intersector then covers the
#           whole support of trilinear interpolation), and by vdbmarch from that copy (must
#           not change vdbmarch's image).
#      The copy is made by a small C++ helper that this script writes and compiles (g++,
#      OpenVDB headers); if that fails, control b is skipped.
#
# Timing: every repetition runs each configuration once, interleaved (the order of the two
# tools alternates from one repetition to the next; the path runs rotate), after one untimed
# warm-up run of each configuration (file cache, PoCL kernel cache). Reported: the median of
# REPS wall times (and of user+sys CPU time), and for vdbmarch the median of each --stats-json
# field. The machine is shared: the script records the load average before and after.
#
# Usage:  scripts/bench_vs_vdb_render.sh            (from anywhere inside the repository)
# Environment:
#   BUILD_DIR   build folder holding vdbmarch (default: build)
#   VDBMARCH    vdbmarch executable (default: $BUILD_DIR/vdbmarch)
#   VDB_RENDER  vdb_render executable (default: vdb_render on PATH)
#   DATA_DIR    folder with the .vdb files (default: ../shared/data/real beside the repository)
#   OUT_DIR     where images, statistics and results.md go (default: out/bench_vs_vdb_render)
#   REPS        repetitions (default: 5)
#   SIZES       resolutions of the side-by-side runs (default: "512x512 1920x1080")
#   MAIN        1 to run the side-by-side section and its controls (default: 1)
#   PATHS       1 to run the kernel-path section (default: 1)
#   CONTROLS    1 to run the accuracy controls (default: 1)
#   PYTHON      a python3 with numpy and OpenImageIO (Debian: python3-numpy python3-openimageio)
# Needs: vdb_render (Debian libopenvdb-tools), a built vdbmarch, python3 with numpy and
# OpenImageIO. The results table is printed and written to $OUT_DIR/results.md; alpha
# previews (vdb_render | vdbmarch | signed difference) are written as $OUT_DIR/*_alpha.png.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD_DIR=${BUILD_DIR:-build}
VDBMARCH=${VDBMARCH:-$BUILD_DIR/vdbmarch}
VDB_RENDER=${VDB_RENDER:-vdb_render}
OUT_DIR=${OUT_DIR:-out/bench_vs_vdb_render}
REPS=${REPS:-5}
SIZES=${SIZES:-512x512 1920x1080}
MAIN=${MAIN:-1}
PATHS=${PATHS:-1}
CONTROLS=${CONTROLS:-1}

die() { echo "bench_vs_vdb_render: $*" >&2; exit 1; }

# The data sits beside the repository; in a linked git worktree, beside the main checkout.
if [[ -z ${DATA_DIR:-} ]]; then
    DATA_DIR=$ROOT/../shared/data/real
    if [[ ! -d $DATA_DIR ]]; then
        common=$(git rev-parse --path-format=absolute --git-common-dir 2>/dev/null || true)
        [[ -n $common ]] && DATA_DIR=$(dirname "$common")/../shared/data/real
    fi
fi
[[ -d $DATA_DIR ]] || die "no data folder $DATA_DIR (set DATA_DIR)"
DATA_DIR=$(cd "$DATA_DIR" && pwd)
command -v "$VDB_RENDER" >/dev/null || die "vdb_render not found (apt-get install libopenvdb-tools)"
[[ -x $VDBMARCH ]] || die "$VDBMARCH not found (build first: ./scripts/build.sh)"
VDBMARCH=$(cd "$(dirname "$VDBMARCH")" && pwd)/$(basename "$VDBMARCH")

if [[ -z ${PYTHON:-} ]]; then
    for p in python3 /usr/bin/python3; do
        if command -v "$p" >/dev/null && "$p" -c 'import numpy, OpenImageIO' 2>/dev/null; then
            PYTHON=$p
            break
        fi
    done
fi
[[ -n ${PYTHON:-} ]] || die "no python3 with numpy and OpenImageIO (apt-get install python3-numpy python3-openimageio, or set PYTHON)"

mkdir -p "$OUT_DIR"
OUT_DIR=$(cd "$OUT_DIR" && pwd)
RUNS=$OUT_DIR/runs.tsv
META=$OUT_DIR/meta.txt
LOG=$OUT_DIR/log.txt
: >"$LOG"
printf 'section\tcase\ttool\trep\twall_s\tcpu_s\tstats_json\n' >"$RUNS"

# Volumes: name, file, camera position, look-at point, S (extinction per voxel per unit of
# value) and M (upper end of the transfer function range, at least the grid's maximum: CT
# 0.988, Houdini smoke 5.715). S is chosen so that the images are neither empty nor opaque.
VOLUMES=(
    "ct    ct_head_invesalius_cranium.vdb 0,0,420    0,0,0    0.02 1"
    "smoke smoke_houdini_gaffer.vdb       -7,40,230  -7,40,0  0.05 6"
)
# vdb_render's perspective camera: 50 mm focal length, 41.2136 mm aperture (its -fov 44.8 is
# a rounded label; the camera uses focal and aperture unless -fov is given).
VDB_RENDER_FOV=44.796644

# vr_cmd FILE OUT RES TRANSLATE LOOKAT S: sets VR to the vdb_render command line.
vr_cmd() {
    VR=("$VDB_RENDER" "$1" "$2" -res "$3" -translate "$4" -lookat "$5" -step 1
        -scatter "0,0,0" -absorb "$6,$6,$6" -shadowstep 1e9 -cutoff 0)
}
# vm_cmd FILE OUT RES TRANSLATE LOOKAT S M: sets VM to the vdbmarch command line (add --filter,
# --path, --stats-json as needed).
vm_cmd() {
    VM=("$VDBMARCH" render "$1" -o "$2" --res "$3" --translate "$4" --lookat "$5" --step 1
        --transfer density --tf-range "0,$7" --density-scale "$6" --cutoff 0)
}

# timed SECTION CASE TOOL REP JSON -- COMMAND...: runs COMMAND, appends wall and CPU time.
timed() {
    local section=$1 case=$2 tool=$3 rep=$4 json=$5
    shift 6
    local tf
    tf=$(mktemp)
    local TIMEFORMAT='%3R %3U %3S'
    { time "$@" >>"$LOG" 2>&1; } 2>"$tf" || { cat "$tf" >&2; rm -f "$tf"; die "failed: $*"; }
    local real user sys
    read -r real user sys <"$tf"
    rm -f "$tf"
    local cpu
    cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.3f", u + s }')
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$section" "$case" "$tool" "$rep" "$real" "$cpu" "$json" >>"$RUNS"
    printf '  %-6s %-22s %-28s rep %s  %7ss wall\n' "$section" "$case" "$tool" "$rep" "$real"
}

{
    echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "cpu: $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
    echo "cores: $(nproc)"
    echo "opencl: $("$VDBMARCH" info --devices 2>&1 | sed -n 's/^ *\[0\] *//p' | head -1)"
    echo "vdb_render: $("$VDB_RENDER" -version 2>&1 | head -1)"
    echo "vdbmarch_commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD 2>/dev/null || echo ' (with local changes)')"
    echo "reps: $REPS"
    echo "load_before: $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$META"
cat "$META"

# Side-by-side cases: name|file|res|translate|lookat|S|M
CASES=()
[[ $MAIN == 1 ]] || SIZES=
for v in "${VOLUMES[@]}"; do
    read -r name file eye at s m <<<"$v"
    [[ -f $DATA_DIR/$file ]] || die "missing $DATA_DIR/$file"
    for res in $SIZES; do
        CASES+=("$name|$DATA_DIR/$file|$res|$eye|$at|$s|$m")
    done
done

echo "== warm-up (untimed)"
for c in "${CASES[@]}"; do
    IFS='|' read -r name file res eye at s m <<<"$c"
    vr_cmd "$file" "$OUT_DIR/warm.exr" "$res" "$eye" "$at" "$s"
    "${VR[@]}" >>"$LOG" 2>&1
    vm_cmd "$file" "$OUT_DIR/warm.exr" "$res" "$eye" "$at" "$s" "$m"
    "${VM[@]}" --filter trilinear -q
done
rm -f "$OUT_DIR/warm.exr"

echo "== side by side: $REPS interleaved repetitions"
for ((rep = 1; rep <= REPS; ++rep)); do
    for c in "${CASES[@]}"; do
        IFS='|' read -r name file res eye at s m <<<"$c"
        id=${name}_$res
        json=$OUT_DIR/${id}_vdbmarch_$rep.json
        vr_cmd "$file" "$OUT_DIR/${id}_vdb_render.exr" "$res" "$eye" "$at" "$s"
        vm_cmd "$file" "$OUT_DIR/${id}_vdbmarch.exr" "$res" "$eye" "$at" "$s" "$m"
        VM+=(--filter trilinear --stats-json "$json" -q)
        if ((rep % 2)); then
            timed main "$id" vdb_render "$rep" - -- "${VR[@]}"
            timed main "$id" vdbmarch "$rep" "$json" -- "${VM[@]}"
        else
            timed main "$id" vdbmarch "$rep" "$json" -- "${VM[@]}"
            timed main "$id" vdb_render "$rep" - -- "${VR[@]}"
        fi
    done
done

if [[ $PATHS == 1 ]]; then
    ct=$DATA_DIR/ct_head_invesalius_cranium.vdb
    CONFIGS=()
    for f in trilinear catmull-rom; do
        for p in direct lockstep march; do CONFIGS+=("$p|$f"); done
    done
    echo "== kernel paths, CT head 1920x1080: warm-up (untimed)"
    for cfg in "${CONFIGS[@]}"; do
        IFS='|' read -r p f <<<"$cfg"
        vm_cmd "$ct" "$OUT_DIR/warm.exr" 1920x1080 0,0,420 0,0,0 0.02 1
        "${VM[@]}" --filter "$f" --path "$p" -q
    done
    rm -f "$OUT_DIR/warm.exr"
    echo "== kernel paths: $REPS interleaved repetitions"
    n=${#CONFIGS[@]}
    for ((rep = 1; rep <= REPS; ++rep)); do
        for ((k = 0; k < n; ++k)); do
            IFS='|' read -r p f <<<"${CONFIGS[$(((k + rep - 1) % n))]}"
            json=$OUT_DIR/paths_${p}_${f}_$rep.json
            vm_cmd "$ct" "$OUT_DIR/paths_${p}_${f}.exr" 1920x1080 0,0,420 0,0,0 0.02 1
            timed paths ct_1920x1080 "$p $f" "$rep" "$json" -- "${VM[@]}" \
                --filter "$f" --path "$p" --stats-json "$json" -q
        done
    done
fi

if [[ $CONTROLS == 1 ]]; then
    echo "== accuracy controls (untimed)"
    # a. vdbmarch with vdb_render's exact field of view.
    for c in "${CASES[@]}"; do
        IFS='|' read -r name file res eye at s m <<<"$c"
        vm_cmd "$file" "$OUT_DIR/${name}_${res}_vdbmarch_fov.exr" "$res" "$eye" "$at" "$s" "$m"
        "${VM[@]}" --filter trilinear --fov "$VDB_RENDER_FOV" -q
    done
    # b. one-voxel dilation of the topology (zero values), so that vdb_render's intersector
    #    does not clip the interpolation support at leaf faces.
    helper=$OUT_DIR/dilate_topology
    cat >"$helper.cpp" <<'EOF'
// Writes a copy of a float grid whose active topology is dilated by one voxel (26-neighbour);
// the new voxels take the background value (0 for these fog volumes), so the field is the same.
#include <openvdb/openvdb.h>
#include <openvdb/tools/Morphology.h>
#include <iostream>
int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: dilate_topology in.vdb out.vdb\n";
        return 2;
    }
    openvdb::initialize();
    openvdb::io::File in(argv[1]);
    in.open();
    openvdb::FloatGrid::Ptr grid;
    for (auto it = in.beginName(); it != in.endName() && !grid; ++it)
        grid = openvdb::gridPtrCast<openvdb::FloatGrid>(in.readGrid(it.gridName()));
    in.close();
    if (!grid) {
        std::cerr << "no float grid in " << argv[1] << "\n";
        return 2;
    }
    const auto leaves = grid->tree().leafCount();
    openvdb::tools::dilateActiveValues(grid->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::EXPAND_TILES);
    std::cout << argv[1] << ": leaves " << leaves << " -> " << grid->tree().leafCount() << "\n";
    openvdb::io::File(argv[2]).write({grid});
    return 0;
}
EOF
    if ${CXX:-g++} -O2 -std=c++17 "$helper.cpp" -o "$helper" -lopenvdb -ltbb -lpthread >>"$LOG" 2>&1; then
        for v in "${VOLUMES[@]}"; do
            read -r name file eye at s m <<<"$v"
            "$helper" "$DATA_DIR/$file" "$OUT_DIR/${name}_dilated.vdb" | tee -a "$LOG"
        done
        for c in "${CASES[@]}"; do
            IFS='|' read -r name file res eye at s m <<<"$c"
            dil=$OUT_DIR/${name}_dilated.vdb
            vr_cmd "$dil" "$OUT_DIR/${name}_${res}_vdb_render_dilated.exr" "$res" "$eye" "$at" "$s"
            "${VR[@]}" >>"$LOG" 2>&1
            # vdbmarch with the exact field of view, from the dilated copy: must equal _fov.
            vm_cmd "$dil" "$OUT_DIR/${name}_${res}_vdbmarch_dilated.exr" "$res" "$eye" "$at" "$s" "$m"
            "${VM[@]}" --filter trilinear --fov "$VDB_RENDER_FOV" -q
        done
    else
        echo "  could not compile $helper.cpp (see $LOG): control b skipped"
    fi
fi

echo "load_after: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$META"
CASE_IDS=()
for c in "${CASES[@]}"; do
    IFS='|' read -r name file res eye at s m <<<"$c"
    CASE_IDS+=("${name}_$res")
done
"$PYTHON" "$ROOT/scripts/bench_compare.py" "$OUT_DIR" "${CASE_IDS[@]}"
