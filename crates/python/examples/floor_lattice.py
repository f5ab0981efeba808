"""Scores a lattice of floor positions for the bundled scenario 1 and shows the feasible ones."""
import numpy as np

import basepos

path = basepos.read_path("data/paths/scenario1_flat_1800.csv")
xs, ys = np.meshgrid(np.arange(-3000, 3001, 100.0), np.arange(-3000, 3001, 100.0))
bases = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 600.0)])  # z = 600 mm
scored = basepos.score_bases(path, bases)
ok = scored["feasible"]
print(f"{ok.sum()} of {len(bases)} bases paint the whole path")
try:
    import matplotlib.pyplot as plt
except ImportError:
    for (x, y, z), xi in zip(bases[ok], scored["xi"][ok]):
        print(f"  base {x:7.0f} {y:7.0f} {z:5.0f} mm  xi {np.round(xi, 3)}")
else:
    plt.scatter(bases[~ok, 0], bases[~ok, 1], s=2, c="lightgrey", label="infeasible")
    xi_sum = scored["xi"][ok].sum(axis=1)
    dots = plt.scatter(bases[ok, 0], bases[ok, 1], s=12, c=xi_sum, label="feasible")
    plt.scatter(path.points[:, 0], path.points[:, 1], s=4, c="k", label="path")
    plt.colorbar(dots, label="xi1 + xi2 + xi3 (smaller is better)")
    plt.axis("equal"), plt.legend(), plt.xlabel("x, mm"), plt.ylabel("y, mm")
    plt.savefig("floor_lattice.png")
    print("wrote floor_lattice.png")
