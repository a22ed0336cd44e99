#!/usr/bin/env python3
"""Summarises a run of scripts/bench_vs_vdb_render.sh: timing medians and alpha differences.

Usage: bench_compare.py OUT_DIR [CASE...]   (CASE: e.g. ct_512x512, as named by the shell script)

Reads OUT_DIR/runs.tsv (one line a timed run), OUT_DIR/meta.txt, the --stats-json files and the
EXR images the shell script wrote; prints the results as Markdown and writes them to
OUT_DIR/results.md. For each case it also writes OUT_DIR/CASE_alpha.png: vdb_render's alpha,
vdbmarch's alpha and their signed difference (red: vdbmarch more opaque, blue: less; full
intensity at the largest absolute difference of that case).

Needs numpy and OpenImageIO's Python module (Debian: python3-numpy python3-openimageio).
"""

import csv
import json
import os
import statistics
import sys

import numpy as np
import OpenImageIO as oiio

PHASES = ["open", "brick", "build", "upload", "kernel", "read", "write"]


def read_alpha(path):
    buf = oiio.ImageBuf(path)
    if buf.has_error:
        raise SystemExit(f"bench_compare: cannot read {path}: {buf.geterror()}")
    names = list(buf.spec().channelnames)
    if "A" not in names:
        raise SystemExit(f"bench_compare: {path} has no A channel ({names})")
    pixels = buf.get_pixels(oiio.FLOAT)
    return pixels[:, :, names.index("A")].astype(np.float64)


def alpha_stats(ref, test):
    """Differences of test against ref (vdb_render's alpha as ref)."""
    if ref.shape != test.shape:
        raise SystemExit(f"bench_compare: image sizes differ: {ref.shape} vs {test.shape}")
    d = test - ref
    a = np.abs(d)
    covered = (ref > 0) | (test > 0)
    iy, ix = np.unravel_index(np.argmax(a), a.shape)
    return {
        "max": float(a.max()),
        "mean": float(a.mean()),
        "mean_covered": float(a[covered].mean()) if covered.any() else 0.0,
        "signed": float(d[covered].mean()) if covered.any() else 0.0,
        "p999": float(np.percentile(a, 99.9)),
        "at": (int(ix), int(iy)),
    }


def centroid(alpha):
    w = alpha.sum()
    ys, xs = np.indices(alpha.shape)
    return (float((xs * alpha).sum() / w), float((ys * alpha).sum() / w)) if w > 0 else (0, 0)


def best_alignment(ref, test, reach=2):
    """The integer shift (and flip) of test that best matches ref, by mean |difference|."""
    best = None
    h, w = ref.shape
    r = reach
    core = ref[r:h - r, r:w - r]
    for flip_name, img in (("none", test), ("vertical", test[::-1, :]),
                           ("horizontal", test[:, ::-1])):
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                shifted = img[r + dy:h - r + dy, r + dx:w - r + dx]
                err = float(np.abs(shifted - core).mean())
                if best is None or err < best[0]:
                    best = (err, flip_name, dx, dy)
    return best


def write_preview(path, ref, test):
    d = test - ref
    scale = np.abs(d).max()
    scale = scale if scale > 0 else 1.0
    h, w = ref.shape
    diff = np.zeros((h, w, 3))
    diff[:, :, 0] = np.clip(d / scale, 0, 1)
    diff[:, :, 2] = np.clip(-d / scale, 0, 1)
    grey = lambda a: np.repeat(np.clip(a, 0, 1)[:, :, None], 3, axis=2)
    img = np.concatenate([grey(ref), grey(test), diff], axis=1)
    if h > 600:  # halve large frames (2x2 box average) to keep the preview small
        hh, ww = (img.shape[0] // 2) * 2, (img.shape[1] // 2) * 2
        img = img[:hh, :ww].reshape(hh // 2, 2, ww // 2, 2, 3).mean(axis=(1, 3))
    buf = oiio.ImageBuf(oiio.ImageSpec(img.shape[1], img.shape[0], 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(img, dtype=np.float32))
    if not buf.write(path, oiio.UINT8):
        raise SystemExit(f"bench_compare: cannot write {path}: {buf.geterror()}")


def med(values):
    return statistics.median(values) if values else float("nan")


def side_by_side(out, select, cases):
    """Wall and CPU time of both tools, side by side."""
    out("## Wall time, side by side (median of interleaved runs, seconds)")
    out("")
    out("| case | vdb_render wall | vdbmarch wall | ratio vdb_render / vdbmarch | "
        "median of per-run ratios | vdb_render CPU | vdbmarch CPU | vdb_render wall range | "
        "vdbmarch wall range |")
    out("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for case in cases:
        vr, vm = select("main", case, "vdb_render"), select("main", case, "vdbmarch")
        if not vr or not vm:
            continue
        vr_wall = {r["rep"]: float(r["wall_s"]) for r in vr}
        vm_wall = {r["rep"]: float(r["wall_s"]) for r in vm}
        paired = [vr_wall[k] / vm_wall[k] for k in vr_wall if k in vm_wall and vm_wall[k] > 0]
        a, b = med(list(vr_wall.values())), med(list(vm_wall.values()))
        out(f"| {case} | {a:.2f} | {b:.2f} | {a / b:.2f} | {med(paired):.2f} | "
            f"{med([float(r['cpu_s']) for r in vr]):.2f} | "
            f"{med([float(r['cpu_s']) for r in vm]):.2f} | {spread(vr_wall.values())} | "
            f"{spread(vm_wall.values())} |")
    out("")


def spread(values):
    values = list(values)
    return f"{min(values):.2f} - {max(values):.2f}"


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    out_dir, cases = sys.argv[1], sys.argv[2:]
    runs = list(csv.DictReader(open(os.path.join(out_dir, "runs.tsv")), delimiter="\t"))
    meta = dict(line.rstrip("\n").split(": ", 1)
                for line in open(os.path.join(out_dir, "meta.txt")) if ": " in line)

    def select(section, case, tool):
        return [r for r in runs if r["section"] == section and r["case"] == case
                and r["tool"] == tool]

    def stats_of(rows):
        return [json.load(open(r["stats_json"])) for r in rows]

    lines = []
    out = lines.append
    out("## Run")
    out("")
    for key in ("date", "cpu", "cores", "opencl", "vdb_render", "vdbmarch_commit", "reps",
                "load_before", "load_after"):
        if key in meta:
            out(f"* {key}: {meta[key]}")
    out("")

    # A table of vdbmarch's own time split.
    def split_rows(title, keyed_rows):
        out(title)
        out("")
        out("| case | path | open | brick | build | upload | kernel | read | "
            "rest of render | device setup | write | total | process wall - total | "
            "samples | global voxel reads |")
        out("|---|---|" + "---:|" * 13)
        for label, rows in keyed_rows:
            if not rows:
                continue
            st = stats_of(rows)
            m = {p: med([s[p + "_seconds"] for s in st]) for p in PHASES}
            total = med([s["total_seconds"] for s in st])
            rest = med([s["render_seconds"] - sum(s[p + "_seconds"] for p in
                                                   ("brick", "build", "upload", "kernel", "read"))
                        for s in st])
            setup = med([s["total_seconds"] - s["open_seconds"] - s["render_seconds"]
                         - s["write_seconds"] for s in st])
            wall = med([float(r["wall_s"]) for r in rows])
            paths = sorted({s["path"] for s in st})
            out(f"| {label} | {'/'.join(paths)} | {m['open']:.3f} | {m['brick']:.3f} | "
                f"{m['build']:.3f} | {m['upload']:.3f} | {m['kernel']:.3f} | {m['read']:.3f} | "
                f"{rest:.3f} | {setup:.3f} | {m['write']:.3f} | {total:.3f} | "
                f"{wall - total:.3f} | {int(med([s['samples'] for s in st]))} | "
                f"{int(med([s['global_voxel_reads'] for s in st]))} |")
        out("")

    main_cases = [c for c in cases if select("main", c, "vdbmarch")]
    # Wall time side by side.
    if main_cases:
        side_by_side(out, select, main_cases)
        split_rows("## vdbmarch time split (median of --stats-json fields, seconds)",
                   [(c, select("main", c, "vdbmarch")) for c in main_cases])
        out("`rest of render` is render_seconds minus brick, build, upload, kernel and read "
            "(host work between and around the launches: frame planning, launch set-up, the "
            "final image conversion); `device setup` is total minus open, render and write "
            "(creating the OpenCL context); `process wall - total` is the median wall time "
            "minus the median total_seconds: what the process spends outside its own timer "
            "(start-up, OpenVDB and PoCL initialisation, exit).")
        out("")
    # Kernel paths.
    path_rows = [r for r in runs if r["section"] == "paths"]
    if path_rows:
        tools = []
        for r in path_rows:
            if r["tool"] not in tools:
                tools.append(r["tool"])
        out("## vdbmarch kernel paths, CT head 1920x1080 (median of interleaved runs, seconds)")
        out("")
        out("| filter | path | wall | wall range | CPU | kernel | total | samples | "
            "global voxel reads | reads a sample | local bytes a group |")
        out("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for tool in sorted(tools, key=lambda t: (t.split()[1] != "trilinear", t)):
            rows = [r for r in path_rows if r["tool"] == tool]
            st = stats_of(rows)
            path, filt = tool.split()
            samples = med([s["samples"] for s in st])
            reads = med([s["global_voxel_reads"] for s in st])
            walls = [float(r["wall_s"]) for r in rows]
            out(f"| {filt} | {path} | {med(walls):.2f} | {spread(walls)} | "
                f"{med([float(r['cpu_s']) for r in rows]):.2f} | "
                f"{med([s['kernel_seconds'] for s in st]):.2f} | "
                f"{med([s['total_seconds'] for s in st]):.2f} | {int(samples)} | {int(reads)} | "
                f"{reads / samples:.2f} | {int(med([s['local_bytes_per_group'] for s in st]))} |")
        out("")
        split_rows("### Time split of the path runs (median, seconds)",
                   [(t, [r for r in path_rows if r["tool"] == t])
                    for t in sorted(tools, key=lambda t: (t.split()[1] != "trilinear", t))])

    # Alpha.
    image = lambda case, suffix: os.path.join(out_dir, f"{case}_{suffix}.exr")
    image_cases = [c for c in cases if os.path.exists(image(c, "vdb_render"))
                   and os.path.exists(image(c, "vdbmarch"))]
    if image_cases:
        out("## Alpha, vdbmarch against vdb_render (|difference| over all pixels)")
        out("")
        out("| case | compared | max | mean | mean where either alpha > 0 | "
            "mean signed (vdbmarch - vdb_render), covered | 99.9th percentile | "
            "pixel of max (x, y) |")
        out("|---|---|---:|---:|---:|---:|---:|---|")
    checks = []
    for case in image_cases:
        p = lambda suffix: image(case, suffix)  # noqa: E731
        ref, test = read_alpha(p("vdb_render")), read_alpha(p("vdbmarch"))
        pairs = [("as run (commands above)", ref, test)]
        if os.path.exists(p("vdbmarch_fov")):
            fov = read_alpha(p("vdbmarch_fov"))
            pairs.append(("a: vdbmarch --fov 44.796644", ref, fov))
            if os.path.exists(p("vdb_render_dilated")):
                pairs.append(("b: a, vdb_render from the dilated copy",
                              read_alpha(p("vdb_render_dilated")), fov))
            if os.path.exists(p("vdbmarch_dilated")):
                pairs.append(("check: vdbmarch dilated copy vs original (a)", fov,
                              read_alpha(p("vdbmarch_dilated"))))
        for label, r_img, t_img in pairs:
            s = alpha_stats(r_img, t_img)
            out(f"| {case} | {label} | {s['max']:.5f} | {s['mean']:.2e} | "
                f"{s['mean_covered']:.2e} | {s['signed']:+.2e} | {s['p999']:.5f} | "
                f"{s['at'][0]}, {s['at'][1]} |")
        write_preview(os.path.join(out_dir, f"{case}_alpha.png"), ref, test)
        (cx0, cy0), (cx1, cy1) = centroid(ref), centroid(test)
        err, flip, dx, dy = best_alignment(ref, test)
        checks.append(f"| {case} | {ref.max():.3f} | {test.max():.3f} | "
                      f"{(ref > 0.01).mean() * 100:.1f} % | {cx1 - cx0:+.3f}, {cy1 - cy0:+.3f} | "
                      f"{flip}, {dx:+d}, {dy:+d} |")
    if image_cases:
        out("")
    if checks:
        out("### Framing check (images as run)")
        out("")
        out("| case | vdb_render max alpha | vdbmarch max alpha | pixels with vdb_render alpha "
            "> 0.01 | alpha centroid offset, vdbmarch - vdb_render (px) | best flip and "
            "integer shift of vdbmarch's image (within 2 px) |")
        out("|---|---:|---:|---:|---|---|")
        lines.extend(checks)
        out("")

    text = "\n".join(lines) + "\n"
    with open(os.path.join(out_dir, "results.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
