#!/usr/bin/env python3
"""Plots a `vdbmarch tune --csv` file: median frame time against brick size, one line per tile
size (and per path and step when the sweep had several), with min..max error bars; hollow
markers are configurations the early-stop rule ran once.

usage: plot_tune.py TUNE.csv OUT.png [--title TEXT]
Needs matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""
import argparse
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--title", default="vdbmarch tune")
    args = ap.parse_args()

    lines = defaultdict(list)  # (path, step, tile) -> [(brick, median, min, max)]
    with open(args.csv, newline="") as f:
        for row in csv.DictReader(f):
            if row["outcome"] == "skipped":
                continue
            key = (row["path"], row["step"], int(row["tile"]))
            lines[key].append((int(row["brick"]), float(row["median_s"]),
                               float(row["min_s"]), float(row["max_s"]),
                               row["outcome"] == "stopped-early"))
    if not lines:
        sys.exit("plot_tune: no measured configuration in " + args.csv)
    paths = {k[0] for k in lines}
    steps = {k[1] for k in lines}

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=100)
    for key in sorted(lines):
        path, step, tile = key
        pts = sorted(lines[key])
        label = "tile %d" % tile
        if len(paths) > 1:
            label = path + ", " + label
        if len(steps) > 1:
            label += ", step " + step
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
        line = ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=label)
        colour = line[0].get_color()
        # Configurations stopped early ran once: hollow markers.
        early = [p for p in pts if p[4]]
        if early:
            ax.plot([p[0] for p in early], [p[1] for p in early], linestyle="none",
                    marker="o", markerfacecolor="white", markeredgecolor=colour,
                    color=colour, zorder=3)
    ax.set_xscale("log", base=2)
    ax.set_xticks(sorted({b for v in lines.values() for b, *_ in v}))
    ax.get_xaxis().set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.set_xlabel("brick core edge (voxels)")
    ax.set_ylabel("median frame time (s)")
    ax.set_title(args.title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(args.png)


if __name__ == "__main__":
    main()
