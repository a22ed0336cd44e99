#!/usr/bin/env python3
"""Kernel paths side by side: for each filter, direct, lockstep and march on the same device in
one run, interleaved, median of --repeat runs. Reports the median kernel time, the ratios to
direct, the global voxel reads counted on the device and their ratio, and nanoseconds per
sample per compute unit.

    scripts/bench_paths.py --grid FILE.vdb [--res 512x512] [--filters trilinear,catmull-rom]
        [--repeat 5] [--device N] [-- extra vdbmarch render options]

Uses build/vdbmarch (or $VDBMARCH) and its --stats-json output; prints a Markdown table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ALL_FILTERS = ["trilinear", "catmull-rom", "bspline", "gradient", "filtered-gradient",
               "bilateral", "ambient-occlusion"]
PATHS = ["direct", "lockstep", "march"]


def run(exe, grid, res, filt, path, device, extra, stats_path):
    cmd = [exe, "render", "-o", os.path.join(os.path.dirname(stats_path), "bench.exr"),
           "--res", res, "--filter", filt, "--path", path, "--stats-json", stats_path,
           "--quiet"] + extra
    if grid:
        cmd.insert(2, grid)
    if device:
        cmd += ["--device", device]
    subprocess.run(cmd, check=True)
    with open(stats_path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", default="", help="input .vdb (default: the built-in scene)")
    ap.add_argument("--res", default="512x512")
    ap.add_argument("--filters", default=",".join(ALL_FILTERS))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--device", default="")
    ap.add_argument("--compute-units", type=int, default=0,
                    help="for ns per sample per unit (default: from vdbmarch info --devices)")
    ap.add_argument("extra", nargs="*", help="more vdbmarch render options (after --)")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    exe = os.environ.get("VDBMARCH", os.path.join(root, "build", "vdbmarch"))
    units = a.compute_units
    if units == 0:
        info = subprocess.run([exe, "info", "--devices"], capture_output=True, text=True).stdout
        units = 1
        for line in info.splitlines():
            if "compute units" in line:
                units = int(line.split("compute units")[0].split(",")[-1])
                break
    print(f"grid {a.grid or 'built-in'}, {a.res}, median of {a.repeat}, {units} compute units\n")
    print("| filter | direct ms | lockstep ms | march ms | direct/lockstep | direct/march "
          "| reads direct/march | ns/sample/unit (direct, lockstep, march) | tiles fallback |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "stats.json")
        for filt in a.filters.split(","):
            times = {p: [] for p in PATHS}
            last = {}
            for _ in range(a.repeat):
                for p in PATHS:  # interleaved, so drifts of a shared machine hit all paths
                    s = run(exe, a.grid, a.res, filt, p, a.device, a.extra, stats)
                    times[p].append(s["kernel_seconds"])
                    last[p] = s
            med = {p: statistics.median(times[p]) for p in PATHS}
            ns = [med[p] * units / max(last[p]["samples"], 1) * 1e9 for p in PATHS]
            reads = last["direct"]["global_voxel_reads"] / max(last["march"]["global_voxel_reads"], 1)
            print(f"| {filt} | {med['direct'] * 1e3:.0f} | {med['lockstep'] * 1e3:.0f} | "
                  f"{med['march'] * 1e3:.0f} | {med['direct'] / med['lockstep']:.2f} | "
                  f"{med['direct'] / med['march']:.2f} | {reads:.1f}x | "
                  f"{ns[0]:.1f}, {ns[1]:.1f}, {ns[2]:.1f} | {last['march']['tiles_fallback']} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
