#!/usr/bin/env bash
# Runs the stability and robustness tests (tests/stability_*_test.cpp,
# tests/cli_robustness_test.cpp) from ./build (or $BUILD_DIR) and prints the table of
# docs/STABILITY.md: case, expectation, result, plus the measured convergence order and the
# corrupt-file tally. Build first (scripts/build.sh). Exits non-zero when a case fails.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
for t in stability_values_test stability_render_cl_test stability_geometry_cl_test \
    cli_robustness_test; do
    if [ ! -x "$BUILD_DIR/tests/$t" ]; then
        echo "stability_report: $BUILD_DIR/tests/$t is missing (run scripts/build.sh)" >&2
        exit 2
    fi
    "$BUILD_DIR/tests/$t" --gtest_output=json:"$out/$t.json" > "$out/$t.txt" 2>&1 || status=1
done
python3 - "$out" <<'PY'
import json, os, re, sys
out = sys.argv[1]
# Test -> (case, expectation): the rows of docs/STABILITY.md.
rows = [
 ("VoxelPolicy.MapsEveryKindOfValue", "NaN, +-Inf, 1e38, denormal voxels",
  "NaN -> background, +-Inf and abs(v) > 1e37 -> +-1e37, denormal -> 0, others unchanged"),
 ("VoxelPolicy.BrickExtractionAppliesIt", "policy at brick extraction",
  "every extracted voxel finite and mapped; brick range flags the non-finite source"),
 ("VoxelPolicy.FiltersStayFiniteAtTheLimit", "taps of +-1e37, every filter + AO + shading",
  "finite colour and sigma (float, as on the device)"),
 ("VoxelPolicy.ShadingOfHugeGradientsHasAFiniteDirection", "gradient of 2e36 (square overflows)",
  "normal still exact: n.l = 1, colour 1 +- 1e-5"),
 ("TransferFunction.InfiniteExtinctionIsCappedAndFinite", "TF with infinite / zero extinction",
  "table finite, sigma capped at 1e30; zero TF: sigma 0 everywhere"),
 ("CatmullRom.OvershootNextToAStepEdgeClampsIntoTheTransferDomain", "Catmull-Rom overshoot at a step",
  "overshoot exists (< -0.05, > 1.05) and looks up exactly the TF's end entries"),
 ("StepLimits.ZeroNegativeAndTinyAreRefusedLargeIsAcceptedWithAWarning", "--step 0, <0, 1e-4, 2e6 / > 8",
  "refused naming --step and 0.001 to 1e+06; > 8 voxels accepted with one warning"),
 ("TransferRange.NonFiniteVoxelsDoNotStretchThePresetRange", "preset range with Inf/NaN voxels",
  "range from the finite values; values > 1e37 clamp like the voxels"),
 ("StabilityRender.StiffExtinctionFrom1em8To1e6PerStepAndInfinite", "optical depth per step 1e-8 ... 1e6, infinite",
  "alpha = 1 - exp(-tau) analytic to 2e-6 relative, colour <= emission * alpha, 3 kernel paths"),
 ("StabilityRender.ImageConvergesAsTheStepShrinks", "step 1, 1/2, 1/4, 1/8 vs reference at 1/64",
  "mean error decreases, observed order >= 1.5 (printed below)"),
 ("StabilityRender.CatmullRomOvershootAtAnEdgeStaysInTheTransferDomain", "overshoot on the device",
  "finite, bounded, device = reference to 2e-4"),
 ("StabilityRender.NaNInfDenormalAndHugeVoxelsFollowThePolicy", "NaN/Inf/denormal/1e38 voxels, 7 filters",
  "no NaN pixel; image bit-identical to the grid holding the policy's value; device = reference to 5e-4"),
 ("StabilityRender.InfiniteVoxelsWithTheDensityPresetAreOpaque", "+Inf box, density preset",
  "every pixel through it has alpha exactly 1"),
 ("StabilityRender.ZeroExtinctionIsTransparentAndCulled", "TF with zero extinction",
  "all pixels exactly 0, every brick culled"),
 ("StabilityGeometry.VolumeTranslatedBy2To30RendersTheSame", "volume translated by ~2^30 voxels",
  "image equals the untranslated one to 1e-5; device = reference to 2e-4"),
 ("StabilityGeometry.NonUniformRotatedTransformKeepsIndexSpaceOpticalDepth", "voxels 1 x 1.5 x 2.5, rotated",
  "slab alpha analytic to 3e-6; textured volume: device = reference to 2e-4"),
 ("StabilityGeometry.GrazingRaysOnBrickFacesAndEdges", "rays inside brick faces and along edges",
  "every pixel alpha = 1 - exp(-sigma L) (head-on and tilted 30 deg) to 3e-6"),
 ("StabilityGeometry.EyeInsideTheVolumeAndNearPlaneThroughBricks", "eye inside a brick / on a corner; near plane cuts bricks",
  "centre ray alpha analytic to 3e-6; device = reference to 2e-4"),
 ("StabilityGeometry.ImagesOf1x1And16384x16", "1x1 and 16384x16 images, single-voxel grid",
  "1x1: alpha = 1 - exp(-sigma); 16384x16 and voxel: device = reference to 2e-4"),
 ("StabilityGeometry.EmptyAndTilesOnlyGrids", "empty grid; grid of tiles only (no leaves)",
  "empty: all 0; tiles: alpha = 1 - exp(-1.28) to 3e-6"),
 ("CliRobustness.TruncatedAndBitFlippedFilesFailCleanlyOrRender", "truncated and bit-flipped .vdb (CLI)",
  "exit 0 (finite image) or 2 with a short message; no signal, no hang; old output kept"),
 ("CliRobustness.WrongGridTypesAndFilesWithoutGrids", "vec3s / int32 grids, file without grids",
  "exit 2 naming the type or 'no float grid'"),
 ("CliRobustness.StepLimits", "--step 0, -1, 1e-5, 2e6, 50 (CLI)",
  "exit 2 naming --step and the range; 50: exit 0 and a warning"),
]
results = {}
for f in os.listdir(out):
    if not f.endswith(".json"):
        continue
    data = json.load(open(os.path.join(out, f)))
    for suite in data.get("testsuites", []):
        for t in suite.get("testsuite", []):
            name = suite["name"] + "." + t["name"]
            if t.get("result") == "SKIPPED" or t.get("status") == "NOTRUN":
                results[name] = "skipped"
            else:
                results[name] = "FAIL" if t.get("failures") else "pass"
print("| case | expectation | result |")
print("|---|---|---|")
for test, case, expect in rows:
    print(f"| {case} | {expect} | {results.get(test, 'not run')} |")
unlisted = sorted(set(results) - {r[0] for r in rows})
for name in unlisted:
    print(f"| {name} | (see the test) | {results[name]} |")
print()
for f in sorted(os.listdir(out)):
    if f.endswith(".txt"):
        for line in open(os.path.join(out, f)):
            if re.match(r"^(step |info: |render: )", line):
                print("    " + line.rstrip())
PY
exit $status
