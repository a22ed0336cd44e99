#!/usr/bin/env python3
"""Out-of-core benchmarks (docs/BENCHMARKS.md), each printed as a Markdown table.

    scripts/bench_out_of_core.py overhead --grid FILE.vdb [--res 512x512] [--repeat 5]
        The same frame with the device budget at 1/8 of the frame's brick data against an
        unlimited budget, interleaved, median of --repeat: time ratio and bytes uploaded.
    scripts/bench_out_of_core.py rss --grid FILE.vdb --host-memory 16M [--res 256x256]
        Peak resident set of the whole process (GNU time and the renderer's own count)
        rendering FILE with and without a host budget.
    scripts/bench_out_of_core.py scaling [--sizes 64,128,256,512] [--res 512x512]
        Render time against the volume's size (dense Marschner-Lobb grids and sparse scenes
        written by mc_make_samples / built in) and against the image size; fitted exponents.

Uses build/vdbmarch and build/samples/mc_make_samples (or $VDBMARCH, $MC_MAKE_SAMPLES).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.environ.get("VDBMARCH", os.path.join(ROOT, "build", "vdbmarch"))
MAKE = os.environ.get("MC_MAKE_SAMPLES", os.path.join(ROOT, "build", "samples", "mc_make_samples"))


def render(args, tmp, timed=False):
    stats = os.path.join(tmp, "stats.json")
    cmd = [EXE, "render", "-o", os.path.join(tmp, "out.exr"), "--stats-json", stats,
           "--quiet"] + args
    rss = None
    if timed:
        cmd = ["/usr/bin/time", "-f", "%M"] + cmd
    p = subprocess.run(cmd, check=True, capture_output=True, text=True)
    if timed:
        rss = int(p.stderr.strip().splitlines()[-1]) * 1024
    with open(stats) as f:
        s = json.load(f)
    s["_time_rss"] = rss
    return s


def mib(b):
    return f"{b / 1048576:.1f}"


def fit_exponent(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = statistics.mean(lx), statistics.mean(ly)
    num = sum((a - mx) * (b - my) for a, b in zip(lx, ly))
    den = sum((a - mx) ** 2 for a in lx)
    return num / den if den else float("nan")


def overhead(a, tmp):
    base = [a.grid, "--res", a.res] + a.extra
    first = render(base, tmp)
    brick_bytes = first["bytes_uploaded"]
    budget = first["device_reserve_bytes"] + brick_bytes // 8
    limited = base + ["--device-memory", str(budget)]
    t_full, t_lim, up_lim, up_full = [], [], None, None
    for _ in range(a.repeat):
        s = render(base, tmp)
        t_full.append(s["render_seconds"])
        up_full = s
        s = render(limited, tmp)
        t_lim.append(s["render_seconds"])
        up_lim = s
    mf, ml = statistics.median(t_full), statistics.median(t_lim)
    print(f"{os.path.basename(a.grid)}, {a.res}, extra {' '.join(a.extra) or '-'}, median of "
          f"{a.repeat}, interleaved\n")
    print("| budget | pool slots | batches | render s | ratio | bricks uploaded | MiB uploaded |")
    print("|---|---|---|---|---|---|---|")
    for name, s, t in (("unlimited", up_full, mf), ("1/8 of the bricks", up_lim, ml)):
        print(f"| {name} ({mib(s['device_budget_bytes'])} MiB) | {s['pool_slots']} | "
              f"{s['batches']} | {t:.3f} | {t / mf:.2f} | {s['bricks_uploaded']} | "
              f"{mib(s['bytes_uploaded'])} |")


def rss(a, tmp):
    base = [a.grid, "--res", a.res] + a.extra
    size = os.path.getsize(a.grid)
    print(f"{os.path.basename(a.grid)} ({mib(size)} MiB on disk), {a.res}\n")
    print("| host budget | peak RSS (GNU time) MiB | peak_rss_bytes MiB | peak_host_bytes MiB | "
          "grid releases | render s |")
    print("|---|---|---|---|---|---|")
    for budget in (None, a.host_memory):
        args = base + (["--host-memory", budget] if budget else [])
        s = render(args, tmp, timed=True)
        print(f"| {budget or 'none'} | {mib(s['_time_rss'])} | {mib(s['peak_rss_bytes'])} | "
              f"{mib(s['peak_host_bytes'])} | {s['grid_releases']} | {s['render_seconds']:.2f} |")


def scaling(a, tmp):
    sizes = [int(x) for x in a.sizes.split(",")]
    rows = []
    for n in sizes:
        subprocess.run([MAKE, tmp, "--ml", str(n)], check=True, capture_output=True)
        path = os.path.join(tmp, f"marschner_lobb_{n}.vdb")
        times = [render([path, "--res", a.res] + a.extra, tmp)["render_seconds"]
                 for _ in range(a.repeat)]
        s = render([path, "--res", a.res] + a.extra, tmp)
        rows.append((n, statistics.median(times), s["samples"], s["bricks_rendered"]))
        os.remove(path)
    print(f"Dense Marschner-Lobb grids, {a.res}, median of {a.repeat}\n")
    print("| N^3 | render s | samples | bricks |")
    print("|---|---|---|---|")
    for n, t, smp, b in rows:
        print(f"| {n} | {t:.3f} | {smp} | {b} |")
    print(f"\nfitted exponent of time against N: "
          f"{fit_exponent([r[0] for r in rows], [r[1] for r in rows]):.2f}\n")

    rows = []
    for n in sizes + [sizes[-1] * 2]:
        subprocess.run([MAKE, tmp, "--ml", "2", "--sparse", str(n)], check=True,
                       capture_output=True)
        path = os.path.join(tmp, f"sparse_{n}.vdb")
        times = [render([path, "--res", a.res] + a.extra, tmp)["render_seconds"]
                 for _ in range(a.repeat)]
        s = render([path, "--res", a.res] + a.extra, tmp)
        rows.append((n, statistics.median(times), s["bricks_rendered"], s["bricks_culled_empty"]))
        os.remove(path)
    print(f"Sparse scenes (64 blobs and a few tiles in an N^3 box), {a.res}\n")
    print("| N | render s | bricks rendered | empty bricks left out |")
    print("|---|---|---|---|")
    for n, t, b, e in rows:
        print(f"| {n} | {t:.3f} | {b} | {e} |")
    print(f"\nfitted exponent of time against N: "
          f"{fit_exponent([r[0] for r in rows], [r[1] for r in rows]):.2f}\n")

    n = sizes[min(2, len(sizes) - 1)]
    subprocess.run([MAKE, tmp, "--ml", str(n)], check=True, capture_output=True)
    path = os.path.join(tmp, f"marschner_lobb_{n}.vdb")
    rows = []
    for side in (128, 256, 512, 1024):
        res = f"{side}x{side}"
        times = [render([path, "--res", res] + a.extra, tmp)["render_seconds"]
                 for _ in range(a.repeat)]
        rows.append((side * side, statistics.median(times)))
    print(f"Image size, Marschner-Lobb {n}^3\n")
    print("| pixels | render s |")
    print("|---|---|")
    for p, t in rows:
        print(f"| {p} | {t:.3f} |")
    print(f"\nfitted exponent of time against pixels: "
          f"{fit_exponent([r[0] for r in rows], [r[1] for r in rows]):.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["overhead", "rss", "scaling"])
    ap.add_argument("--grid", default="")
    ap.add_argument("--res", default="512x512")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--host-memory", default="16M")
    ap.add_argument("--sizes", default="64,128,256,512")
    a, extra = ap.parse_known_args()
    a.extra = [x for x in extra if x != "--"]  # more vdbmarch render options, after --
    with tempfile.TemporaryDirectory() as tmp:
        {"overhead": overhead, "rss": rss, "scaling": scaling}[a.what](a, tmp)


if __name__ == "__main__":
    sys.exit(main())
