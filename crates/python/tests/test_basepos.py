"""The Python package against the CLI: the same answers for the same input and options, and
clear errors for bad arrays. Needs the release binary (`cargo build --release -p basepos`, or
BASEPOS_BIN) and the package installed (README, "From Python")."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import basepos

REPO = pathlib.Path(__file__).resolve().parents[3]
SCENARIO1 = REPO / "data/paths/scenario1_flat_1800.csv"
SCENARIO4 = REPO / "data/paths/scenario4_flat_3500.csv"
BLADE = REPO / "data/paths/blade_two_faces.pcd"
TIMINGS = {"timing_ms", "mesh_load_ms", "time_ms"}


def binary():
    exe = pathlib.Path(os.environ.get("BASEPOS_BIN", REPO / "target/release/basepos"))
    assert exe.is_file(), f"{exe}: build it with `cargo build --release -p basepos`"
    return exe


@pytest.fixture(scope="session", autouse=True)
def cache(tmp_path_factory):
    """A map cache folder of this run, for the CLI and the package alike."""
    folder = tmp_path_factory.mktemp("cache")
    os.environ["BASEPOS_MAP_DIR"] = str(folder)
    return folder


@pytest.fixture(scope="session")
def small_map(tmp_path_factory, cache):
    """A coarse map (same guarantee, built in seconds), as the Rust tests build it."""
    out = tmp_path_factory.mktemp("map") / "small.bpmap"
    words = ["map", "build", "--out", str(out), "--cell-mm", "80", "--direction-cells", "16",
             "--arm-step-deg", "2", "--wrist-step-deg", "4"]
    subprocess.run([binary(), *words], check=True, capture_output=True)
    return out


def cli(*words):
    """`basepos WORDS --format json`, its answer (exit 0 and 1 both answer)."""
    done = subprocess.run([binary(), *map(str, words), "--format", "json"],
                          capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr
    return json.loads(done.stdout)


def untimed(value):
    """`value` without its wall times, which differ from run to run."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


def test_plan_equals_the_cli(small_map):
    words = ["--grid", "5,10,10", "--map", small_map, "--top", "3", "--all"]
    want = cli("plan", SCENARIO1, *words)
    got = basepos.plan(SCENARIO1, grid=(5, 10, 10), map=small_map, top=3, all=True)
    assert want["best"] is not None
    assert untimed(got) == untimed(want)
    # Without the map, with a yaw range and refinement: the same again.
    want = cli("plan", SCENARIO1, "--grid", "3,5,5", "--no-map", "--yaw=-20,20,20", "--refine")
    got = basepos.plan(str(SCENARIO1), grid="3,5,5", no_map=True, yaw=(-20, 20, 20), refine=True)
    assert untimed(got) == untimed(want)


def test_plan_returns_the_track_with_joints(small_map):
    answer, track = basepos.plan(SCENARIO1, joints=True, grid=(5, 10, 10), map=small_map)
    assert track.shape == (66, 6)
    np.testing.assert_array_equal(track, np.array(answer["best"]["joints_deg"]))
    infeasible, none = basepos.plan(SCENARIO1, joints=True, base=(0, 0, 0), no_map=True)
    assert infeasible["feasible"] is False and none is None


def test_check_equals_the_cli(small_map):
    for path in (SCENARIO1, SCENARIO4):
        want = cli("check", path, "--map", small_map, "--grid", "5,10,10")
        got = basepos.check(path, map=small_map, grid=(5, 10, 10))
        assert untimed(got) == untimed(want)
    assert got["feasible"] is False and len(got["runs"]) >= 2


def test_cover_equals_the_cli(small_map):
    words = ["--spray", "round", "--map", small_map, "--grid", "5,10,10"]
    want = cli("cover", BLADE, *words)
    got = basepos.cover(BLADE, spray="round", map=small_map, grid=(5, 10, 10))
    assert want["count"] >= 1
    assert untimed(got) == untimed(want)


def test_a_moving_plan_and_cover_equal_the_cli(small_map, tmp_path):
    side = REPO / "data/paths/car_side_4500x1000.csv"
    rail = "rail:-3000,-1500,0,3000,-1500,0,100"
    want = cli("plan", side, f"--candidates={rail}", "--yaw", "face", "--moving", "--map", small_map)
    got = basepos.plan(side, candidates=rail, yaw="face", moving=True, map=small_map)
    assert untimed(got) == untimed(want)
    assert len(got["best"]["rail_mm"]) == 460 and got["moving"]["best"]["rail_travel_mm"] > 0
    words = [f"--candidates={rail}", "--yaw", "face", "--moving", "--rail-speed", "200",
             "--map", small_map]
    want = cli("cover", side, *words)
    got = basepos.cover(side, candidates=rail, yaw="face", moving=True, rail_speed=200,
                        map=small_map, out_dir=tmp_path / "passes", rapid_tool_load=7.5)
    assert [p["first"] for p in got["passes"]] == [p["first"] for p in want["passes"]]
    assert got["lower_bound"] == want["lower_bound"] and got["count"] >= got["lower_bound"]
    assert (tmp_path / "passes" / "pass_01.mod").is_file()
    hood = REPO / "data/paths/hood_1400x1150.csv"
    still = basepos.plan(hood, conveyor=(0, 0, 0), map=small_map)
    assert still["best"]["position_mm"] == basepos.plan(hood, map=small_map)["best"]["position_mm"]


def test_a_path_read_once_plans_as_its_file(small_map):
    path = basepos.read_path(SCENARIO1)
    assert len(path) == 66 and path.points.shape == (66, 3)
    by_file = basepos.plan(SCENARIO1, map=small_map)
    assert untimed(basepos.plan(path, map=small_map)) == untimed(by_file)
    rebuilt = basepos.Path.from_arrays(path.points, path.normals, axes=path.axes,
                                       strokes=np.array(path.strokes))
    again = basepos.plan(rebuilt, map=small_map)
    # Frames rebuilt from normals and axes agree to the last bits, not bit for bit.
    np.testing.assert_allclose(again["best"]["position_mm"], by_file["best"]["position_mm"],
                               atol=1e-6)
    assert again["counts"] == by_file["counts"]
    metres = basepos.Path.from_arrays(path.points / 1000, path.normals, units="m")
    np.testing.assert_allclose(metres.points, path.points, atol=1e-9)


def test_score_bases_agrees_with_plan_base():
    best = np.array(basepos.plan(SCENARIO1, no_map=True, grid=(5, 10, 10))["best"]["position_mm"])
    rng = np.random.default_rng(7)
    bases = best + rng.uniform(-600, 600, size=(100, 3))
    scored = basepos.score_bases(SCENARIO1, bases)
    assert 0 < scored["feasible"].sum() < 100, "a mix of feasible and infeasible bases"
    for i, b in enumerate(bases):
        want = cli("plan", SCENARIO1, "--base={},{},{}".format(*b))
        assert scored["feasible"][i] == want["feasible"]
        if want["feasible"]:
            np.testing.assert_array_equal(scored["xi"][i], want["xi"])
            assert scored["pose"][i] == -1 and scored["reason"][i] == ""
        else:
            assert scored["reason"][i] == want["failure"]["reason"]
            assert scored["pose"][i] == (want["failure"]["pose"] if want["failure"]["pose"] is not None else -1)
            assert np.isnan(scored["xi"][i]).all()


def test_score_bases_with_yaw_agrees_with_plan_base():
    best = basepos.plan(SCENARIO1, no_map=True, grid=(5, 10, 10))["best"]["position_mm"]
    bases = np.array([[*best, yaw] for yaw in (-30.0, 0.0, 15.0, 90.0)])
    scored = basepos.score_bases(SCENARIO1, bases)
    for i, b in enumerate(bases):
        want = cli("plan", SCENARIO1, "--base={},{},{},{}".format(*b))
        assert scored["feasible"][i] == want["feasible"]


def test_plan_writes_the_robot_program_the_cli_writes(tmp_path):
    module = tmp_path / "p.mod"
    answer = basepos.plan(SCENARIO1, no_map=True, rapid=module, rapid_tool_load="7.5")
    assert answer["best"] is not None
    cli_module = tmp_path / "cli.mod"
    done = subprocess.run([binary(), "plan", SCENARIO1, "--no-map", "--rapid", str(cli_module),
                           "--rapid-tool-load", "7.5"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    ours, theirs = module.read_text().splitlines(), cli_module.read_text().splitlines()
    assert ours[1] == "  ! Written by: basepos.plan (Python)"
    assert ours[0] == theirs[0] and ours[2:] == theirs[2:], "the same module but its origin"
    with pytest.raises(ValueError, match="tool's load"):
        basepos.plan(SCENARIO1, no_map=True, rapid=tmp_path / "x.mod")


def test_cover_writes_the_station_files_the_cli_writes(tmp_path, small_map):
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    answer = basepos.cover(SCENARIO4, map=small_map, out_dir=ours, rapid_tool_load="7.5")
    done = subprocess.run([binary(), "cover", SCENARIO4, "--map", small_map, "--out-dir",
                           str(theirs), "--rapid-tool-load", "7.5"], capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr
    names = sorted(p.name for p in ours.iterdir())
    assert names == sorted(p.name for p in theirs.iterdir()) and "cover-files.txt" in names
    assert [s["path_file"] for s in answer["stations"]] == [
        str(ours / f"station_{k + 1:02}.csv") for k in range(len(answer["stations"]))]
    for name in names:
        a, b = (ours / name).read_text(), (theirs / name).read_text()
        if name.endswith(".json"):
            assert untimed(json.loads(a)) == untimed(json.loads(b)), name
            continue
        # The header names what wrote the file (and the folder it was written to).
        strip = lambda t: [l for l in t.splitlines() if "basepos" not in l and str(tmp_path) not in l]
        assert strip(a) == strip(b), name


def test_score_bases_applies_a_yaw_rule_as_plan_base_does():
    best = basepos.plan(SCENARIO1, no_map=True, grid=(5, 10, 10))["best"]["position_mm"]
    bases = np.array([best, [best[0] + 300.0, best[1], best[2]]])
    for rule in ("face", "40"):
        scored = basepos.score_bases(SCENARIO1, bases, yaw=rule)
        for i, b in enumerate(bases):
            want = cli("plan", SCENARIO1, "--base={},{},{}".format(*b), "--yaw", rule)
            assert scored["feasible"][i] == want["feasible"]
            if want["feasible"]:
                np.testing.assert_array_equal(scored["xi"][i], want["xi"])
    unturned = basepos.score_bases(SCENARIO1, bases)
    turned = basepos.score_bases(SCENARIO1, bases, yaw="40")
    assert not np.array_equal(unturned["xi"], turned["xi"], equal_nan=True), "the yaw is applied"
    with pytest.raises(ValueError, match="several|yaws"):
        basepos.score_bases(SCENARIO1, bases, yaw="0,90,10")
    with pytest.raises(ValueError, match="column 4"):
        basepos.score_bases(SCENARIO1, np.array([[*best, 0.0]]), yaw="face")


@pytest.mark.parametrize("bad, words", [
    (np.zeros((4, 2)), "shape"),
    (np.array([[0.0, 0.0, np.nan]]), "not a finite number"),
    (np.array([["a", "b", "c"]]), "real numbers"),
    ([[1, 2, 3, 4, 5]], "shape"),
])
def test_bad_bases_raise_value_error_naming_the_argument(bad, words):
    with pytest.raises(ValueError, match=f"^bases: .*{words}"):
        basepos.score_bases(SCENARIO1, bad)


def test_bad_arrays_elsewhere_name_their_argument():
    p = np.zeros((3, 3))
    with pytest.raises(ValueError, match="^normals: required"):
        basepos.Path.from_arrays(p)
    with pytest.raises(ValueError, match=r"^normals: .*not a finite number"):
        basepos.Path.from_arrays(p, np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="^normals: 2 rows for 3 points"):
        basepos.Path.from_arrays(p, np.ones((2, 3)))
    with pytest.raises(ValueError, match="^strokes: .*whole numbers"):
        basepos.Path.from_arrays(p, np.ones((3, 3)), strokes=np.array([0.5, 1, 2]))
    with pytest.raises(ValueError, match="^points: row 1: .*no direction"):
        basepos.Path.from_arrays(p, np.array([[0, 0, 1], [0, 0, 0], [0, 0, 1]]))
    with pytest.raises(ValueError, match="^q_deg: shape"):
        basepos.Robot().fk([0, 0, 0])
    with pytest.raises(ValueError, match="^q_deg: .*real numbers"):
        basepos.Robot().fk(np.array(["0"] * 6))
    with pytest.raises(ValueError, match="^pose: not a rigid transform"):
        basepos.Robot().ik(np.ones((4, 4)))


def test_bad_options_and_files_raise_with_the_cli_messages(tmp_path):
    with pytest.raises(ValueError, match="--no-mapp"):
        basepos.plan(SCENARIO1, no_mapp=True)
    with pytest.raises(ValueError, match="--grid 3,5: expected 3 comma-separated numbers"):
        basepos.plan(SCENARIO1, grid=(3, 5))
    with pytest.raises(ValueError, match="^report: not an option from Python"):
        basepos.plan(SCENARIO1, report="x.html")
    with pytest.raises(OSError, match="no-such.csv"):
        basepos.plan(tmp_path / "no-such.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,z,yaw,pitch,roll\n1,2,3,0,0\n")
    with pytest.raises(ValueError, match=f"^{bad}:2: "):
        basepos.read_path(bad)
    with pytest.raises(ValueError, match="units: this Path was read already"):
        basepos.plan(basepos.read_path(SCENARIO1), units="m")


def test_notes_are_warnings(small_map):
    targets = basepos.read_path(BLADE)
    with pytest.warns(UserWarning, match="--target-spacing 50 mm"):
        basepos.check(targets, spray="round", target_spacing=50, map=small_map, grid=(2, 3, 3))


def test_robot_kinematics_equal_the_cli():
    robot = basepos.Robot()
    q = [10.0, 20.0, -15.0, 30.0, 40.0, -50.0]
    tcp = robot.fk(q)
    done = subprocess.run([binary(), "robot", "fk", *map(str, q), "--format", "json"],
                          capture_output=True, text=True, check=True)
    want = json.loads(done.stdout)["tcp"]
    np.testing.assert_allclose(tcp[:3, 3], want["position_mm"], atol=1e-9)
    branches = robot.ik(tcp)
    assert branches.shape[1] == 6 and len(branches) >= 1
    assert min(np.abs(b - q).max() for b in branches) < 1e-6
    for b in branches:
        np.testing.assert_allclose(robot.fk(b), tcp, atol=1e-6)
    robot_file = REPO / "data/robots/irb5500.toml"
    assert basepos.Robot(robot_file).path == str(robot_file)


def test_a_urdf_robot_plans_as_the_cli_does():
    urdf = REPO / "data/robots/urdf/abb_irb5400_support/urdf/irb5400.urdf"
    overlay = REPO / "data/robots/urdf/irb5400_overlay.toml"
    robot = basepos.Robot(urdf, overlay=overlay)
    assert "overlay=" in repr(robot)
    done = subprocess.run([binary(), "robot", "fk", "1", "2", "3", "4", "5", "6", "--robot", str(urdf),
                           "--robot-overlay", str(overlay), "--format", "json"],
                          capture_output=True, text=True, check=True)
    want = json.loads(done.stdout)["tcp"]
    np.testing.assert_allclose(robot.fk([1, 2, 3, 4, 5, 6])[:3, 3], want["position_mm"], atol=1e-9)
    want = cli("plan", SCENARIO1, "--no-map", "--robot", urdf, "--robot-overlay", overlay)
    got = basepos.plan(SCENARIO1, no_map=True, robot=robot)
    assert want["best"] is not None
    assert untimed(got) == untimed(want)


def test_the_readme_example_is_the_script_and_runs():
    script = REPO / "crates/python/examples/floor_lattice.py"
    readme = (REPO / "README.md").read_text()
    assert "python crates/python/examples/floor_lattice.py" in readme
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", "import sys; sys.modules['matplotlib'] = None; "
                           f"exec(open({str(script)!r}).read())"],
                          cwd=REPO, capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].endswith("of 3721 bases paint the whole path"), lines[0]
    feasible = int(lines[0].split()[0])
    assert feasible > 0 and len(lines) == 1 + feasible


def test_the_gil_is_released_while_rust_computes():
    import threading
    xs, ys = np.meshgrid(np.linspace(-3000, 3000, 150), np.linspace(-3000, 3000, 150))
    bases = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 600.0)])
    worker = threading.Thread(target=basepos.score_bases, args=(SCENARIO1, bases))
    worker.start()
    spins = 0
    while worker.is_alive():
        spins += 1
    # Holding the GIL for the whole call would leave this loop a handful of turns.
    assert spins > 10_000


def booth_file(tmp_path, small_map, name="hood_roof_overhead_pair.toml"):
    """An example booth with absolute paths and the small map for each robot."""
    text = (REPO / "data/booths" / name).read_text()
    text = text.replace('"car/', f'"{REPO / "data/booths/car"}/')
    text = text.replace("[[robot]]", f'[[robot]]\nmap = "{small_map}"')
    out = tmp_path / name
    out.write_text(text)
    return out


def test_booth_equals_the_cli_and_writes_its_programs(tmp_path, small_map):
    file = booth_file(tmp_path, small_map)
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    answer = basepos.booth(file, out_dir=ours, rapid_tool_load="7.5")
    assert untimed(answer) == untimed(cli("booth", file, "--quiet"))
    assert answer["interlocks"] and answer["min_robot_distance_mm"] >= answer["clearance_mm"]
    done = subprocess.run([binary(), "booth", file, "--out-dir", str(theirs), "--rapid-tool-load",
                           "7.5", "--quiet"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in ours.iterdir())
    assert names == sorted(p.name for p in theirs.iterdir()) == [
        "overhead_left.mod", "overhead_right.mod"]
    strip = lambda t: [l for l in t.splitlines() if "Written by" not in l]
    for name in names:
        assert strip((ours / name).read_text()) == strip((theirs / name).read_text()), name


def test_a_bad_booth_file_raises_with_the_cli_message(tmp_path, small_map):
    file = booth_file(tmp_path, small_map)
    file.write_text(file.read_text().replace('yaw = "face"', 'yaw = "face"\ncolour = "red"', 1))
    with pytest.raises(ValueError, match=r"\[\[robot\]\] 1: unknown key `colour`"):
        basepos.booth(file)


def study_variants(tmp_path, small_map):
    """12 variants of the overhead pair: 3 rail offsets x 2 heights x 1 or 2 robots."""
    file = booth_file(tmp_path, small_map)
    vary = {"rail_offset_mm": [700, 900, 1100], "rail_height_mm": [3300, 3450], "robots": [1, 2]}
    return basepos.study.grid(file, vary=vary, out_dir=tmp_path / "variants")


def without_times(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_a_study_gives_the_same_rows_serially_in_processes_and_on_ray(tmp_path, small_map):
    variants = study_variants(tmp_path, small_map)
    assert len(variants) == 12
    serial = basepos.study.run(variants)
    assert [r["variant"] for r in serial] == [v["variant"] for v in variants]
    assert all(r["robots"] in (1, 2) and (r["feasible"] or r["error"]) for r in serial)
    # A one-robot row is the booth of that robot alone, as basepos.booth plans it.
    one = next(r for r, v in zip(serial, variants) if v["params"]["robots"] == 1 and r["feasible"])
    again = basepos.booth(next(v["file"] for v in variants if v["variant"] == one["variant"]))
    assert again["cycle_s"] == one["cycle_s"] and one["min_robot_distance_mm"] is None
    # Spawned, not forked: a forked child of a process whose Rust thread pool runs has no
    # threads behind that pool.
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert without_times(basepos.study.run(variants, executor=pool)) == without_times(serial)
    if os.environ.get("BASEPOS_STUDY_RAY") != "required":
        pytest.importorskip("ray")
    import ray
    from ray.util.multiprocessing import Pool
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        with Pool(processes=2) as pool:
            on_ray = basepos.study.run(variants, executor=pool)
    finally:
        ray.shutdown()
    assert without_times(on_ray) == without_times(serial)


def test_a_variant_that_fails_has_its_error_in_its_row_and_the_study_goes_on(tmp_path, small_map):
    variants = study_variants(tmp_path, small_map)[:3]
    pathlib.Path(variants[1]["file"]).write_text("[[robot]]\ncolour = 1\n")
    rows = basepos.study.run(variants)
    assert "unknown key `colour`" in rows[1]["error"] and rows[1]["feasible"] is False
    assert rows[1]["cycle_s"] is None
    assert rows[0]["error"] == "" or "interlock" in rows[0]["error"]
    assert rows[2]["variant"] == variants[2]["variant"]
    out = tmp_path / "rows.csv"
    basepos.study.write(rows, out)
    lines = out.read_text().splitlines()
    assert lines[0].startswith("rail_offset_mm,rail_height_mm,robots,variant,feasible") and len(lines) == 4


def test_grid_refuses_what_it_cannot_vary(tmp_path, small_map):
    file = booth_file(tmp_path, small_map)
    with pytest.raises(ValueError, match="unknown parameter 'colour'"):
        basepos.study.grid(file, vary={"colour": [1]})
    with pytest.raises(ValueError, match="robots=3: the booth file has 2 robots"):
        basepos.study.grid(file, vary={"robots": [3]})
