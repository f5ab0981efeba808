#!/usr/bin/env python3
"""Interleaved medians of whole `basepos` runs for two builds (old and new) on the examples.

Usage: tools/bench-compare.py OLD_BINARY NEW_BINARY [RUNS]
Both binaries use the same map cache ($BASEPOS_MAP_DIR or the default); build it first.
Runs alternate old, new, old, new, ... so that a change in the machine's speed hits both.
"""
import glob
import statistics
import subprocess
import sys
import time


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    bins = {"old": sys.argv[1], "new": sys.argv[2]}
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 11
    cases = []
    for s in [1, 2, 3, 4]:
        f = glob.glob(f"data/paths/scenario{s}_*.csv")[0]
        cases.append((f"plan scenario {s} (map)", ["plan", f]))
        cases.append((f"plan scenario {s} (--no-map)", ["plan", f, "--no-map"]))
    cases.append(("check scenario 1", ["check", "data/paths/scenario1_flat_1800.csv"]))
    cases.append(("check scenario 4 (cut)", ["check", "data/paths/scenario4_flat_3500.csv"]))
    for name, args in cases:
        times = {"old": [], "new": []}
        for _ in range(runs):
            for b in ("old", "new"):
                t = time.perf_counter()
                subprocess.run([bins[b]] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                times[b].append((time.perf_counter() - t) * 1e3)
        o, n = statistics.median(times["old"]), statistics.median(times["new"])
        print(f"{name:32s} old {o:8.1f} ms  new {n:8.1f} ms  new/old {n / o:.3f}")


if __name__ == "__main__":
    main()
