#!/usr/bin/env bash
# Quick start, first command: sets up, builds and renders the built-in scene (a noise cloud,
# shaded with gradients) once, to out/demo.exr and out/demo.png. Extra arguments go to
# `vdbmarch render`, e.g. ./scripts/demo.sh --scene marschner-lobb --filter catmull-rom
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
mkdir -p out
BUILD_DIR=${BUILD_DIR:-build}
args=(--res 960x540 --filter gradient --transfer heat --density-scale 0.3 "$@")
# One render, both images (written at the same time).
"$BUILD_DIR/vdbmarch" render -o out/demo.exr -o out/demo.png --stats "${args[@]}"
echo "demo: wrote out/demo.exr and out/demo.png"
