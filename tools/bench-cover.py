#!/usr/bin/env python3
"""Medians of `basepos cover` on random target sets (the target-set benchmark), for one or more
binaries in the same run: 2,000, 20,000 and 200,000 targets on a 3 m x 2 m plane
(`tools/plane-targets.py`, seed 24, `--spray round`) and the two bundled blade clouds. Each
row gives the median wall time, the largest peak memory (GNU time's maximum resident set), the
station count and the lower bound. Runs of the binaries are interleaved.

Usage: tools/bench-cover.py [--runs N] [--only 2000,20000,...] BINARY [BINARY ...]
  (from the repository root; e.g. target/release/basepos and a copy of an older build)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

parser = argparse.ArgumentParser()
parser.add_argument("--runs", type=int, default=3)
parser.add_argument("--only", default="")
parser.add_argument("binaries", nargs="+")
args = parser.parse_args()

tmp = tempfile.mkdtemp(prefix="bench-cover-")
cases = {}
for n in (2000, 20000, 200000):
    out = os.path.join(tmp, f"plane_{n}.pcd")
    subprocess.run([sys.executable, "tools/plane-targets.py", str(n), out], check=True)
    cases[str(n)] = out
cases["blade_two_faces"] = "data/paths/blade_two_faces.pcd"
cases["blade_2600_two_faces"] = "data/paths/blade_2600_two_faces.pcd"
if args.only:
    cases = {k: v for k, v in cases.items() if k in args.only.split(",")}


def run(binary: str, path: str) -> tuple[float, int, dict]:
    """One cover: wall seconds, peak memory in MB, the JSON answer."""
    cmd = ["/usr/bin/time", "-f", "%M", binary, "cover", path, "--spray", "round", "--format", "json"]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        sys.exit(f"{binary} cover {path}: exit {done.returncode}\n{done.stderr}")
    peak_kb = int(done.stderr.strip().splitlines()[-1])
    return wall, peak_kb // 1024, json.loads(done.stdout)


print(f"{args.runs} interleaved runs; median wall s, largest peak MB, stations, lower bound")
for name, path in cases.items():
    rows = {b: [] for b in args.binaries}
    for _ in range(args.runs):
        for b in args.binaries:
            rows[b].append(run(b, path))
    for b, runs in rows.items():
        wall = statistics.median(r[0] for r in runs)
        peak = max(r[1] for r in runs)
        answer = runs[-1][2]
        print(
            f"{name:>22}  {b:<34} {wall:8.2f} s {peak:6d} MB  "
            f"{answer['count']} stations, lower bound {answer['lower_bound']}"
        )
    sys.stdout.flush()
