"""End-to-end planning on the shipped scenarios, checked independently.

* every scenario, the default planner (rrt), seeds 1..20, 10 s: all solved, the path runs from
  exactly the start to exactly the goal, uav1/uav2 are the decomposition of the formation, and
  every path passes ``dense_check`` (numpy, no V body: rope points and UAV spheres against the
  triangles at 1 cm of UAV motion);
* the path JSON round-trips and is written atomically;
* invalid start / goal, an unreachable goal (a sealed box), bad scenario files;
* the command line (``scripts/tetherplan``).

The OMPL-Python reference pipeline is tested in test_ompl_reference.py.
"""

import concurrent.futures
import json
import os
import pathlib
import struct
import subprocess
import sys
import threading

import numpy as np
import pytest
import yaml

import tetherplan as tp

import dense_check

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "tetherplan"
SCENARIOS = dense_check.scenario_paths()
SEEDS = range(1, 21)
# A time limit no run that solves comes near (they take well under a second here, a few under
# AddressSanitizer on a loaded machine): a slow build is not a failure, only slower. (A check
# budget, once the package passes one on, would make these runs independent of the clock.)
TIME_LIMIT_S = 60.0
# The seed loop plans one request at a time: the time limit is wall-clock, so requests side by
# side on a small machine would slow each other into spurious timeouts.
WORKERS = 1


def test_scenarios_are_shipped():
    assert {"tunnel", "inclined_hole"} <= set(SCENARIOS), sorted(SCENARIOS)
    assert len(SCENARIOS) >= 5, sorted(SCENARIOS)


@pytest.fixture(scope="module")
def scenes():
    return {name: tp.Scene.load(path) for name, path in SCENARIOS.items()}


@pytest.fixture(scope="module")
def checkers(scenes):
    return {name: dense_check.DenseChecker.from_scene(scene) for name, scene in scenes.items()}


def plan_record(scene, **options):
    """Plans and copies the result out of the Path handle."""
    path = scene.plan(**options)
    with path:
        record = {"status": path.status, "formation": path.formation, "uav1": path.uav1,
                  "uav2": path.uav2, "stats": path.stats}
        if record["status"] in ("invalid_start", "invalid_goal"):
            record["failed_rule"] = path.failed_rule
    return record


# ---- the 20-seed runs ------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_rrt_solves_every_seed_with_a_dense_checked_path(name, scenes, checkers):
    scene, checker = scenes[name], checkers[name]
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        runs = dict(zip(SEEDS, pool.map(
            lambda seed: plan_record(scene, planner="rrt", time_limit=TIME_LIMIT_S, seed=seed),
            SEEDS), strict=True))
    times = np.array([r["stats"].planning_time + r["stats"].simplification_time
                      for r in runs.values()])
    print(f"\n[{name}] rrt, {len(runs)} seeds: "
          f"{sum(r['status'] == 'solved' for r in runs.values())} solved; time to solution "
          f"median {np.median(times):.2f} s, max {times.max():.2f} s")
    failed = {seed: r["status"] for seed, r in runs.items() if r["status"] != "solved"}
    assert not failed, f"{name}: not solved within {TIME_LIMIT_S} s: {failed}"
    problems = []
    for seed, r in runs.items():
        f = r["formation"]
        assert f.ndim == 2 and f.shape[1] == 6 and len(f) >= 2, (seed, f.shape)
        np.testing.assert_allclose(f[0], scene.start, rtol=0, atol=1e-9, err_msg=f"seed {seed}")
        np.testing.assert_allclose(f[-1], scene.goal, rtol=0, atol=1e-9, err_msg=f"seed {seed}")
        assert r["uav1"].shape == r["uav2"].shape == (len(f), 3)
        decomposed = [tp.decompose(s) for s in f]
        np.testing.assert_allclose(r["uav1"], [p for p, _ in decomposed], rtol=0, atol=1e-12)
        np.testing.assert_allclose(r["uav2"], [q for _, q in decomposed], rtol=0, atol=1e-12)
        assert not r["stats"].simplification_reverted or r["stats"].raw_waypoints == len(f)
        report = checker.check(f)
        if not report.ok:
            problems.append(f"seed {seed}: {report.summary()}")
    worst = min((checker.check(r["formation"]) for r in list(runs.values())[:3]),
                key=lambda rep: rep.min_uav_clearance_m)
    print(f"  e.g. {worst.summary()}")
    assert not problems, "\n".join(problems)


def test_same_seed_same_path(scenes):
    scene = scenes["tunnel"]
    # simplification stops on its own well before this limit too, so the clock cuts neither
    a = plan_record(scene, seed=3, time_limit=TIME_LIMIT_S, simplify_time=TIME_LIMIT_S)
    b = plan_record(scene, seed=3, time_limit=TIME_LIMIT_S, simplify_time=TIME_LIMIT_S)
    assert a["status"] == b["status"] == "solved"
    np.testing.assert_array_equal(a["formation"], b["formation"])


def test_dense_check_catches_the_naive_path(scenes, checkers):
    """The checker is not vacuous: the straight start -> goal segment collides everywhere."""
    for name, scene in scenes.items():
        report = checkers[name].check(np.array([scene.start, scene.goal]))
        assert not report.ok, name
        assert report.first_violation.rule in ("uav_clearance", "uav_inside", "rope_inside")
        assert checkers[name].check(np.array([scene.start, scene.start])).ok, name


# ---- path JSON ------------------------------------------------------------------------------

def test_path_json_round_trip_and_atomic_replace(scenes, tmp_path):
    scene = scenes["tunnel"]
    path = scene.plan(seed=1, time_limit=TIME_LIMIT_S)
    assert path.status == "solved"
    target = tmp_path / "path.json"
    # an existing, larger file is replaced whole (a new inode, no stale tail)
    target.write_text("x" * 1_000_000)
    old_inode = target.stat().st_ino
    path.save(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]  # no temporary left
    assert target.stat().st_ino != old_inode
    raw = json.loads(target.read_text())
    assert raw["status"] == "solved" and raw["scenario"] == scene.name
    assert raw["rope_length"] == scene.rope_length
    data = tp.load_path_json(target)
    np.testing.assert_array_equal(data["formation"], path.formation)  # %.17g: exact
    np.testing.assert_array_equal(data["uav1"], path.uav1)
    np.testing.assert_array_equal(data["uav2"], path.uav2)
    stats = path.stats
    assert data["stats"]["validity_checks"] == stats.validity_checks
    assert data["stats"]["planning_time_s"] == stats.planning_time
    assert data["stats"]["uav1_path_length_m"] == stats.uav1_length
    # saving again replaces the file with identical content
    first = target.read_bytes()
    path.save(target)
    assert target.read_bytes() == first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]


def test_path_json_readers_never_see_a_partial_file(scenes, tmp_path):
    """While one thread saves two different paths over and over, another keeps reading: every
    read is one of the two complete files."""
    scene = scenes["tunnel"]
    paths = [scene.plan(seed=s, time_limit=TIME_LIMIT_S) for s in (1, 2)]
    target = tmp_path / "path.json"
    paths[0].save(target)
    expected = set()
    for p in paths:
        p.save(tmp_path / "reference.json")
        expected.add((tmp_path / "reference.json").read_bytes())
    (tmp_path / "reference.json").unlink()
    stop = threading.Event()
    seen, bad = [], []

    def reader():
        while not stop.is_set():
            content = target.read_bytes()
            seen.append(content)
            if content not in expected:
                bad.append(content[:80])

    thread = threading.Thread(target=reader)
    thread.start()
    try:
        for i in range(200):
            paths[i % 2].save(target)
    finally:
        stop.set()
        thread.join()
    assert len(seen) > 10 and not bad, (len(seen), bad[:3])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]


def test_path_json_concurrent_saves_stay_atomic(scenes, tmp_path):
    scene = scenes["tunnel"]
    paths = [scene.plan(seed=s, time_limit=TIME_LIMIT_S) for s in (1, 2)]
    target = tmp_path / "path.json"
    expected = set()
    for p in paths:
        p.save(target)
        expected.add(target.read_bytes())
    errors, bad = [], []
    stop = threading.Event()

    def writer(p):
        for _ in range(300):
            try:
                p.save(target)
            except tp.TetherplanError as error:
                errors.append(error.message)

    def reader():
        while not stop.is_set():
            content = target.read_bytes()
            if content not in expected:
                bad.append(len(content))

    threads = [threading.Thread(target=writer, args=(p,)) for p in paths]
    watcher = threading.Thread(target=reader)
    watcher.start()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stop.set()
    watcher.join()
    assert not errors, f"{len(errors)} of 600 saves failed, e.g. {errors[0]}"
    assert not bad, f"readers saw {len(bad)} incomplete files (sizes {bad[:5]})"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]


def test_path_json_error_names_the_file_and_leaves_nothing(scenes, tmp_path):
    path = scenes["tunnel"].plan(seed=1, time_limit=TIME_LIMIT_S)
    missing = tmp_path / "no_such_dir" / "path.json"
    with pytest.raises(tp.TetherplanError) as error:
        path.save(missing)
    assert str(missing) in error.value.message
    directory = tmp_path / "a_directory"
    directory.mkdir()
    with pytest.raises(tp.TetherplanError) as error:
        path.save(directory)
    assert str(directory) in error.value.message
    assert directory.is_dir() and not any(directory.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_directory"]


# ---- invalid endpoints and unreachable goals -----------------------------------------------------

def wall_state(scene, checker):
    """A formation centred in the tunnel's bulkhead (x in [0, 0.1], |y| > 0.65)."""
    state = scene.start.copy()
    state[:3] = [0.05, 2.0, 1.5]
    p1, p2 = dense_check.uav_positions(state[None])
    # independently: UAV spheres reach into the wall
    assert checker.distances(np.concatenate([p1, p2])).min() < scene.body_options["uav_radius"]
    return state


def test_invalid_start_and_goal(scenes, checkers):
    scene, checker = scenes["tunnel"], checkers["tunnel"]
    wall = wall_state(scene, checker)
    r = plan_record(scene, start=wall, time_limit=1.0)
    assert (r["status"], r["failed_rule"]) == ("invalid_start", "collision")
    assert len(r["formation"]) == 0 and r["stats"].validity_checks >= 1
    r = plan_record(scene, goal=wall, time_limit=1.0)
    assert (r["status"], r["failed_rule"]) == ("invalid_goal", "collision")
    assert len(r["formation"]) == 0
    outside = scene.start.copy()
    outside[0] = scene.info.bounds_min[0] - 0.5
    r = plan_record(scene, start=outside, time_limit=1.0)
    assert (r["status"], r["failed_rule"]) == ("invalid_start", "out_of_bounds")
    too_wide = scene.goal.copy()
    too_wide[4] = scene.info.limits.distance_max + 0.05
    r = plan_record(scene, goal=too_wide, time_limit=1.0)
    assert (r["status"], r["failed_rule"]) == ("invalid_goal", "distance_above_max")


def box_shell(lo, hi, inward=False):
    """12 triangles of an axis-aligned box, outward (or inward) facing."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], dtype=float)
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
             (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    tris = v[np.array(faces)]
    return tris[:, [0, 2, 1]] if inward else tris


def write_binary_stl(path, tris):
    tris = np.asarray(tris, dtype=np.float32)
    with open(path, "wb") as f:
        f.write(b"tetherplan test mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            n = np.cross(t[1] - t[0], t[2] - t[0])
            n = n / (np.linalg.norm(n) or 1.0)
            f.write(struct.pack("<12fH", *n, *t.ravel(), 0))


def write_scenario(directory, **overrides):
    """A small scenario in ``directory``: start in the open, goal in the middle of a sealed
    hollow box (outer shell outward, inner shell inward, 0.1 m walls)."""
    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    sealed = np.concatenate([box_shell((1.2, -0.7, 0.2), (2.8, 0.7, 1.8)),
                             box_shell((1.3, -0.6, 0.3), (2.7, 0.6, 1.7), inward=True)])
    write_binary_stl(directory / "sealed_box.stl", sealed)
    data = {
        "name": "sealed_goal", "rope_length": 1.2, "uav_radius": 0.08,
        "body": {"horizontal_offset": 0.05, "thickness": 0.1, "vertical_margin": 0.03},
        "bounds": {"min": [-1.0, -1.5, 0.0], "max": [3.5, 1.5, 2.5]},
        "distance": [0.3, 1.1], "theta_deg": [-60.0, 60.0],
        "obstacles": [{"mesh": "sealed_box.stl"}],
        "start": [0.0, 0.0, 1.2, 0.0, 0.5, 0.0],
        "goal": [2.0, 0.0, 1.2, 0.0, 0.5, 0.0],
        "planner": {"algorithm": "rrt", "time_limit_s": 2.0, "seed": 1, "simplify": True},
    }
    data.update(overrides)
    path = directory / "scenario.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_sealed_goal_is_reported_not_solved(tmp_path):
    scene = tp.Scene.load(write_scenario(tmp_path))
    checker = dense_check.DenseChecker.from_scene(scene)
    # the goal is free (the cavity is not inside the obstacle), yet sealed off
    assert scene.rule(scene.goal) == "valid" and scene.rule(scene.start) == "valid"
    assert not checker.inside(np.array([scene.goal[:3]]))[0]
    for planner in ("rrt", "rrtconnect"):
        # The search ends on its budget of checks, not on the clock (the 600 s limit is never
        # reached), so the outcome is the same at any machine speed.
        r = plan_record(scene, planner=planner, time_limit=600.0, seed=1, max_checks=3000)
        assert r["status"] in ("timeout", "approximate"), (planner, r["status"])
        # The budget bounds the search's queries (one iteration of overshoot); the simplifier
        # and the re-check of an approximate path come on top.
        assert 3000 <= r["stats"].validity_checks, planner
        if r["status"] == "approximate":
            np.testing.assert_allclose(r["formation"][0], scene.start, atol=1e-9)
            assert checker.check(r["formation"]).ok


# ---- bad scenario files ----------------------------------------------------------------------

def tunnel_yaml():
    data = yaml.safe_load(SCENARIOS["tunnel"].read_text())
    for obstacle in data["obstacles"]:
        obstacle["mesh"] = str((SCENARIOS["tunnel"].parent / obstacle["mesh"]).resolve())
    return data


def bad_cases(tmp_path):
    empty = tmp_path / "empty.stl"
    write_binary_stl(empty, np.zeros((0, 3, 3)))

    def missing_mesh(d):
        d["obstacles"][0]["mesh"] = "no_such_mesh.stl"

    def empty_mesh(d):
        d["obstacles"][1]["mesh"] = str(empty)

    def distance_max_at_rope_length(d):
        d["distance"] = [0.3, d["rope_length"]]

    def start_outside_bounds(d):
        d["start"] = [d["bounds"]["max"][0] + 1.0] + d["start"][1:]

    def unknown_key(d):
        d["colour"] = "red"

    def unknown_nested_key(d):
        d["planner"]["iterations"] = 5

    return [(missing_mesh, "obstacles[0].mesh"), (empty_mesh, "obstacles[1].mesh"),
            (distance_max_at_rope_length, "distance"), (start_outside_bounds, "start"),
            (unknown_key, "colour"), (unknown_nested_key, "planner.iterations")]


@pytest.mark.parametrize("case", range(6))
def test_bad_scenario_file_names_file_and_key(tmp_path, case):
    edit, key = bad_cases(tmp_path)[case]
    data = tunnel_yaml()
    edit(data)
    path = tmp_path / f"{edit.__name__}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(tp.TetherplanError) as error:
        tp.Scene.load(path)
    message = error.value.message
    assert str(path) in message, message
    assert f"'{key}'" in message, message


def test_missing_scenario_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(tp.TetherplanError) as error:
        tp.Scene.load(path)
    assert str(path) in error.value.message


# ---- the command line --------------------------------------------------------------------------

def run_cli(tmp_path, *args):
    """scripts/tetherplan with this interpreter as its ``python3`` (the script prefers the
    project's .venv and falls back to python3 on PATH)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    shim = bin_dir / "python3"
    if not shim.exists():  # a script, not a symlink: a venv's python finds its pyvenv.cfg
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
        shim.chmod(0o755)
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, env=env,
                          timeout=120)


def test_cli_plan_writes_the_path_and_one_summary_line(tmp_path):
    out = tmp_path / "out" / "tunnel.json"
    done = run_cli(tmp_path, "plan", SCENARIOS["tunnel"], "--out", out, "--seed", 2,
                   "--time-limit", TIME_LIMIT_S)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 1 and "tunnel: solved" in lines[0] and str(out) in lines[0], lines
    assert "Traceback" not in done.stderr
    data = tp.load_path_json(out)
    assert data["status"] == "solved" and len(data["formation"]) >= 2
    assert sorted(p.name for p in out.parent.iterdir()) == ["tunnel.json"]


@pytest.mark.parametrize("kind", ["missing file", "unknown key", "bad mesh"])
def test_cli_bad_scenario_exits_1_without_traceback(tmp_path, kind):
    if kind == "missing file":
        scenario = tmp_path / "missing.yaml"
    else:
        data = tunnel_yaml()
        if kind == "unknown key":
            data["colour"] = "red"
        else:
            data["obstacles"][0]["mesh"] = "no_such_mesh.stl"
        scenario = tmp_path / "bad.yaml"
        scenario.write_text(yaml.safe_dump(data))
    done = run_cli(tmp_path, "plan", scenario, "--out", tmp_path / "p.json")
    assert done.returncode == 1, (done.returncode, done.stdout, done.stderr)
    assert "Traceback" not in done.stderr and done.stdout == ""
    assert done.stderr.startswith("tetherplan: ") and str(scenario) in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert not (tmp_path / "p.json").exists()


@pytest.mark.parametrize("command,options", [("plan", ["--out", "--planner", "--time-limit",
                                                        "--seed", "--no-simplify"]),
                                              ("view", ["--png", "--html"])])
def test_cli_help(tmp_path, command, options):
    done = run_cli(tmp_path, command, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: tetherplan {command}")
    for option in options:
        assert option in done.stdout
    assert "scenario" in done.stdout
