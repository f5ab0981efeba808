#!/usr/bin/env python3
"""Random painting targets on a 3 m x 2 m plane, as an ASCII PCL point cloud in metres.

The benchmark case of `cover` on target sets that scale: N points drawn uniformly
over x in [-1.5, 1.5] m, y in [-1, 1] m at z = 0.8 m (a part on a stand 800 mm high), each with
the normal +z. The draw is seeded, so a count always gives the same cloud.

Usage: tools/plane-targets.py N OUT.pcd [SEED]
"""
import random
import sys


def main() -> None:
    count, out = int(sys.argv[1]), sys.argv[2]
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 24)
    header = (
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n"
        "SIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\n"
        f"WIDTH {count}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {count}\nDATA ascii\n"
    )
    rows = (
        f"{rng.uniform(-1.5, 1.5):.5f} {rng.uniform(-1.0, 1.0):.5f} 0.80000 0 0 1\n"
        for _ in range(count)
    )
    with open(out, "w") as f:
        f.write(header)
        f.writelines(rows)


if __name__ == "__main__":
    main()
