#!/usr/bin/env python3
"""Sort-last rendering over MPI (docs/BENCHMARKS.md, "Several processes"), as Markdown tables.

    scripts/bench_mpi.py [--ranks 1,2,4] [--res 1920x1080] [--repeat 3] [--fog-dim 512]
                         [--host-memory SIZE] [--data DIR]

For the CT head of the shared data and a fog sphere made with vdb_tool (-sphere dim=N
-ls2fog, written once to a temporary folder), renders one frame with `mpirun -n R` for each
rank count (R = 1 runs the plain program) and prints per rank count the median over --repeat
of: the slowest rank's render time and total time, compositing time, bytes each rank sent,
load imbalance (slowest rank's render time over the mean, and the same for bricks rendered),
and the largest peak host bytes and peak RSS of a rank. Then a row per rank of the last run.

Needs a quiet machine for the times: run it alone. Uses build/vdbmarch ($VDBMARCH), mpirun
($MPIRUN) and vdb_tool ($VDB_TOOL).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.environ.get("VDBMARCH", os.path.join(ROOT, "build", "vdbmarch"))
MPIRUN = os.environ.get("MPIRUN", "mpirun")
VDB_TOOL = os.environ.get("VDB_TOOL", "vdb_tool")

CT_VIEW = ["--transfer", "ct", "--tf-range", "0,1", "--filter", "gradient", "--density-scale",
           "0.5", "--translate", "0,-420,0", "--lookat", "0,0,0", "--up", "0,0,1"]
FOG_VIEW = ["--transfer", "density", "--tf-range", "0,1", "--density-scale", "0.05",
            "--rotate", "-20,30,0"]


def run(ranks, args, tmp):
    stats = os.path.join(tmp, "stats.json")
    cmd = [EXE, "render"] + args + ["-q", "-o", os.path.join(tmp, "out.exr"),
                                    "--stats-json", stats]
    if ranks > 1:
        cmd = [MPIRUN, "--oversubscribe", "-n", str(ranks)] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    subprocess.run(cmd, check=True, env=env)
    with open(stats) as f:
        return json.load(f)


def summary(j):
    ranks = j.get("ranks", [j])
    mpi = j.get("mpi", {})
    return {
        "render_s": max(r["render_seconds"] for r in ranks),
        "total_s": j["total_seconds"],
        "composite_s": mpi.get("composite_seconds", 0.0),
        "sent_mib": mpi.get("composite_bytes_sent_per_rank", 0) / 2**20,
        "imbalance": mpi.get("load_imbalance", 1.0),
        "imbalance_bricks": mpi.get("load_imbalance_bricks", 1.0),
        "peak_host_mib": max(r["peak_host_bytes"] for r in ranks) / 2**20,
        "peak_rss_mib": max(r["peak_rss_bytes"] for r in ranks) / 2**20,
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--ranks", default="1,2,4")
    p.add_argument("--res", default="1920x1080")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--fog-dim", type=int, default=512)
    p.add_argument("--host-memory", default="")
    p.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "real"))
    a = p.parse_args()
    ranks = [int(r) for r in a.ranks.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        fog = os.path.join(tmp, "fog.vdb")
        subprocess.run([VDB_TOOL, "-sphere", f"dim={a.fog_dim}", "-ls2fog", "-write", fog],
                       check=True, stdout=subprocess.DEVNULL)
        scenes = [("CT head", [os.path.join(a.data, "ct_head_invesalius_cranium.vdb")] + CT_VIEW),
                  (f"fog sphere {a.fog_dim}^3", [fog] + FOG_VIEW)]
        common = ["--res", a.res] + (["--host-memory", a.host_memory] if a.host_memory else [])
        for name, args in scenes:
            print(f"\n### {name}, {a.res}\n")
            print("| ranks | render s (slowest) | total s | compositing s | MiB sent a rank | "
                  "imbalance (time) | imbalance (bricks) | peak host MiB | peak RSS MiB |")
            print("|---|---|---|---|---|---|---|---|---|")
            last = {}
            for r in ranks:
                runs = [summary(run(r, args + common, tmp)) for _ in range(a.repeat)]
                m = {k: statistics.median(x[k] for x in runs) for k in runs[0]}
                print(f"| {r} | {m['render_s']:.3f} | {m['total_s']:.3f} | {m['composite_s']:.3f} | "
                      f"{m['sent_mib']:.1f} | {m['imbalance']:.2f} | {m['imbalance_bricks']:.2f} | "
                      f"{m['peak_host_mib']:.1f} | {m['peak_rss_mib']:.0f} |")
                last[r] = run(r, args + common, tmp)
            r = max(ranks)
            print(f"\nPer rank, {r} ranks (one run):\n")
            print("| rank | domain bricks | rendered | samples | brick s | kernel s | render s | "
                  "compositing s | peak host MiB |")
            print("|---|---|---|---|---|---|---|---|---|")
            for i, x in enumerate(last[r].get("ranks", [last[r]])):
                print(f"| {i} | {x.get('domain_bricks', x['bricks_total'])} | "
                      f"{x['bricks_rendered']} | {x['samples']} | {x['brick_seconds']:.3f} | "
                      f"{x['kernel_seconds']:.3f} | {x['render_seconds']:.3f} | "
                      f"{x.get('composite_seconds', 0.0):.3f} | "
                      f"{x['peak_host_bytes'] / 2**20:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
