#!/usr/bin/env python3
"""Medians of whole `basepos` runs for the cases of a JSON file, interleaved: each run goes
through every case once, so that a change in the machine's speed hits all of them. Prints the
plan's own time (`timing_ms.total` of `--format json`) and the whole process's.

Usage: tools/bench-cases.py RUNS CASES.json   (from the repository root)
CASES.json maps a label to a command (a list of words; `--format json` is added). The cases
of issues 23 and 24 are in `tools/cases/`: `door_two_builds.json` (the door raster with and
without `door_panel_30000.stl`, which `gen-paths --fine 30000` writes to the temporary folder,
for an older build copied to /tmp/basepos-base and the current one) and `general_ik.json`
(the closed-form and the general IK; /tmp/irb5500_numeric.toml is data/robots/irb5500.toml
with `ik = "numeric"` as its first line).
"""
import subprocess, time, statistics, json, sys
runs = int(sys.argv[1])
cases = json.loads(open(sys.argv[2]).read())
rows = {k: [] for k in cases}
plan_ms = {k: [] for k in cases}
for _ in range(runs):
    for name, cmd in cases.items():
        t0 = time.perf_counter()
        out = subprocess.run(cmd + ["--format", "json"], capture_output=True, text=True)
        rows[name].append((time.perf_counter() - t0) * 1000)
        try:
            plan_ms[name].append(json.loads(out.stdout)["timing_ms"]["total"])
        except Exception:
            pass
for k in cases:
    pm = statistics.median(plan_ms[k]) if plan_ms[k] else float('nan')
    print(f"{k:<50} plan {pm:9.1f} ms   process {statistics.median(rows[k]):9.1f} ms")
