#!/usr/bin/env python3
"""Medians of `basepos plan` on scenario 1 without meshes, with its 5,472-triangle plate, and
with a 101,120-triangle plate (written by `gen-paths --fine 100000` to the temporary folder);
and of the door panel raster (402 poses, about 740 feasible bases) without a mesh and with its
panel as a closed 30,000-triangle part (`gen-paths --fine 30000`; the collision benchmark case):
the plan's own time (`timing_ms.total`, which excludes reading the meshes), its IK stage (where
the swept collision check runs), the best track's clearance branch and bound, the mesh loading
time (`mesh_load_ms`) and the whole process. Runs are interleaved.

Usage: tools/bench-collision.py [RUNS]   (from the repository root; builds first)
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

runs = int(sys.argv[1]) if len(sys.argv) > 1 else 11
subprocess.run(["cargo", "build", "--release", "-q", "-p", "basepos", "-p", "basepos-tools"], check=True)
subprocess.run(["target/release/gen-paths", "--fine", "100000"], check=True, stdout=subprocess.DEVNULL)
subprocess.run(["target/release/gen-paths", "--fine", "30000"], check=True, stdout=subprocess.DEVNULL)
tmp = tempfile.gettempdir()
fine = os.path.join(tmp, "scenario1_plate_101120.stl")
path = "data/paths/scenario1_flat_1800.csv"
door = "data/paths/door_panel_1200x800.csv"
cases = {
    "no mesh": [path],
    "plate, 5,472 triangles": [path, "--part", "data/parts/scenario1_plate.stl"],
    "plate, 101,120 triangles": [path, "--part", fine],
    "door, no mesh": [door],
    "door, 30,000 triangles": [door, "--part", os.path.join(tmp, "door_panel_30000.stl")],
}
subprocess.run(["target/release/basepos", "plan", path], check=True, stdout=subprocess.DEVNULL)
rows = {name: [] for name in cases}
for _ in range(runs):
    for name, extra in cases.items():
        t0 = time.perf_counter()
        out = subprocess.run(
            ["target/release/basepos", "plan", *extra, "--format", "json"],
            check=True, capture_output=True, text=True,
        ).stdout
        wall = (time.perf_counter() - t0) * 1e3
        v = json.loads(out)
        t = v["timing_ms"]
        rows[name].append((t["total"], t["ik"], t["clearance"], v["mesh_load_ms"] or 0.0, wall))
print(f"{runs} interleaved runs, medians in ms")
print(f"{'case':<26} {'plan total':>10} {'ik stage':>9} {'clearance':>9} {'mesh load':>9} {'process':>8}")
for name, r in rows.items():
    m = [statistics.median(x[k] for x in r) for k in range(5)]
    print(f"{name:<26} {m[0]:>10.1f} {m[1]:>9.1f} {m[2]:>9.1f} {m[3]:>9.1f} {m[4]:>8.1f}")
