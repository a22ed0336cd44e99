#!/usr/bin/env bash
# The kernel-path matrix of docs/BENCHMARKS.md (issue 3): direct, lockstep and march for
# trilinear, Catmull-Rom and B-spline on the CT head of the shared data and on Marschner-Lobb
# grids of 256^3 and 512^3 (made with mc_make_samples when missing), at 512x512 and 1920x1080,
# plus the 512^3 grid with the camera moved in to one voxel a pixel at its centre; then the
# comparison with vdb_render at 1920x1080. One Markdown table a case in OUT_DIR, each headed by
# the time and load average. About 35 minutes on 2 cores.
#
# Usage: scripts/bench_matrix.sh [OUT_DIR]    (default out/bench_matrix; needs a Release build)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/bench_matrix}
DATA=../shared/data/real
BUILD=${BUILD_DIR:-build}
mkdir -p "$OUT"
[ -f out/big/marschner_lobb_256.vdb ] || "$BUILD"/samples/mc_make_samples out/big --ml 256
[ -f out/big512/marschner_lobb_512.vdb ] || "$BUILD"/samples/mc_make_samples out/big512 --ml 512

FILTERS=trilinear,catmull-rom,bspline
CT_CAMERA=(-- --translate "0,0,420" --lookat "0,0,0" --density-scale 0.02)
log() { echo "== $* $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"; }
# case name, repetitions, then bench_paths.py arguments
run() {
    local name=$1 reps=$2
    shift 2
    { log "$name"; scripts/bench_paths.py --filters "$FILTERS" --repeat "$reps" "$@"; log end; } \
        > "$OUT/$name.md" 2>&1
}

run ct512 5 --grid "$DATA/ct_head_invesalius_cranium.vdb" --res 512x512 "${CT_CAMERA[@]}"
run ct1080 3 --grid "$DATA/ct_head_invesalius_cranium.vdb" --res 1920x1080 "${CT_CAMERA[@]}"
for n in 256 512; do
    dir=out/big; [ $n = 512 ] && dir=out/big512
    run "ml${n}_512x512" 5 --grid "$dir/marschner_lobb_$n.vdb" --res 512x512
    run "ml${n}_1920x1080" 3 --grid "$dir/marschner_lobb_$n.vdb" --res 1920x1080
done
run ml512_512x512_near 5 --grid out/big512/marschner_lobb_512.vdb --res 512x512 -- \
    --translate "0,0,2.43"
{ log vdb_render
  SIZES=1920x1080 CONTROLS=0 REPS=5 OUT_DIR="$OUT/vs_vdb_render" scripts/bench_vs_vdb_render.sh
  log end; } > "$OUT/vs_vdb_render.log" 2>&1
log "done"
