#!/usr/bin/env python3
"""Plans of scenario 1 by the fast kernel and by the general IK (the bundled IRB 5500 with
`ik = "numeric"`), with and without the map, and by the IRB 5400 URDF: medians of RUNS runs of
`basepos plan ... --format json` (`timing_ms.total`), interleaved.

Usage: tools/bench-general.py [RUNS] (default 11), from the repository's root, after
`cargo build --release`. The first run of each robot builds its map if it is not cached.
"""
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

runs = int(sys.argv[1]) if len(sys.argv) > 1 else 11
text = Path("data/robots/irb5500.toml").read_text()
numeric = Path(tempfile.mkdtemp()) / "irb5500_numeric.toml"
# `ik` goes at the top level, before the first section.
numeric.write_text(text.replace("\nname = ", '\nik = "numeric"\nname = ', 1))
path = "data/paths/scenario1_flat_1800.csv"
irb5400 = "data/robots/urdf/abb_irb5400_support/urdf/irb5400.urdf"
cases = {
    "fast kernel, map": [],
    "general IK, map": ["--robot", str(numeric)],
    "fast kernel, no map": ["--no-map"],
    "general IK, no map": ["--robot", str(numeric), "--no-map"],
    "IRB 5400 URDF, map": ["--robot", irb5400],
    "IRB 5400 URDF, no map": ["--robot", irb5400, "--no-map"],
}
times = {k: [] for k in cases}
for _ in range(runs):
    for name, extra in cases.items():
        out = subprocess.run(
            ["target/release/basepos", "plan", path, *extra, "--format", "json"],
            capture_output=True, text=True, check=True,
        )
        times[name].append(json.loads(out.stdout)["timing_ms"]["total"])
for name, t in times.items():
    print(f"{name:24s} median {statistics.median(t):7.1f} ms  (min {min(t):.1f}, max {max(t):.1f}, {len(t)} runs)")
