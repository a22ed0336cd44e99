#!/usr/bin/env bash
# Runs the measurements of docs/TOOLS.md: vdbmarch bench on Marschner-Lobb 41^3 and 128^3 and on
# one real file, and vdbmarch tune on one scene, writing tables (.txt, .csv, .json) into
# $OUT (default out/tools) and the pictures into docs/images/.
# The real file is looked up in $MC_DATA_DIR (default: the shared/ folder beside the
# repository, ../shared/data/real, as the tests find it).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-out/tools}
DATA=${MC_DATA_DIR:-../shared/data/real}
VDBMARCH=${VDBMARCH:-build/vdbmarch}
PYTHON=${PYTHON:-python3}
mkdir -p "$OUT" docs/images

# Marschner-Lobb: an opaque band around the iso-value 0.5, seen obliquely (25 degrees from
# above) through an orthographic frame that stays inside the cube: every ray enters through
# the top face, below the band's values, and is absorbed before it meets another face, so
# the cube's edges (where the grid's values drop to its zero background) never show.
ml="--scene marschner-lobb -t samples/tf_ml_band.txt --density-scale 1 --camera ortho --frame 0.9
    --translate 0,1.69,3.63 --lookat 0,0,0 --cutoff 1e-6 --reference-step 0.015625
    --steps 2,1,0.5,0.25,0.125"
for n in 41 128; do
    "$VDBMARCH" bench $ml --ml-size $n --res 192x192 --figure-step 0.25 --error-gain 10 \
        --csv "$OUT/bench_ml$n.csv" --json "$OUT/bench_ml$n.json" \
        --figure docs/images/bench_ml$n.png | tee "$OUT/bench_ml$n.txt"
    "$PYTHON" samples/plot_bench.py "$OUT/bench_ml$n.csv" docs/images/bench_ml${n}_plot.png \
        --title "Marschner-Lobb $n^3: error against run time"
done

# A real file: the C++ reference renderer with the same filter at step 0.125 is the reference.
mri="$DATA/mri_head_unc_brainsmall.vdb"
"$VDBMARCH" bench "$mri" --transfer mri --tf-range 0,1 --density-scale 0.5 --translate 0,0,190 \
    --res 128x128 --steps 2,1,0.5 --reference-step 0.125 --figure-step 0.5 --error-gain 20 \
    --csv "$OUT/bench_mri.csv" --json "$OUT/bench_mri.json" \
    --figure docs/images/bench_mri.png | tee "$OUT/bench_mri.txt"

# tune on the built-in cloud at 1280x720.
"$VDBMARCH" tune --scene cloud --res 1280x720 --bricks 8,16,32,64,128 --tiles 4,8,16 \
    --csv "$OUT/tune_cloud.csv" --json "$OUT/tune_cloud.json" \
    --write-config "$OUT/tune_cloud.cfg" | tee "$OUT/tune_cloud.txt"
"$PYTHON" samples/plot_tune.py "$OUT/tune_cloud.csv" docs/images/tune_cloud.png \
    --title "vdbmarch tune: built-in cloud, 1280x720"
