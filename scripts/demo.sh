#!/usr/bin/env bash
# Quick start, first command: sets up, builds and renders the built-in scene.
# Writes out/demo.exr and out/demo.png; extra arguments go to `vdbmarch render`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
mkdir -p out
BUILD_DIR=${BUILD_DIR:-build}
"$BUILD_DIR/vdbmarch" render -o out/demo.exr --stats "$@"
"$BUILD_DIR/vdbmarch" render -o out/demo.png --quiet "$@"
echo "demo: wrote out/demo.exr and out/demo.png"
