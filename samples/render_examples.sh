#!/usr/bin/env bash
# Renders example images of every .vdb file in the real data folder and of the built-in
# synthetic scenes, in the render modes that suit each, into out/examples/ (a PNG preview and
# an EXR with depth of each).
#
# Usage:  samples/render_examples.sh [DATA_DIR]      (from anywhere inside the repository)
# Environment:
#   DATA_DIR   folder with the .vdb files (default: the argument, else ../shared/data/real
#              beside the repository)
#   OUT_DIR    where the images go (default: out/examples)
#   BUILD_DIR  build folder holding vdbmarch (default: build)
#   VDBMARCH   vdbmarch executable (default: $BUILD_DIR/vdbmarch)
#   RES        image size (default: 512x512)
#   EXTRA      extra options for every render (e.g. "--device 1")
#
# Files of the data folder that the script knows (the shared data set's README describes them)
# get camera, transfer function and modes chosen for them; any other .vdb file is rendered with
# the default camera, which frames the volume, in its default mode.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
DATA_DIR="${DATA_DIR:-${1:-../shared/data/real}}"
OUT_DIR="${OUT_DIR:-out/examples}"
BUILD_DIR="${BUILD_DIR:-build}"
VDBMARCH="${VDBMARCH:-$BUILD_DIR/vdbmarch}"
RES="${RES:-512x512}"
EXTRA="${EXTRA:-}"

if [[ ! -x "$VDBMARCH" ]]; then
    echo "render_examples: no vdbmarch at '$VDBMARCH' (build first: scripts/build.sh)" >&2
    exit 2
fi
mkdir -p "$OUT_DIR"

# render NAME ARGS...: one PNG preview and one EXR (RGBA + depth Z) of the same frame.
render() {
    local name="$1"
    shift
    echo "  $name"
    # shellcheck disable=SC2086
    "$VDBMARCH" render "$@" --res "$RES" -q -o "$OUT_DIR/$name.exr" $EXTRA
    # shellcheck disable=SC2086
    "$VDBMARCH" render "$@" --res "$RES" -q -o "$OUT_DIR/$name.png" $EXTRA
}

echo "synthetic scenes -> $OUT_DIR"
render cloud_dvr --scene cloud --filter gradient --transfer heat
render cloud_mip --scene cloud --mode mip --transfer heat
render cloud_iso --scene cloud --mode iso --isovalue 0.35 --filter filtered-gradient \
    --transfer heat
render sphere_dvr --scene sphere --density-scale 0.05
render marschner_lobb_iso --scene marschner-lobb --mode iso --isovalue 0.5 --filter catmull-rom
render sparse_dvr --scene sparse --transfer heat --density-scale 0.5
for shader in phong diffuse matte normal position; do
    render "levelset_$shader" --scene levelset --shader "$shader"
done

if [[ ! -d "$DATA_DIR" ]]; then
    echo "render_examples: no data folder '$DATA_DIR' (give it as the argument or DATA_DIR);" \
        "rendered the synthetic scenes only" >&2
    exit 0
fi

echo "files of $DATA_DIR -> $OUT_DIR"
shopt -s nullglob
for file in "$DATA_DIR"/*.vdb; do
    base="$(basename "$file" .vdb)"
    case "$base" in
        ct_head_invesalius_cranium)
            side=(--translate 0,-420,0 --lookat 0,0,0 --up 0,0,1)
            render "${base}_dvr" "$file" "${side[@]}" --transfer ct --tf-range 0,1 \
                --filter gradient --density-scale 0.5
            render "${base}_mip" "$file" "${side[@]}" --mode mip --transfer heat --tf-range 0,1
            render "${base}_bone" "$file" "${side[@]}" --mode iso --isovalue 0.45 \
                --filter filtered-gradient
            render "${base}_skin" "$file" "${side[@]}" --mode iso --isovalue 0.25 \
                --filter filtered-gradient --shader diffuse
            ;;
        mri_brain_colin27_ch2bet)
            top=(--translate 0,0,380 --lookat 0,0,0)
            render "${base}_dvr" "$file" "${top[@]}" --transfer mri --tf-range 0.3,1 \
                --filter gradient --density-scale 0.3
            render "${base}_mip" "$file" "${top[@]}" --mode mip --transfer heat --tf-range 0,1
            render "${base}_cortex" "$file" "${top[@]}" --mode iso --isovalue 0.5 \
                --filter filtered-gradient
            ;;
        mri_head_unc_brainsmall)
            side=(--translate 0,-260,0 --lookat 0,0,0 --up 0,0,1)
            render "${base}_dvr" "$file" "${side[@]}" --transfer mri --tf-range 0.1,0.7 \
                --filter gradient --density-scale 0.3
            render "${base}_skin" "$file" "${side[@]}" --mode iso --isovalue 0.2 \
                --filter filtered-gradient --shader diffuse
            ;;
        smoke_houdini_gaffer)
            view=(--translate -7,40,230 --lookat -7,40,0)
            render "${base}_dvr" "$file" "${view[@]}" --tf-range 0,1.5 --density-scale 0.5
            render "${base}_mip" "$file" "${view[@]}" --mode mip --transfer heat --tf-range 0,1.5
            ;;
        smoke_blender_openusd_000003)
            view=(--translate 3.3,-32,7.5 --lookat 3.3,3.3,7.5 --up 0,0,1)
            render "${base}_dvr" "$file" "${view[@]}" --tf-range 0,1 --density-scale 0.5
            render "${base}_iso" "$file" "${view[@]}" --mode iso --isovalue 0.3 \
                --filter gradient --transfer heat
            ;;
        *)
            render "$base" "$file"
            ;;
    esac
done
echo "done: $(find "$OUT_DIR" -name '*.png' | wc -l) PNG previews in $OUT_DIR"
