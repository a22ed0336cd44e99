#!/usr/bin/env python3
"""Frame times of `vdbmarch view` as the page sees them: starts the viewer on a file, asks for
the full image once (the bricks become resident), then for reduced frames (div 2) along an orbit
as a drag would, and the full frame at the end. Prints the median and worst frame time the
server measured (render only), its PNG encoding, and the round trip (render, encoding, transfer).

usage: bench_viewer.py VDBMARCH FILE [--res 960x540] [--frames 20] [-- extra query parameters]
e.g.   bench_viewer.py build/vdbmarch ../shared/data/real/ct_head_invesalius_cranium.vdb \\
           --query transfer=ct tfrange=0,1 density=0.5 filter=trilinear
"""
import argparse
import json
import math
import statistics
import subprocess
import sys
import time
import urllib.parse
import urllib.request


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vdbmarch")
    ap.add_argument("file")
    ap.add_argument("--res", default="960x540")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--degrees", type=float, default=2.0, help="orbit step between frames")
    ap.add_argument("--device-memory", help="passed to vdbmarch view")
    ap.add_argument("--query", nargs="*", default=[], help="extra NAME=VALUE parameters")
    args = ap.parse_args()

    cmd = [args.vdbmarch, "view", args.file, "--port", "0", "--quiet"]
    if args.device_memory:
        cmd += ["--device-memory", args.device_memory]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        base = proc.stdout.readline().split()[2]
        info = json.load(urllib.request.urlopen(base + "info"))
        eye, at = info["camera"]["eye"], info["camera"]["lookat"]
        radius = math.dist(eye, at)
        extra = dict(q.split("=", 1) for q in args.query)

        def frame(k, div):
            a = math.radians(args.degrees * k)
            e = [at[0] + radius * math.sin(a), at[1], at[2] + radius * math.cos(a)]
            q = dict(extra, res=args.res, div=str(div), client="bench",
                     eye=",".join(map(repr, e)), lookat=",".join(map(repr, at)))
            t = time.perf_counter()
            with urllib.request.urlopen(base + "render?" + urllib.parse.urlencode(q)) as r:
                r.read()
                stats = json.loads(r.headers["X-Vdbmarch-Stats"])
            return stats, time.perf_counter() - t

        first, first_trip = frame(0, 1)
        moving = [frame(k, 2) for k in range(1, args.frames + 1)]
        rest, rest_trip = frame(args.frames, 1)
        render = [s["seconds"] * 1e3 for s, _ in moving]
        trips = [t * 1e3 for _, t in moving]
        print("device: %s" % info["device"])
        print("first full frame %s: %.0f ms render, %d bricks uploaded" %
              (args.res, first["seconds"] * 1e3, first["bricksUploaded"]))
        print("%d reduced frames %dx%d: render median %.0f ms, worst %.0f ms; round trip "
              "median %.0f ms, worst %.0f ms; bricks uploaded after the first frame: %d" %
              (len(moving), moving[0][0]["width"], moving[0][0]["height"],
               statistics.median(render), max(render), statistics.median(trips), max(trips),
               sum(s["bricksUploaded"] for s, _ in moving)))
        print("PNG encoding: median %.1f ms a reduced frame" %
              statistics.median(s["encodeSeconds"] * 1e3 for s, _ in moving))
        print("full frame at rest: %.0f ms render, %.1f ms PNG encoding, %.0f ms round trip" %
              (rest["seconds"] * 1e3, rest["encodeSeconds"] * 1e3, rest_trip * 1e3))
    finally:
        proc.terminate()
        proc.wait(30)


if __name__ == "__main__":
    sys.exit(main())
