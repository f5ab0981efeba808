#!/usr/bin/env python3
"""Cross-checks basepos's gun-speed simulation against an independent TOPP implementation,
the `toppra` package (TOPP-RA), on the best base of the bundled scenarios.

For each path, `speed-samples` prints the joint path basepos parameterises (samples of each
stroke by TCP arc length) and basepos's painting time. toppra gets the same samples as a
7-D geometric path (the six joints and the arc length s itself, whose velocity limit is the
programmed speed), the same joint speed and acceleration limits, rest at both ends, and
computes its time-optimal duration. The two differ where the paths differ between samples:
toppra interpolates a cubic spline through them, basepos takes straight steps and rounds the
corners at the path poses.

Usage: tools/toppra-crosscheck.py [SPEED_MM_S]   (installs toppra into target/pyenv first)
"""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = os.path.join(ROOT, "target", "pyenv")


def ensure_env():
    py = os.path.join(ENV, "bin", "python")
    if not os.path.exists(py):
        subprocess.run([sys.executable, "-m", "venv", ENV], check=True)
    subprocess.run([py, "-m", "pip", "install", "-q", "toppra==0.6.10"], check=True)
    return py


def crosscheck(path, speed):
    import numpy as np
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    out = subprocess.run(
        [os.path.join(ROOT, "target", "release", "speed-samples"), path, str(speed)],
        capture_output=True, text=True,
    )
    if out.returncode != 0:
        return None, out.stderr.strip()
    lines = out.stdout.splitlines()
    limits = lines[0].split()
    vmax = np.array([float(v) for v in limits[2].split(",")])
    amax = np.array([float(v) for v in limits[3].split(",")])
    ours = float(lines[1].split()[3])
    rows = [list(map(float, l.split(","))) for l in lines[3:]]
    total = 0.0
    for k in sorted({int(r[0]) for r in rows}):
        stroke = np.array([r[1:] for r in rows if int(r[0]) == k])
        s = stroke[:, 0]
        keep = np.concatenate([[True], np.diff(s) > 1e-9])
        s, q = s[keep], stroke[keep, 1:]
        if len(s) < 2:
            continue
        way = np.hstack([q, s[:, None]])
        gridpoints = np.linspace(s[0], s[-1], min(1000, max(100, len(s))))
        geo = ta.SplineInterpolator(s, way)
        v = np.array([[-hi, hi] for hi in np.append(vmax, speed)])
        a = np.array([[-hi, hi] for hi in np.append(amax, 1e9)])
        pc_v = constraint.JointVelocityConstraint(v)
        pc_a = constraint.JointAccelerationConstraint(a)
        inst = algo.TOPPRA([pc_v, pc_a], geo, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
        traj = inst.compute_trajectory(0, 0)
        if traj is None:
            return None, f"toppra found no parameterisation of stroke {k}"
        total += traj.duration
    return (ours, total), None


def main():
    speed = float(sys.argv[1]) if len(sys.argv) > 1 else 500.0
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "basepos-tools"], cwd=ROOT, check=True)
    py = ensure_env()
    if os.path.realpath(sys.prefix) != os.path.realpath(ENV):
        os.execv(py, [py, __file__] + sys.argv[1:])
    print(f"programmed speed {speed} mm/s; painting time of the best base's track, s")
    for name in ["scenario1_flat_1800", "scenario2_right_1800", "scenario3_left_1800", "scenario4_flat_3500"]:
        path = os.path.join(ROOT, "data", "paths", name + ".csv")
        result, why = crosscheck(path, speed)
        if result is None:
            print(f"  {name:24s} {why}")
            continue
        ours, theirs = result
        print(f"  {name:24s} basepos {ours:8.3f}  toppra {theirs:8.3f}  basepos/toppra {ours / theirs:.3f}")


if __name__ == "__main__":
    main()
