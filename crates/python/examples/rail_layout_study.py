"""A rail layout study of the example booth (docs/python.md, "Studies"): the overhead pair's
rails at a grid of offsets from the car's axis and heights, each layout planned as a booth, the
cycle time over the grid (a plot when matplotlib is installed) and the best layout.

    python crates/python/examples/rail_layout_study.py                  # serial, 12 layouts
    python crates/python/examples/rail_layout_study.py --executor ray   # local Ray
    python crates/python/examples/rail_layout_study.py --offsets 20 --heights 10 --executor ray

Run from the repository's root. `--executor ray` needs `pip install ./crates/python[ray]`;
`--address HOST:PORT` joins a Ray cluster instead of starting a local one (the variant files
must then lie on storage every node reads: `--out-dir`).
"""
import argparse
import subprocess
import sys
import time

import basepos
from basepos import study

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--booth", default="data/booths/hood_roof_overhead_pair.toml")
parser.add_argument("--offsets", type=int, default=3, help="rail offsets, 700 to 1100 mm")
parser.add_argument("--heights", type=int, default=4, help="rail heights, 3000 to 3450 mm")
parser.add_argument("--executor", choices=["serial", "processes", "ray"], default="serial")
parser.add_argument("--workers", type=int, default=2)
parser.add_argument("--address", help="a Ray cluster's address (default: a local Ray)")
parser.add_argument("--out-dir", help="where the variant files go (default: a temporary folder)")
parser.add_argument("--csv", default="rail_layout_study.csv")
args = parser.parse_args()


def spread(lo, hi, n):
    return [lo + (hi - lo) * k / max(n - 1, 1) for k in range(n)]


offsets = spread(700.0, 1100.0, args.offsets)
heights = spread(3000.0, 3450.0, args.heights)
variants = study.grid(args.booth, vary={"rail_offset_mm": offsets, "rail_height_mm": heights},
                      out_dir=args.out_dir)
started = time.perf_counter()
if args.executor == "serial":
    rows = study.run(variants)
elif args.executor == "processes":
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # Spawned, not forked: see docs/python.md, "Studies".
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(args.workers, mp_context=spawn) as pool:
        rows = study.run(variants, executor=pool)
else:
    import ray
    from ray.util.multiprocessing import Pool

    ray.init(address=args.address, num_cpus=None if args.address else args.workers,
             include_dashboard=False, log_to_driver=False)
    with Pool(processes=args.workers) as pool:
        rows = study.run(variants, executor=pool)
elapsed = time.perf_counter() - started
study.write(rows, args.csv)
print(f"{len(rows)} layouts in {elapsed:.1f} s ({args.executor}); rows in {args.csv}")

done = [r for r in rows if r["feasible"]]
# What one layout costs inside a warm worker, against a fresh process that loads everything.
if done:
    warm = sorted(r["seconds"] for r in done)[len(done) // 2]
    file = next(v["file"] for v in variants if v["variant"] == done[len(done) // 2]["variant"])
    fresh = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import basepos; basepos.booth({file!r})"], check=True)
    fresh = time.perf_counter() - fresh
    print(f"one layout: median {warm * 1e3:.0f} ms in a warm worker, "
          f"{fresh * 1e3:.0f} ms in a fresh process")
for r in rows:
    if r["error"]:
        print(f"  {r['variant']}: {r['error']}")
if done:
    best = min(done, key=lambda r: r["cycle_s"])
    print(f"best: offset {best['rail_offset_mm']:.0f} mm, height {best['rail_height_mm']:.0f} mm: "
          f"cycle {best['cycle_s']:.2f} s (bound {best['lower_bound_s']:.2f} s), "
          f"robots at least {best['min_robot_distance_mm']:.0f} mm apart")
try:
    import matplotlib.pyplot as plt
except ImportError:
    pass
else:
    grid = [[next((r["cycle_s"] for r in rows if r["rail_offset_mm"] == o and r["rail_height_mm"] == h
                   and r["feasible"]), float("nan")) for o in offsets] for h in heights]
    plt.imshow(grid, origin="lower", aspect="auto",
               extent=[offsets[0], offsets[-1], heights[0], heights[-1]])
    plt.colorbar(label="cycle time, s")
    plt.xlabel("rail offset from the car's axis, mm"), plt.ylabel("rail height, mm")
    plt.savefig("rail_layout_study.png")
    print("wrote rail_layout_study.png")
