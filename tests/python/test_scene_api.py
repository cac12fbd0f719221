"""The Python scene and planning API (``tetherplan.Scene`` / ``tetherplan.Path``), through the
bindings: load errors with their status codes and messages, closed handles, state checks
(single and batched), margins, planner options, determinism and path properties."""

import math
import pathlib

import numpy as np
import pytest

import tetherplan as tp
from tetherplan import lowlevel as ll
from tetherplan.scene import PLAN_STATUSES, STATE_RULES

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
TUNNEL = SCENARIOS / "tunnel" / "scenario.yaml"
NAMES = ("tunnel", "inclined_hole", "yaw_slot", "sag_gap", "corridor_turn")

# Valid in tunnel, 10 cm before the bulkhead at x = 0: collides once the body grows by 5 cm.
NEAR_WALL = [-0.1, 0.0, 1.9, math.pi / 2, 0.7, 0.0]


@pytest.fixture(scope="module")
def tunnel():
    return tp.Scene.load(TUNNEL)


@pytest.fixture(scope="module")
def tunnel_path(tunnel):
    path = tunnel.plan(seed=3)
    assert path.status == "solved", path.status
    return path


def minimal_yaml(rope_length="1.2", extra=""):
    return (f"name: scratch\nrope_length: {rope_length}\nuav_radius: 0.08\n"
            "bounds: {min: [-5, -5, -5], max: [5, 5, 5]}\ndistance: [0.3, 1.1]\n"
            f"{extra}start: [-4, 0, 0, 0, 0.5, 0]\ngoal: [4, 0, 0, 0, 0.5, 0]\n")


def load_error(path) -> tp.TetherplanError:
    with pytest.raises(tp.TetherplanError) as info:
        tp.Scene.load(path)
    return info.value


# ---- loading ------------------------------------------------------------------------------------


def test_every_shipped_scenario_loads():
    for name in NAMES:
        scene = tp.Scene.load(SCENARIOS / name / "scenario.yaml")
        assert scene.name == name
        assert scene.is_valid(scene.start) and scene.rule(scene.start) == "valid"
        assert scene.is_valid(scene.goal) and scene.rule(scene.goal) == "valid"
        assert scene.info.obstacle_count == len(scene.obstacle_meshes()) >= 2


def test_load_missing_file_is_io_error(tmp_path):
    missing = tmp_path / "nope" / "scenario.yaml"
    error = load_error(missing)
    assert error.code == ll.Status.TP_ERR_IO and error.code.name == "TP_ERR_IO"
    assert error.code_name == "TP_ERR_IO"
    assert isinstance(error, ll.TetherplanIOError)
    assert str(missing) in error.message and "no such file" in error.message
    assert "tp_scene_load" in error.message
    assert str(error).startswith("[TP_ERR_IO] ")
    # a directory is not a scenario file either
    assert load_error(tmp_path).code.name == "TP_ERR_IO"


def test_load_malformed_yaml_is_parse_error(tmp_path):
    bad = tmp_path / "broken.yaml"
    bad.write_text("name: [unclosed\nrope_length: 1.2\n")
    error = load_error(bad)
    assert error.code.name == "TP_ERR_PARSE" and isinstance(error, ll.ParseError)
    assert str(bad) in error.message and "YAML" in error.message
    listing = tmp_path / "list.yaml"
    listing.write_text("- 1\n- 2\n")
    error = load_error(listing)
    assert error.code.name == "TP_ERR_PARSE" and "mapping" in error.message


@pytest.mark.parametrize("text, key, words", [
    (minimal_yaml(rope_length="-1.5"), "'rope_length'", ["-1.5"]),
    (minimal_yaml(rope_length="long"), "'rope_length'", ["'long'"]),
    (minimal_yaml(extra="colour: blue\n"), "'colour'", ["unknown key"]),
    (minimal_yaml(extra="theta_deg: [10, -10]\n"), "'theta_deg'", []),
    (minimal_yaml(extra="distance: [0.3, 1.3]\n").replace("distance: [0.3, 1.1]\n", ""),
     "'distance'", ["rope_length"]),
    (minimal_yaml(extra="planner: {seed: 1.5}\n"), "'planner.seed'", ["integer"]),
    (minimal_yaml(extra="planner: {time_limit_s: -2}\n"), "'planner.time_limit_s'", []),
    (minimal_yaml(extra="limits: {v_max: 0}\n"), "'limits.v_max'", ["[0.001, 1000]"]),
    (minimal_yaml(extra="obstacles:\n  - mesh: no_such_mesh.stl\n"), "'obstacles[0].mesh'",
     ["no_such_mesh.stl"]),
    (minimal_yaml().replace("start: [-4, 0, 0, 0, 0.5, 0]", "start: [-9, 0, 0, 0, 0.5, 0]"),
     "'start'", ["outside bounds"]),
    (minimal_yaml().replace("start: [-4, 0, 0, 0, 0.5, 0]", "start: [-4, 0, 0, 0.5]"),
     "'start'", ["6 numbers"]),
    (minimal_yaml().replace("uav_radius: 0.08\n", ""), "'uav_radius'", ["required"]),
])
def test_load_bad_value_is_invalid_argument_naming_file_and_key(tmp_path, text, key, words):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    error = load_error(bad)
    assert error.code.name == "TP_ERR_INVALID_ARGUMENT", error
    assert isinstance(error, ll.InvalidArgumentError)
    assert str(bad) in error.message and f"key {key}" in error.message, error.message
    for word in words:
        assert word in error.message, error.message


def test_load_rejects_unknown_planner_algorithm(tmp_path):
    bad = tmp_path / "algorithm.yaml"
    bad.write_text(minimal_yaml(extra="planner: {algorithm: no_such_planner}\n"))
    error = load_error(bad)
    assert error.code.name == "TP_ERR_INVALID_ARGUMENT"
    assert "'planner.algorithm'" in error.message and "no_such_planner" in error.message


def test_minimal_scenario_without_obstacles(tmp_path):
    good = tmp_path / "empty.yaml"
    good.write_text(minimal_yaml())
    scene = tp.Scene.load(str(good))  # str and Path both work
    assert scene.name == "scratch" and scene.info.obstacle_count == 0
    assert scene.obstacle_meshes() == []
    assert scene.is_valid([0, 0, 0, 0, 0.5, 0])


def test_load_rejects_non_paths():
    for bad in (None, 3):
        with pytest.raises(TypeError):
            tp.Scene.load(bad)


# ---- scene properties ---------------------------------------------------------------------------


def test_scene_properties(tunnel):
    info = tunnel.info
    assert tunnel.name == "tunnel" and tunnel.rope_length == 1.2
    np.testing.assert_array_equal(tunnel.start, [-1.0, 1.2, 1.9, math.pi / 2, 0.7, 0.0])
    np.testing.assert_array_equal(tunnel.goal, [3.0, -1.2, 0.8, math.pi / 2, 0.7, 0.0])
    assert list(info.bounds_min) == [-1.5, -3.0, 0.0] and list(info.bounds_max) == [3.5, 3.0, 3.0]
    assert (info.limits.distance_min, info.limits.distance_max) == (0.3, 1.1)
    assert info.limits.theta_max == pytest.approx(math.radians(60), abs=1e-15)
    assert tunnel.body_options == {"uav_radius": 0.08, "horizontal_offset": 0.05,
                                   "thickness": 0.1, "vertical_margin": 0.03, "directions": 24}
    meshes = tunnel.obstacle_meshes()
    assert len(meshes) == 2
    for vertices, triangles in meshes:
        assert vertices.dtype == np.float64 and vertices.shape[1] == 3
        assert triangles.dtype == np.int32 and triangles.shape[1] == 3
        assert triangles.min() >= 0 and triangles.max() < len(vertices)
    np.testing.assert_allclose(meshes[1][0].min(axis=0), [0, -4, 0], atol=1e-9)
    np.testing.assert_allclose(meshes[1][0].max(axis=0), [2, 4, 4], atol=1e-9)


# ---- closed handles -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_obstacle_reports_of_the_shipped_scenes_drop_nothing(name):
    scene = tp.Scene.load(SCENARIOS / name / "scenario.yaml")
    reports = scene.obstacle_reports()
    assert len(reports) == scene.info.obstacle_count
    for report, (vertices, triangles) in zip(reports, scene.obstacle_meshes(), strict=True):
        assert report["triangles_dropped"] == 0
        assert report["triangles"] == report["triangles_read"] == len(triangles)
        assert report["vertices"] == len(vertices)
        assert report["vertices_welded"] == 3 * len(triangles) - len(vertices)  # STL corners
        assert report["closed"] is True
        np.testing.assert_array_equal(report["bounds_min"], vertices.min(axis=0))
        np.testing.assert_array_equal(report["bounds_max"], vertices.max(axis=0))


def test_obstacle_report_index_out_of_range(tunnel):
    with pytest.raises(ll.InvalidArgumentError, match="obstacle index 2 out of range"):
        tunnel.obstacle_report(2)


def test_closed_scene_refuses_use():
    scene = tp.Scene.load(TUNNEL)
    start = scene.start
    scene.close()
    scene.close()  # idempotent
    assert scene.closed and "closed" in repr(scene)
    for use in (lambda: scene.info, lambda: scene.name, lambda: scene.check(start),
                lambda: scene.is_valid(start), lambda: scene.rule(start),
                lambda: scene.obstacle_meshes(), lambda: scene.with_margin(0.02),
                lambda: scene.plan(), lambda: scene.plan_options()):
        with pytest.raises(ValueError, match="Scene is closed"):
            use()
    with pytest.raises(ValueError, match="closed"):
        with scene:
            pass


def test_closed_path_refuses_use(tmp_path):
    scene = tp.Scene.load(TUNNEL)
    path = scene.plan(seed=2)
    assert path.status == "solved"
    with path:
        assert len(path.formation) >= 2
    assert path.closed
    for use in (lambda: path.status, lambda: path.failed_rule, lambda: path.solved,
                lambda: path.formation, lambda: path.uav1, lambda: path.uav2,
                lambda: path.stats, lambda: path.save(tmp_path / "p.json")):
        with pytest.raises(ValueError, match="Path is closed"):
            use()
    assert not (tmp_path / "p.json").exists()
    # flying a closed path is refused as well
    with pytest.raises(ValueError, match="Path is closed"):
        tp.simulate(scene, path)


def test_path_outlives_its_scene():
    scene = tp.Scene.load(TUNNEL)
    path = scene.plan(seed=2)
    start, goal = scene.start, scene.goal
    scene.close()
    assert path.status == "solved" and path.scene_name == "tunnel" and path.rope_length == 1.2
    np.testing.assert_array_equal(path.formation[0], start)
    np.testing.assert_array_equal(path.formation[-1], goal)


# ---- state checks -------------------------------------------------------------------------------


def test_rule_and_is_valid(tunnel):
    start = tunnel.start
    cases = {
        "valid": start,
        "non_finite": np.r_[start[:5], np.nan],
        "out_of_bounds": np.r_[10.0, start[1:]],
        "distance_below_min": np.r_[start[:4], 0.2, 0.0],
        "distance_above_max": np.r_[start[:4], 1.15, 0.0],
        "theta_below_min": np.r_[start[:5], math.radians(-75)],
        "theta_above_max": np.r_[start[:5], math.radians(75)],
        "collision": [-1.4, 0.0, 0.1, math.pi / 2, 0.7, 0.0],
    }
    for rule, state in cases.items():
        assert tunnel.rule(state) == rule, (rule, state)
        assert tunnel.is_valid(state) == (rule == "valid")
    assert tunnel.rule(tunnel.goal) == "valid" and tunnel.is_valid(tunnel.goal)
    assert tunnel.rule(list(start)) == "valid"  # lists work
    with pytest.raises(ValueError, match=r"state must have shape \(6,\)"):
        tunnel.rule(np.zeros((2, 6)))
    with pytest.raises(ValueError):
        tunnel.is_valid(start[:5])


def test_check_batch_matches_single(tunnel):
    rng = np.random.default_rng(4)
    info = tunnel.info
    lo = np.r_[info.bounds_min[:], -math.pi, 0.25, -1.2]
    hi = np.r_[info.bounds_max[:], math.pi, 1.15, 1.2]
    states = rng.uniform(lo, hi, size=(300, 6))
    states[:3] = [tunnel.start, tunnel.goal, NEAR_WALL]
    states[3, 2] = np.inf
    rules = tunnel.check(states)
    assert rules.dtype == np.int32 and rules.shape == (300,)
    singles = np.array([tunnel.check(s) for s in states])
    np.testing.assert_array_equal(rules, singles)
    assert [STATE_RULES[r] for r in rules[:4]] == ["valid", "valid", "valid", "non_finite"]
    assert len(set(rules.tolist())) >= 4  # the sample exercises several rules
    # a single state gives a scalar, a (1, 6) batch an array
    single = tunnel.check(tunnel.start)
    assert np.ndim(single) == 0 and single == 0
    assert tunnel.check(tunnel.start[None, :]).shape == (1,)
    assert tunnel.check(np.empty((0, 6))).shape == (0,)
    # non-contiguous and integer input is converted
    np.testing.assert_array_equal(tunnel.check(np.repeat(states[:5], 2, axis=1)[:, ::2]),
                                  rules[:5])
    assert tunnel.check([0, 0, 1, 0, 1, 0]) == tunnel.check([0.0, 0.0, 1.0, 0.0, 1.0, 0.0])
    for bad in (np.zeros((4, 5)), np.zeros((6, 1)), np.zeros((2, 3, 6))):
        with pytest.raises(ValueError, match=r"states must have shape \(n, 6\)"):
            tunnel.check(bad)
    with pytest.raises(TypeError):
        tunnel.check(np.zeros(6, dtype=bool))


# ---- margins ------------------------------------------------------------------------------------


def test_with_margin_grows_the_body(tunnel):
    grown = tunnel.with_margin(0.05)
    base, body = tunnel.body_options, grown.body_options
    for key in ("uav_radius", "horizontal_offset", "vertical_margin"):
        assert body[key] == pytest.approx(base[key] + 0.05, abs=1e-15)
    assert body["thickness"] >= base["thickness"] + 0.05
    assert grown.name == tunnel.name and grown.rope_length == tunnel.rope_length
    np.testing.assert_array_equal(grown.start, tunnel.start)
    assert tunnel.rule(NEAR_WALL) == "valid"
    assert grown.rule(NEAR_WALL) == "collision"
    # everything valid in the grown scene is valid in the base scene
    rng = np.random.default_rng(5)
    states = rng.uniform([-1.5, -1, 0.3, -math.pi, 0.3, -0.5], [3.5, 1, 2.5, math.pi, 1.0, 0.5],
                         size=(400, 6))
    in_grown = grown.check(states) == 0
    assert in_grown.any()
    assert (tunnel.check(states)[in_grown] == 0).all()
    assert tunnel.with_margin(0).rule(NEAR_WALL) == "valid"
    for bad in (-0.01, float("nan"), float("inf")):
        with pytest.raises(tp.TetherplanError) as info:
            tunnel.with_margin(bad)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT" and "margin" in info.value.message
    with pytest.raises(TypeError):
        tunnel.with_margin("0.05")


# ---- planning -----------------------------------------------------------------------------------


def test_plan_is_deterministic_for_a_seed(tunnel):
    first = tunnel.plan(planner="rrt", seed=11)
    second = tunnel.plan(planner="rrt", seed=11)
    assert first.status == second.status == "solved"
    np.testing.assert_array_equal(first.formation, second.formation)
    np.testing.assert_array_equal(first.uav1, second.uav1)


def test_path_properties(tunnel, tunnel_path):
    path = tunnel_path
    assert path.status == "solved" and path.solved and path.failed_rule == "valid"
    assert path.scene_name == "tunnel" and path.rope_length == 1.2
    formation, uav1, uav2 = path.formation, path.uav1, path.uav2
    assert formation.dtype == np.float64 and formation.ndim == 2 and formation.shape[1] == 6
    assert len(formation) >= 2 and uav1.shape == uav2.shape == (len(formation), 3)
    np.testing.assert_array_equal(formation[0], tunnel.start)
    np.testing.assert_array_equal(formation[-1], tunnel.goal)
    assert (tunnel.check(formation) == 0).all()
    for state, p1, p2 in zip(formation, uav1, uav2, strict=True):
        q1, q2 = tp.decompose(state)
        np.testing.assert_allclose(p1, q1, atol=1e-12)
        np.testing.assert_allclose(p2, q2, atol=1e-12)
        np.testing.assert_allclose(tp.compose(p1, p2)[4:], state[4:], atol=1e-12)

    stats = path.stats
    assert isinstance(stats, tp.PlanStats)
    assert 0 < stats.planning_time < 10 + 1
    assert 0 <= stats.simplification_time <= 1 + 1
    assert isinstance(stats.validity_checks, int) and stats.validity_checks > 0
    assert stats.raw_waypoints >= 2 and isinstance(stats.simplification_reverted, bool)
    if not stats.simplification_reverted:
        assert stats.raw_waypoints >= len(formation)
    for length, points in ((stats.uav1_length, uav1), (stats.uav2_length, uav2)):
        polyline = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
        straight = np.linalg.norm(points[-1] - points[0])
        # measured along the interpolated formation motion, so at least the polyline
        assert polyline * (1 - 1e-9) <= length <= 1.5 * polyline
        assert length >= straight


def test_path_save_and_load(tmp_path, tunnel_path):
    out = tmp_path / "path.json"
    tunnel_path.save(out)
    data = tp.load_path_json(out)
    assert data["status"] == "solved"
    np.testing.assert_allclose(data["formation"], tunnel_path.formation, rtol=0, atol=1e-12)
    with pytest.raises(tp.TetherplanError) as info:
        tunnel_path.save(tmp_path / "missing" / "path.json")
    assert info.value.code.name == "TP_ERR_IO"
    assert not (tmp_path / "missing").exists()


def test_path_provenance_is_what_the_json_records(tmp_path, tunnel, tunnel_path):
    planned = tunnel_path.provenance
    assert planned == {"library_version": tp.version(), "origin": "planned", "planner": "rrt",
                       "seed": 3, "time_limit_s": tunnel.plan_options().time_limit,
                       "simplify": True, "simplify_time_s": tunnel.plan_options().simplify_time,
                       "max_checks": 0,
                       "motion_resolution_m": tunnel.plan_options().motion_resolution}
    budgeted = tunnel.plan(planner="rrtconnect", seed=5, simplify=False, max_checks=10**6)
    assert (budgeted.provenance["planner"], budgeted.provenance["seed"],
            budgeted.provenance["simplify"], budgeted.provenance["max_checks"]) == \
        ("rrtconnect", 5, False, 10**6)
    given = tp.Path.from_formation(tunnel, tunnel_path.formation, motion_resolution=0.0625)
    assert given.provenance == {"library_version": tp.version(), "origin": "given_waypoints",
                                **dict.fromkeys(("planner", "seed", "time_limit_s", "simplify",
                                                 "simplify_time_s", "max_checks")),
                                "motion_resolution_m": 0.0625}
    for path in (tunnel_path, budgeted, given):
        path.save(tmp_path / "path.json")
        assert tp.load_path_json(tmp_path / "path.json")["provenance"] == path.provenance


def test_invalid_endpoints_are_outcomes(tunnel):
    path = tunnel.plan(start=[10.0, 0.0, 1.0, 0.0, 0.7, 0.0])
    assert path.status == "invalid_start" and not path.solved
    assert path.failed_rule == "out_of_bounds"
    assert path.formation.shape == (0, 6) and path.uav1.shape == (0, 3)
    goal = np.r_[tunnel.goal[:4], 1.15, 0.0]
    path = tunnel.plan(goal=goal)
    assert path.status == "invalid_goal" and path.failed_rule == "distance_above_max"
    with pytest.raises(tp.TetherplanError) as info:
        tp.simulate(tunnel, path)
    assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT"
    assert "solved" in info.value.message and "invalid_goal" in info.value.message
    assert set(PLAN_STATUSES) >= {path.status}


def test_plan_options(tunnel):
    options = tunnel.plan_options()
    assert options.version == ll.TP_PLAN_OPTIONS_VERSION
    assert options.algorithm == b"rrt" and options.time_limit == 10 and options.seed == 1
    assert options.override_endpoints == 0
    options = tunnel.plan_options(planner="prm", time_limit=2.5, seed=9, simplify=False,
                                  motion_resolution=0.02, simplify_time=0.5)
    assert (options.algorithm, options.time_limit, options.seed, options.simplify,
            options.motion_resolution, options.simplify_time) == (b"prm", 2.5, 9, 0, 0.02, 0.5)
    # one endpoint given: the other is the scenario's
    options = tunnel.plan_options(goal=NEAR_WALL)
    assert options.override_endpoints == 1
    assert list(options.start) == list(tunnel.start) and list(options.goal) == NEAR_WALL


@pytest.mark.parametrize("kwargs, error, words", [
    ({"planner": 5}, TypeError, ["planner"]),
    ({"planner": b"rrt"}, TypeError, ["planner"]),
    ({"planner": "no_such_planner"}, "TP_ERR_INVALID_ARGUMENT", ["no_such_planner", "rrtconnect"]),
    ({"time_limit": -1.0}, "TP_ERR_INVALID_ARGUMENT", ["time_limit"]),
    ({"time_limit": 0.0}, "TP_ERR_INVALID_ARGUMENT", ["time_limit"]),
    ({"time_limit": float("nan")}, "TP_ERR_INVALID_ARGUMENT", ["time_limit"]),
    ({"time_limit": "10"}, TypeError, ["time_limit"]),
    ({"seed": -1}, ValueError, ["seed"]),
    ({"seed": 2 ** 32}, ValueError, ["seed"]),
    ({"seed": 1.5}, TypeError, ["seed"]),
    ({"motion_resolution": 0.0}, "TP_ERR_INVALID_ARGUMENT", ["motion_resolution"]),
    ({"simplify_time": -1.0}, "TP_ERR_INVALID_ARGUMENT", ["simplify_time"]),
    ({"start": [0, 0, 1]}, ValueError, ["start"]),
    ({"goal": [0, 0, 1, 0, 0.7, float("nan")]}, "TP_ERR_INVALID_ARGUMENT", ["goal[5]"]),
    ({"colour": "blue"}, TypeError, ["colour"]),
])
def test_plan_option_validation(tunnel, kwargs, error, words):
    if isinstance(error, str):
        with pytest.raises(tp.TetherplanError) as info:
            tunnel.plan(**kwargs)
        assert info.value.code.name == error
        message = info.value.message
        assert "tp_plan" in message
    else:
        with pytest.raises(error) as info:
            tunnel.plan(**kwargs)
        message = str(info.value)
    for word in words:
        assert word in message, message


def test_overrides_replace_file_values_and_are_validated_by_key(tmp_path):
    from tetherplan import Scene, TetherplanError

    file = SCENARIOS / "tunnel" / "scenario.yaml"
    scene = Scene.load(file, overrides={"rope_length": 1.5, "distance": [0.3, 1.3],
                                        "body.vertical_margin": 0.05, "distance[0]": "0.4"})
    assert scene.rope_length == 1.5
    assert (scene.info.limits.distance_min, scene.info.limits.distance_max) == (0.4, 1.3)
    assert scene.body_options["vertical_margin"] == 0.05
    assert Scene.load(file, overrides={}).rope_length == 1.2
    with pytest.raises(TetherplanError, match="key 'body.colour' unknown key"):
        Scene.load(file, overrides={"body.colour": 1})
    # The dependent-value rule: distance is not clamped below a shorter rope.
    with pytest.raises(TetherplanError, match="key 'distance' must be below rope_length = 0.9"
                                              r".*with the overrides rope_length=0.9"):
        Scene.load(file, overrides={"rope_length": 0.9})


@pytest.mark.parametrize("text", ["not json at all", "[1, 2, 3]"])
def test_load_path_json_names_a_file_that_is_not_a_path_json(tmp_path, text):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    with pytest.raises(ValueError, match=r"bad\.json: not a path JSON"):
        tp.load_path_json(bad)
