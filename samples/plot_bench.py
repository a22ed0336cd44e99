#!/usr/bin/env python3
"""Plots a `vdbmarch bench --csv` file: colour RMSE against median run time, one line per
filter through its steps (labelled), one panel per path.

usage: plot_bench.py BENCH.csv OUT.png [--title TEXT]
Needs matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""
import argparse
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--title", default="vdbmarch bench")
    args = ap.parse_args()

    runs = defaultdict(lambda: defaultdict(list))  # path -> filter -> [(time, rmse, step)]
    with open(args.csv, newline="") as f:
        for row in csv.DictReader(f):
            runs[row["path"]][row["filter"]].append(
                (float(row["median_s"]), float(row["rmse"]), row["step"]))
    if not runs:
        sys.exit("plot_bench: no rows in " + args.csv)
    paths = list(runs)
    fig, axes = plt.subplots(1, len(paths), figsize=(4.2 * len(paths), 3.8), dpi=100,
                             sharey=True, squeeze=False)
    for ax, path in zip(axes[0], paths):
        for filt, pts in runs[path].items():
            pts.sort(key=lambda p: -float(p[2]))  # coarse to fine step
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=filt)
            for t, e, step in pts:
                ax.annotate(step, (t, e), textcoords="offset points", xytext=(3, 3),
                            fontsize="x-small")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("median run time (s)")
        ax.set_title(path)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("colour RMSE against the reference")
    axes[0][0].legend(fontsize="small")
    fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.png)


if __name__ == "__main__":
    main()
