#!/usr/bin/env python3
"""Two vdbmarch binaries side by side: for each filter (and path), the same frame rendered by
BEFORE and AFTER in turn, interleaved in alternating order, median of --repeat runs. Reports the medians of the
frame's wall time (render_seconds less build_seconds, so that a program cache warming up does not
count) and of the kernel time, and AFTER / BEFORE for both: for a change that must not make any
filter slower. With --whole-process the first pair of columns is the whole process instead (its
wall time, start to exit, build included), and two more pairs split what is not the kernels:
the frame less its kernels and read-back (render_seconds - kernel_seconds - read_seconds: the
program, the bricks before the first launch, the gaps between launches), and what is outside
the frame and the image write (process start, reading the grid, the device, exit): for a change
to what runs around the kernels.

    scripts/bench_builds.py BEFORE AFTER --grid FILE.vdb [--res 512x512]
        [--filters trilinear,catmull-rom] [--paths march] [--repeat 5] [--whole-process]
        [-- extra render options]

Prints a Markdown table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ALL_FILTERS = ["trilinear", "catmull-rom", "bspline", "gradient", "filtered-gradient",
               "bilateral", "ambient-occlusion"]


def run(exe, grid, res, filt, path, extra, out_dir, whole):
    stats = os.path.join(out_dir, "stats.json")
    cmd = [exe, "render", "-o", os.path.join(out_dir, "bench.exr"), "--res", res,
           "--filter", filt, "--stats-json", stats, "--quiet"] + extra
    if path:
        cmd += ["--path", path]
    if grid:
        cmd.insert(2, grid)
    start = time.monotonic()
    subprocess.run(cmd, check=True, env=dict(os.environ, VDBMARCH_TUNED_PATHS=""))
    wall = time.monotonic() - start
    with open(stats) as f:
        s = json.load(f)
    frame = s["render_seconds"]
    return [wall if whole else frame - s["build_seconds"], s["kernel_seconds"],
            frame - s["kernel_seconds"] - s["read_seconds"], wall - frame - s["write_seconds"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--grid", default="", help="input .vdb (default: the built-in scene)")
    ap.add_argument("--res", default="512x512")
    ap.add_argument("--filters", default=",".join(ALL_FILTERS))
    ap.add_argument("--paths", default="", help="comma-separated; default: auto")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--whole-process", action="store_true",
                    help="time the whole process, not the frame less the build")
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    a = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    a.extra = extra
    paths = a.paths.split(",") if a.paths else [""]
    print(f"grid {a.grid or 'built-in'}, {a.res}, median of {a.repeat}, interleaved\n")
    what = "process" if a.whole_process else "frame"
    columns = 4 if a.whole_process else 2
    head = [f"{what} ms", "kernel ms", "frame less kernels ms", "outside the frame ms"][:columns]
    print("| filter | path | " + " | ".join(f"before {h} | after {h} | after/before" for h in head)
          + " |")
    print("|---|---|" + "---|---|---|" * columns)
    with tempfile.TemporaryDirectory() as tmp:
        for filt in a.filters.split(","):
            for path in paths:
                times = {"before": [], "after": []}
                # One untimed run each: the OpenCL implementation's own caches warm up.
                for exe in (a.before, a.after):
                    run(exe, a.grid, a.res, filt, path, a.extra, tmp, a.whole_process)
                # The order alternates (ABBA...): the second of two runs in a row was measured
                # systematically faster or slower than the first.
                pair = (("before", a.before), ("after", a.after))
                for rep in range(a.repeat):
                    for name, exe in (pair if rep % 2 == 0 else pair[::-1]):
                        times[name].append(
                            run(exe, a.grid, a.res, filt, path, a.extra, tmp, a.whole_process))
                med = {k: [1000 * statistics.median(t[i] for t in v) for i in range(columns)]
                       for k, v in times.items()}
                b, f = med["before"], med["after"]
                cells = [f"{b[i]:.0f} | {f[i]:.0f} | {f[i] / b[i]:.3f}" for i in range(columns)]
                print(f"| {filt} | {path or 'auto'} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
