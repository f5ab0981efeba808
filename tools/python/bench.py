"""Benchmarks of the Python package: medians of repeated runs, printed as a table.

    python tools/python/bench.py [--bin target/release/basepos] [--repeat 5]

Needs the package installed (README, "From Python") and the release binary; uses the cached
map of the bundled robot (the first plan builds it)."""
import argparse
import json
import statistics
import subprocess
import time

import numpy as np

import basepos

SCENARIO1 = "data/paths/scenario1_flat_1800.csv"


def median_s(run, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        run()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/basepos")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    path = basepos.read_path(SCENARIO1)
    best = np.array(basepos.plan(path)["best"]["position_mm"])
    xs, ys = np.meshgrid(np.linspace(-3000, 3000, 100), np.linspace(-3000, 3000, 100))
    wide = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 600.0)])
    near = best + np.random.default_rng(1).uniform(-300, 300, size=(10_000, 3))
    rows = []
    for name, bases in (("floor lattice 100x100, z 600", wide), ("10,000 within 300 mm of the best", near)):
        feasible = int(basepos.score_bases(path, bases)["feasible"].sum())
        s = median_s(lambda: basepos.score_bases(path, bases), a.repeat)
        rows.append((f"score_bases, {name} ({feasible} feasible)", f"{s:.3f} s"))
    s = median_s(lambda: basepos.plan(path), a.repeat * 4)
    inner = statistics.median(basepos.plan(path)["timing_ms"]["total"] for _ in range(a.repeat * 4))
    rows.append(("plan scenario 1 from Python (call)", f"{s * 1e3:.1f} ms"))
    rows.append(("plan scenario 1, its timing_ms.total", f"{inner:.1f} ms"))
    cli = lambda *w: subprocess.run([a.bin, *w], capture_output=True, check=True)
    s = median_s(lambda: cli("plan", SCENARIO1, "--format", "json"), a.repeat * 4)
    out = json.loads(cli("plan", SCENARIO1, "--format", "json").stdout)
    rows.append(("plan scenario 1, CLI process", f"{s * 1e3:.1f} ms"))
    rows.append(("plan scenario 1, CLI timing_ms.total", f"{out['timing_ms']['total']:.1f} ms"))
    base = "--base={},{},{}".format(*best)
    s = median_s(lambda: cli("plan", SCENARIO1, base, "--format", "json"), a.repeat * 4)
    rows.append(("one `plan --base` CLI process", f"{s * 1e3:.1f} ms (10,000: {s * 1e4:.0f} s)"))
    for name, value in rows:
        print(f"| {name} | {value} |")


if __name__ == "__main__":
    main()
