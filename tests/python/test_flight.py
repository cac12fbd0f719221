"""Trajectories, synchronized execution, MPC and the closed-loop flight, through the Python API.

* ``Trajectory.minimum_snap`` against an independent numpy oracle (the min-snap QP solved as a
  dense KKT system), waypoints, rest at both ends;
* ``trajectory_pair``: one time line, v_max / a_max on dense samples;
* ``Sync.lookup`` recovers the time of a leader position;
* ``Mpc`` at hover and its argument checks;
* ``simulate`` on every shipped scenario, judged from the written sim.csv (not the summary);
* the ``fly`` command line.
"""

import math
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import tetherplan as tp
from tetherplan.scene import STATE_RULES

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = {p.parent.name: p for p in sorted((ROOT / "scenarios").glob("*/scenario.yaml"))}
SHIPPED = ("tunnel", "inclined_hole", "yaw_slot", "sag_gap", "corridor_turn")
TRACKING_MARGIN_M = 0.02
G = 9.81

# Flight acceptance, per UAV, from sim.csv
RMS_MAX_M = 0.03
ERROR_MAX_M = 0.10
DISTANCE_ERROR_MAX_M = 0.05
COLLISION_RULES = (STATE_RULES.index("collision"), STATE_RULES.index("inside_obstacle"))


# ---- the min-snap oracle ------------------------------------------------------------------------


def _derivative_row(tau: float, order: int) -> np.ndarray:
    """d^order/dtau^order of [1, tau, ..., tau^7]."""
    row = np.zeros(8)
    for i in range(order, 8):
        row[i] = math.factorial(i) / math.factorial(i - order) * tau ** (i - order)
    return row


def _snap_hessian(duration: float) -> np.ndarray:
    """H with c^T H c = ∫_0^T (p''''(tau))^2 dtau for p = Σ c_i tau^i."""
    h = np.zeros((8, 8))
    for i in range(4, 8):
        for j in range(4, 8):
            ci = math.factorial(i) / math.factorial(i - 4)
            cj = math.factorial(j) / math.factorial(j - 4)
            power = i + j - 7
            h[i, j] = ci * cj * duration ** power / power
    return h


def min_snap_oracle(waypoints, durations):
    """Per-segment coefficients (M, 8, 3) in local time minimising Σ ∫|p''''|² subject to the
    waypoints at the knots, rest (derivatives 1..3 zero) at both ends and C³ at interior knots:
    one dense KKT system per axis."""
    waypoints = np.asarray(waypoints, dtype=float)
    m = len(durations)
    n = 8 * m
    hessian = np.zeros((n, n))
    for k, duration in enumerate(durations):
        hessian[8 * k:8 * k + 8, 8 * k:8 * k + 8] = _snap_hessian(duration)
    rows, rhs = [], []

    def constraint(entries, value):
        row = np.zeros(n)
        for k, vector in entries:
            row[8 * k:8 * k + 8] += vector
        rows.append(row)
        rhs.append(value)

    zero = np.zeros(3)
    for k, duration in enumerate(durations):
        constraint([(k, _derivative_row(0.0, 0))], waypoints[k])
        constraint([(k, _derivative_row(duration, 0))], waypoints[k + 1])
    for order in (1, 2, 3):
        constraint([(0, _derivative_row(0.0, order))], zero)
        constraint([(m - 1, _derivative_row(durations[-1], order))], zero)
        for k in range(1, m):
            constraint([(k - 1, _derivative_row(durations[k - 1], order)),
                        (k, -_derivative_row(0.0, order))], zero)
    a, b = np.array(rows), np.array(rhs)
    kkt = np.block([[2 * hessian, a.T], [a, np.zeros((len(a), len(a)))]])
    solution = np.linalg.solve(kkt, np.vstack([np.zeros((n, 3)), b]))
    return solution[:n].reshape(m, 8, 3)


def evaluate_oracle(coefficients, durations, times, order=0):
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    out = []
    for t in times:
        k = min(np.searchsorted(starts, t, side="right") - 1, len(durations) - 1)
        out.append(_derivative_row(t - starts[k], order) @ coefficients[k])
    return np.array(out)


# ---- Trajectory.minimum_snap --------------------------------------------------------------------


@pytest.mark.parametrize("waypoints, durations", [
    ([[0, 0, 1], [1.0, 0.5, 1.4]], [1.5]),
    ([[0, 0, 1], [1.0, 0.5, 1.2], [2.0, -0.5, 1.0]], [1.0, 2.0]),
    ([[-1, 1.2, 1.9], [-0.6, 0, 1.2], [2.4, 0, 1.2], [3, -1.2, 0.8]], [1.3, 3.1, 1.6]),
])
def test_minimum_snap_matches_numpy_oracle(waypoints, durations):
    trajectory = tp.Trajectory.minimum_snap(waypoints, durations)
    oracle = min_snap_oracle(waypoints, durations)
    assert trajectory.duration == pytest.approx(sum(durations), abs=1e-12)
    np.testing.assert_array_equal(trajectory.durations, durations)
    times = np.linspace(0, sum(durations), 401)
    np.testing.assert_allclose(trajectory.evaluate(times),
                               evaluate_oracle(oracle, durations, times), rtol=0, atol=1e-6)
    for order in range(1, 7):  # the oracle's C³ constraints give C⁶ at the optimum, as documented
        np.testing.assert_allclose(trajectory.evaluate(times, derivative=order),
                                   evaluate_oracle(oracle, durations, times, order),
                                   rtol=0, atol=1e-6 * 10 ** order)


def test_minimum_snap_hits_waypoints_and_rests_at_both_ends():
    rng = np.random.default_rng(7)
    waypoints = rng.uniform(-2, 2, size=(6, 3))
    durations = rng.uniform(0.5, 2.0, size=5)
    trajectory = tp.Trajectory.minimum_snap(waypoints, durations)
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    np.testing.assert_allclose(trajectory.evaluate(knots), waypoints, rtol=0, atol=1e-9)
    for order in (1, 2, 3):
        np.testing.assert_allclose(trajectory.evaluate([0.0, knots[-1]], derivative=order),
                                   np.zeros((2, 3)), rtol=0, atol=1e-8)
    # C⁶ through the interior knots (the minimiser's natural continuity)
    for knot in knots[1:-1]:
        for order in range(7):
            before = trajectory.evaluate(knot - 1e-9, derivative=order)
            after = trajectory.evaluate(knot + 1e-9, derivative=order)
            np.testing.assert_allclose(before, after, rtol=1e-5, atol=1e-5 * 10 ** order)
    # scalar times give (3,), clamping outside [0, T]
    assert trajectory.evaluate(0.3).shape == (3,)
    np.testing.assert_array_equal(trajectory.evaluate(-1.0), trajectory.evaluate(0.0))
    np.testing.assert_array_equal(trajectory.evaluate(knots[-1] + 5),
                                  trajectory.evaluate(knots[-1]))


def test_minimum_snap_rejects_bad_input():
    good = [[0, 0, 0], [1, 0, 0], [2, 1, 0]]
    with pytest.raises(ValueError, match="durations must have 2 entries"):
        tp.Trajectory.minimum_snap(good, [1.0])
    with pytest.raises(ValueError, match="waypoints must have shape"):
        tp.Trajectory.minimum_snap([[0, 0], [1, 1]], [1.0])
    for waypoints, durations, words in (
            ([[0, 0, 0]], [], "at least 2"),
            ([[0, 0, 0], [1, np.nan, 0], [2, 1, 0]], [1.0, 1.0], "not finite"),
            (good, [1.0, 0.0], "duration"),
            (good, [-1.0, 1.0], "duration"),
            (good, [1.0, np.inf], "duration")):
        with pytest.raises(tp.TetherplanError) as info:
            tp.Trajectory.minimum_snap(waypoints, durations)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT" and words in info.value.message
    trajectory = tp.Trajectory.minimum_snap(good, [1.0, 1.0])
    for derivative in (8, 9, -1):
        with pytest.raises(tp.TetherplanError, match="derivative"):
            trajectory.evaluate(0.5, derivative=derivative)
    with pytest.raises(tp.TetherplanError, match="not finite"):
        trajectory.evaluate([0.1, np.nan])


# ---- trajectory_pair ----------------------------------------------------------------------------


def test_trajectory_pair_shares_durations_and_respects_limits():
    rng = np.random.default_rng(3)
    w1 = np.cumsum(rng.uniform(-1, 1, size=(7, 3)), axis=0)
    w2 = w1 + rng.uniform(-0.3, 0.3, size=w1.shape) + [0.6, 0, 0]
    v_max, a_max = 0.8, 1.5
    t1, t2 = tp.trajectory_pair(w1, w2, v_max=v_max, a_max=a_max)
    np.testing.assert_array_equal(t1.durations, t2.durations)
    assert t1.duration == t2.duration
    knots = np.concatenate([[0.0], np.cumsum(t1.durations)])
    np.testing.assert_allclose(t1.evaluate(knots), w1, atol=1e-8)
    np.testing.assert_allclose(t2.evaluate(knots), w2, atol=1e-8)
    times = np.linspace(0, t1.duration, 20001)
    dt = times[1] - times[0]
    peak_v = peak_a = 0.0
    for trajectory in (t1, t2):
        p = trajectory.evaluate(times)
        v = trajectory.evaluate(times, derivative=1)
        a = trajectory.evaluate(times, derivative=2)
        # the derivatives are those of the positions
        np.testing.assert_allclose(np.gradient(p, dt, axis=0)[1:-1], v[1:-1], atol=1e-4)
        np.testing.assert_allclose(np.gradient(v, dt, axis=0)[1:-1], a[1:-1], atol=1e-3)
        peak_v = max(peak_v, np.linalg.norm(v, axis=1).max())
        peak_a = max(peak_a, np.linalg.norm(a, axis=1).max())
    assert peak_v <= v_max * (1 + 1e-6) and peak_a <= a_max * (1 + 1e-6)
    # stretched no more than needed: one limit is (nearly) active
    assert max(peak_v / v_max, peak_a / a_max) > 0.99


def test_trajectory_pair_rejects_bad_input():
    w = np.array([[0, 0, 1], [1, 0, 1], [2, 0, 1]], dtype=float)
    with pytest.raises(ValueError, match="differ in length"):
        tp.trajectory_pair(w, w[:2])
    for kwargs in ({"v_max": 0.0}, {"a_max": -1.0}, {"v_max": float("nan")}):
        with pytest.raises(tp.TetherplanError) as info:
            tp.trajectory_pair(w, w + 0.5, **kwargs)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT"
    with pytest.raises(tp.TetherplanError, match="at least 2"):
        tp.trajectory_pair(w[:1], w[:1])


# ---- Sync ---------------------------------------------------------------------------------------


def test_sync_lookup_recovers_time():
    rng = np.random.default_rng(11)
    w1 = np.cumsum(rng.uniform(0.2, 1.0, size=(6, 3)) * [1, rng.choice([-1, 1]), 0.3], axis=0)
    w2 = w1 + [0.0, 0.7, 0.0]
    leader, follower = tp.trajectory_pair(w1, w2, v_max=1.0, a_max=2.0)
    sync = tp.Sync(leader, follower, tolerance=1e-7)
    times = np.sort(rng.uniform(0, leader.duration, size=200))
    worst_position = worst_time = 0.0
    for t in times:
        found, command, exact = sync.lookup(leader.evaluate(t))
        assert exact
        worst_position = max(worst_position,
                             np.linalg.norm(leader.evaluate(found) - leader.evaluate(t)))
        np.testing.assert_allclose(command, follower.evaluate(found), atol=1e-9)
        if np.linalg.norm(leader.evaluate(t, derivative=1)) > 0.05:  # t well defined
            worst_time = max(worst_time, abs(found - t))
    assert worst_position <= 1e-6
    assert worst_time <= 1e-5
    with pytest.raises(ValueError, match="leader_waypoint must have shape"):
        sync.lookup([0.0, 0.0])
    with pytest.raises(tp.TetherplanError, match="not finite"):
        sync.lookup([0.0, np.nan, 0.0])
    with pytest.raises(tp.TetherplanError, match="tolerance"):
        tp.Sync(leader, follower, tolerance=0.0)


# ---- Mpc ----------------------------------------------------------------------------------------


def test_mpc_at_hover():
    mpc = tp.Mpc()
    steps = mpc.horizon_steps + 1
    x0 = np.array([0.3, -0.2, 1.0, 0, 0, 0, 0, 0])
    result = mpc.solve(x0, np.tile(x0, (steps, 1)))
    np.testing.assert_allclose(result["u0"], [G, 0, 0], atol=1e-3)
    assert result["cost"] >= 0 and result["evaluations"] >= 1
    # a reference above: climb with more thrust; back at hover after reset
    up = np.tile(x0 + [0, 0, 0.5, 0, 0, 0, 0, 0], (steps, 1))
    assert mpc.solve(x0, up)["u0"][0] > G + 0.1
    mpc.reset()
    np.testing.assert_allclose(mpc.solve(x0, np.tile(x0, (steps, 1)))["u0"], [G, 0, 0], atol=1e-3)
    other = np.tile(x0[:3] + [0.7, 0, 0], (steps, 1))
    np.testing.assert_allclose(mpc.solve(x0, np.tile(x0, (steps, 1)), other)["u0"], [G, 0, 0],
                               atol=1e-2)
    short = tp.Mpc(horizon_steps=5, step=0.05)
    np.testing.assert_allclose(short.solve(x0, np.tile(x0, (6, 1)))["u0"], [G, 0, 0], atol=1e-3)


def test_mpc_rejects_wrong_shapes_and_options():
    mpc = tp.Mpc(horizon_steps=10)
    x0 = np.zeros(8)
    reference = np.zeros((11, 8))
    for bad_x0 in (np.zeros(7), np.zeros((1, 8))):
        with pytest.raises(ValueError, match="x0 must have shape"):
            mpc.solve(bad_x0, reference)
    for bad_reference in (np.zeros((10, 8)), np.zeros((11, 7)), np.zeros(8)):
        with pytest.raises(ValueError, match="reference must have shape"):
            mpc.solve(x0, bad_reference)
    with pytest.raises(ValueError, match="other_uav must have shape"):
        mpc.solve(x0, reference, np.zeros((11, 2)))
    with pytest.raises(tp.TetherplanError, match="not finite"):
        mpc.solve(np.r_[np.nan, x0[1:]], reference)
    with pytest.raises(TypeError, match="unknown MPC option"):
        tp.Mpc(horizon=10)
    with pytest.raises(ValueError, match="state_weight must have shape"):
        tp.Mpc(state_weight=[1.0] * 7)
    for options in ({"horizon_steps": 0}, {"step": 0.0}, {"algorithm": 7},
                    {"thrust_max": 0.0}):
        with pytest.raises(tp.TetherplanError) as info:
            tp.Mpc(**options)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT"


# ---- simulate on every shipped scenario ---------------------------------------------------------


def test_every_scenario_is_shipped():
    assert set(SHIPPED) <= set(SCENARIOS), sorted(SCENARIOS)


@pytest.fixture(scope="module")
def planned():
    """name -> (scene, path) planned with the body grown by the tracking margin, seed 1; each
    scenario's default planner settings. Planned once, on first use."""
    cache = {}

    def get(name):
        if name not in cache:
            scene = tp.Scene.load(SCENARIOS[name])
            path = scene.with_margin(TRACKING_MARGIN_M).plan(seed=1)
            if path.status != "solved":
                limit = scene.plan_options().time_limit
                pytest.fail(f"{name}: with_margin({TRACKING_MARGIN_M}).plan(seed=1) did not solve "
                            f"within the scenario's {limit:g} s: {path.status}"
                            + (f" ({path.failed_rule})" if path.status.startswith("invalid")
                               else ""), pytrace=False)
            cache[name] = (scene, path)
        return cache[name]

    return get


def read_sim_csv(flight, directory: pathlib.Path):
    sim = directory / "sim.csv"
    trajectory = directory / "trajectory.csv"
    flight.save_csv(sim, trajectory)
    assert sim.exists() and trajectory.exists()
    data = np.genfromtxt(sim, delimiter=",", names=True)
    assert list(data.dtype.names) == flight.columns + flight.rope_columns
    return data


def tracking_errors(data):
    errors = []
    for uav in ("1", "2"):
        p = np.column_stack([data[f"{axis}{uav}"] for axis in "xyz"])
        r = np.column_stack([data[f"r{axis}{uav}"] for axis in "xyz"])
        errors.append(np.linalg.norm(p - r, axis=1))
    return errors


@pytest.mark.parametrize("name", SHIPPED)
def test_simulate_without_disturbance(name, planned, tmp_path):
    scene, path = planned(name)
    flight = tp.simulate(scene, path)
    assert flight.valid, f"{name}: {flight.problem}"
    assert flight.problem == ""
    data = read_sim_csv(flight, tmp_path)
    assert len(data) > 100 and np.all(np.diff(data["t"]) > 0)
    # the CSV is the log and the rope log (10 significant digits)
    np.testing.assert_allclose(np.column_stack([data[n] for n in data.dtype.names]),
                               np.hstack([flight.log, flight.rope_log]), rtol=1e-8, atol=1e-9,
                               equal_nan=True)
    # the defaults fly the dynamic rope and the scenario's plant, and neither rope nor UAVs touch
    rope = flight.rope_summary
    assert (rope["rope"], rope["plant"], rope["monitored"], rope["nodes"]) == (
        "dynamic", "scenario", True, 20)
    assert rope["rope_collisions"] == 0 and rope["uav_collisions"] == 0, f"{name}: {rope}"
    log = dict(zip(flight.rope_columns, flight.rope_log.T, strict=True))
    assert rope["deviation_max"] == log["rope_deviation_m"].max() > 0
    assert rope["clearance_min"] == log["rope_clearance_m"].min() > 0
    assert rope["outside_body_max"] == log["rope_outside_body_m"].max()
    assert rope["outside_body_samples"] == int((log["rope_outside_body_m"] > 0).sum())
    assert rope["tension_max"] == [log["tension1_n"].max(), log["tension2_n"].max()]
    nodes = flight.rope_nodes
    assert nodes.shape == (len(data), 1 + 3 * rope["nodes"])
    np.testing.assert_array_equal(nodes[:, 0], flight.log[:, 0])

    rules = data["rule"].astype(int)
    collided = np.isin(rules, COLLISION_RULES)
    assert not collided.any(), (
        f"{name}: {collided.sum()} collision samples, first at t = {data['t'][collided][0]:.2f} s")
    assert (data["taut"] == 0).all(), f"{name}: {int((data['taut'] != 0).sum())} taut samples"
    for uav, error in zip((1, 2), tracking_errors(data), strict=True):
        rms = math.sqrt(np.mean(error ** 2))
        assert rms <= RMS_MAX_M, f"{name}: UAV{uav} tracking RMS {100 * rms:.2f} cm"
        assert error.max() <= ERROR_MAX_M, (
            f"{name}: UAV{uav} tracking max {100 * error.max():.2f} cm")
    distance_error = np.abs(data["d"] - data["d_ref"])
    assert distance_error.max() <= DISTANCE_ERROR_MAX_M, (
        f"{name}: |d - d_ref| up to {100 * distance_error.max():.2f} cm")

    # the summary agrees with its own log
    summary = flight.summary
    assert summary["collisions"] == 0 and summary["taut_samples"] == 0
    errors = tracking_errors(data)
    for i in range(2):
        assert summary["position_error_max"][i] == pytest.approx(errors[i].max(), abs=1e-8)
    # the flown trajectories start and end at the path's UAV waypoints
    for uav, points in ((1, path.uav1), (2, path.uav2)):
        trajectory = flight.trajectory(uav)
        assert trajectory.duration == pytest.approx(summary["flight_time"], abs=1e-9)
        np.testing.assert_allclose(trajectory.evaluate(0.0), points[0], atol=1e-9)
        np.testing.assert_allclose(trajectory.evaluate(trajectory.duration), points[-1], atol=1e-9)


@pytest.mark.parametrize("name", SHIPPED)
def test_simulate_with_disturbance(name, planned, tmp_path):
    scene, path = planned(name)
    fractions = []
    flight = tp.simulate(scene, path, disturbance=True, progress=fractions.append)
    assert flight.valid, f"{name}: {flight.problem}"
    # repair rounds fly again from the start, but the progress never goes back (FlyPath)
    assert fractions and fractions[-1] == 1.0 and np.all(np.diff(fractions) >= 0)
    data = read_sim_csv(flight, tmp_path)
    collided = np.isin(data["rule"].astype(int), COLLISION_RULES)
    assert not collided.any(), (
        f"{name} (disturbed): {collided.sum()} collision samples, first at "
        f"t = {data['t'][collided][0]:.2f} s")
    assert flight.summary["collisions"] == 0


def test_plan_and_fly_is_the_two_steps_in_one(planned):
    """tp_fly_plan plans in the grown scene and flies: the same path as with_margin().plan()
    and the same flight as simulate() of it, value for value."""
    scene, _ = planned("tunnel")
    # Limits never reached: both plans end on their own, the same at any machine speed.
    settings = {"seed": 1, "time_limit": 3600.0, "simplify_time": 3600.0}
    path = scene.with_margin(TRACKING_MARGIN_M).plan(**settings)
    one_path, one_flight = tp.plan_and_fly(scene, settings, tracking_margin=TRACKING_MARGIN_M)
    assert one_path.status == "solved" and one_flight is not None
    np.testing.assert_array_equal(one_path.formation, path.formation)
    flight = tp.simulate(scene, path, tracking_margin=TRACKING_MARGIN_M)
    timed = [i for i, c in enumerate(flight.columns) if not c.startswith("mpc_ms")]
    np.testing.assert_array_equal(one_flight.log[:, timed], flight.log[:, timed])
    # An unsolvable request gives the path's outcome and no flight.
    start = scene.start.copy()
    start[2] = -50.0  # below the bounds
    no_path, no_flight = tp.plan_and_fly(scene, {"start": start})
    assert no_path.status == "invalid_start" and no_flight is None


def test_simulate_rejects_bad_options(planned):
    scene, path = planned("tunnel")
    with pytest.raises(TypeError, match="unknown simulation option"):
        tp.simulate(scene, path, colour="blue")
    for options in ({"tracking_margin": -0.01}, {"physics_rate": 0.0}, {"v_max": 0.0},
                    {"position_noise": -1.0}):
        with pytest.raises(tp.TetherplanError) as info:
            tp.simulate(scene, path, **options)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT", options
    with pytest.raises(ValueError, match="wind must have shape"):
        tp.simulate(scene, path, wind=[0.1, 0.0])
    with pytest.raises(ValueError, match="rope must be one of static, dynamic"):
        tp.simulate(scene, path, rope="elastic")
    with pytest.raises(ValueError, match="plant must be one of nominal, scenario"):
        tp.simulate(scene, path, plant="default")
    for options in ({"rope_nodes": 2}, {"rope_radius": -1.0}, {"rope_substeps": 0}):
        with pytest.raises(tp.TetherplanError) as info:
            tp.simulate(scene, path, **options)
        assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT", options


def test_flight_csv_to_a_missing_directory(planned, tmp_path):
    scene, path = planned("tunnel")
    flight = tp.simulate(scene, path)
    with pytest.raises(tp.TetherplanError) as info:
        flight.save_csv(tmp_path / "missing" / "sim.csv")
    assert info.value.code.name == "TP_ERR_IO"
    assert not (tmp_path / "missing").exists()


def test_rope_outputs_without_the_rope_monitor(planned, tmp_path):
    scene, path = planned("tunnel")
    # Without its monitor nothing says where the dynamic rope went: flown once, never certified.
    flight = tp.simulate(scene, path, monitor_rope=False, hover_after=0.0)
    certification = flight.certification
    assert not certification["certified"] and certification["rounds"] == 0
    assert "not monitored" in certification["problem"]
    rope = flight.rope_summary
    assert not rope["monitored"] and rope["nodes"] == 0 and rope["deviation_max"] == 0
    assert flight.rope_nodes.shape == (len(flight.log), 1)
    assert not flight.rope_log.any()
    with pytest.raises(tp.TetherplanError) as info:
        flight.save_rope_csv(tmp_path / "rope.csv")
    assert info.value.code.name == "TP_ERR_INVALID_ARGUMENT" and "monitor_rope" in str(info.value)
    assert not (tmp_path / "rope.csv").exists()


# ---- the command line ---------------------------------------------------------------------------


def run_cli(*args, cwd=ROOT):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "python") + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    return subprocess.run([sys.executable, "-m", "tetherplan.cli", *map(str, args)], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=600)


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_cli_fly_tunnel(tmp_path):
    out = tmp_path / "out"
    result = run_cli("fly", ROOT / "scenarios" / "tunnel" / "scenario.yaml", "--out", out)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1, result.stdout
    assert lines[0].startswith("tunnel: ") and "collisions 0" in lines[0] and "taut 0" in lines[0]
    assert "Traceback" not in result.stderr
    for name in ("path.json", "trajectory.csv", "sim.csv"):
        assert (out / name).stat().st_size > 0, name
    figures = sorted(p.name for p in out.glob("*.png"))
    assert {"formation.png", "flight3d.png", "tracking_error.png", "mpc_solve_time.png"} <= set(
        figures), figures
    for figure in figures:
        assert (out / figure).read_bytes()[:8] == PNG_MAGIC, figure
    assert not list(out.glob("*.tmp*")), "temporary files left behind"
    data = np.genfromtxt(out / "sim.csv", delimiter=",", names=True)
    assert not np.isin(data["rule"].astype(int), COLLISION_RULES).any()
    assert tp.load_path_json(out / "path.json")["status"] == "solved"
    check_rope_outputs(out, lines[0], rope="dynamic")


#: The rope monitor's columns that sim.csv appends to the log's.
ROPE_COLUMNS = ("rope_clearance_m", "rope_deviation_m", "rope_outside_body_m", "tension1_n",
                "tension2_n")
#: How far rope.csv's end nodes may be from the UAVs of sim.csv's same row (m): both files print
#: 10 significant digits of the same doubles (the rope's end nodes are the UAVs' positions).
MOUNT_TOLERANCE_M = 1e-8


def check_rope_outputs(out: pathlib.Path, line: str, rope: str) -> None:
    """sim.csv's rope columns (present, finite, non-negative), rope.csv (header t,x0,y0,z0,...,
    20 nodes, a row per sim.csv row at the same times, end nodes at the UAVs), the figure and
    the summary line's rope figures."""
    with open(out / "sim.csv") as f:
        sim_header = f.readline().strip().split(",")
    assert sim_header[-len(ROPE_COLUMNS):] == list(ROPE_COLUMNS), sim_header
    sim = np.genfromtxt(out / "sim.csv", delimiter=",", skip_header=1)
    column = {name: sim[:, i] for i, name in enumerate(sim_header)}
    for name in ROPE_COLUMNS:
        assert np.isfinite(column[name]).all() and (column[name] >= 0).all(), name
    tensions = np.concatenate([column["tension1_n"], column["tension2_n"]])
    assert (tensions.max() > 0) == (rope == "dynamic")
    assert (column["rope_deviation_m"].max() > 0) == (rope == "dynamic")
    with open(out / "rope.csv") as f:
        header = f.readline().strip()
    nodes = 20
    assert header == "t," + ",".join(f"x{k},y{k},z{k}" for k in range(nodes))
    nodes_table = np.genfromtxt(out / "rope.csv", delimiter=",", skip_header=1)
    assert nodes_table.shape == (len(sim), 1 + 3 * nodes)
    assert np.isfinite(nodes_table).all()
    assert np.array_equal(nodes_table[:, 0], column["t"])
    uav1 = np.stack([column["x1"], column["y1"], column["z1"]], axis=1)
    uav2 = np.stack([column["x2"], column["y2"], column["z2"]], axis=1)
    assert np.abs(nodes_table[:, 1:4] - uav1).max() <= MOUNT_TOLERANCE_M
    assert np.abs(nodes_table[:, -3:] - uav2).max() <= MOUNT_TOLERANCE_M
    assert (out / "rope_dynamics.png").read_bytes()[:8] == PNG_MAGIC
    assert f"{rope} rope: deviation max " in line and "outside body max " in line, line
    assert "clearance min " in line, line


def test_cli_fly_static_rope_nominal_plant(tmp_path):
    """--rope static --plant nominal: the catenary, which neither pulls nor deviates."""
    out = tmp_path / "out"
    result = run_cli("fly", ROOT / "scenarios" / "tunnel" / "scenario.yaml", "--out", out,
                     "--rope", "static", "--plant", "nominal")
    assert result.returncode == 0, result.stderr
    check_rope_outputs(out, result.stdout.strip(), rope="static")


def test_cli_fly_help():
    result = run_cli("fly", "--help")
    assert result.returncode == 0, result.stderr
    for word in ("--out", "--path", "--wind", "--tracking-margin", "--rope", "--plant",
                 "--max-repair-rounds", "certified", "scenario"):
        assert word in result.stdout


def test_cli_fly_rejects_unknown_rope_and_plant(tmp_path):
    for flag in ("--rope", "--plant"):
        result = run_cli("fly", ROOT / "scenarios" / "tunnel" / "scenario.yaml", "--out",
                         tmp_path / "out", flag, "elastic")
        assert result.returncode != 0 and "invalid choice" in result.stderr, result.stderr
        assert not (tmp_path / "out").exists()


def test_cli_fly_bad_scenario(tmp_path):
    missing = tmp_path / "no_such" / "scenario.yaml"
    result = run_cli("fly", missing, "--out", tmp_path / "out")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    message = result.stderr.strip().splitlines()
    assert len(message) == 1 and str(missing) in message[0], result.stderr
    assert result.stdout == ""
    assert not (tmp_path / "out").exists()


def test_cli_fly_with_path_json(tmp_path):
    first = run_cli("fly", ROOT / "scenarios" / "tunnel" / "scenario.yaml", "--out",
                    tmp_path / "a")
    assert first.returncode == 0, first.stderr
    result = run_cli("fly", ROOT / "scenarios" / "tunnel" / "scenario.yaml", "--out",
                     tmp_path / "b", "--path", tmp_path / "a" / "path.json")
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 0, result.stderr


# ---- certification against the dynamic rope, on corridor_turn ---------------------------------

#: RRT seed 1 in the grown body, with time limits never reached: the clock does not shape it.
CLOCK_FREE_PLAN = {"planner": "rrt", "seed": 1, "time_limit": 3600, "simplify_time": 3600}


@pytest.fixture(scope="module")
def corridor_turn_file(tmp_path_factory):
    """corridor_turn flown at v_max = 2 m/s (a copy with `limits:`): at its own 1 m/s the
    converged MPC keeps the dynamic rope inside the certified body without repair."""
    folder = tmp_path_factory.mktemp("corridor_turn")
    shutil.copytree(ROOT / "scenarios" / "corridor_turn", folder, dirs_exist_ok=True)
    scenario = folder / "scenario.yaml"
    scenario.write_text(scenario.read_text() + "limits: {v_max: 2.0}\n")
    return scenario


@pytest.fixture(scope="module")
def corridor_turn(corridor_turn_file):
    """corridor_turn's scene, its clock-free path and the flight tp_fly_plan made of it."""
    scene = tp.Scene.load(corridor_turn_file)
    path, flight = tp.plan_and_fly(scene, CLOCK_FREE_PLAN)
    assert flight is not None and flight.valid, path.status
    return scene, path, flight


def test_certification_repairs_corridor_turn_by_slowing_it(corridor_turn):
    _, _, flight = corridor_turn
    c = flight.certification
    # At full speed the rope swings out of the body; slower rounds bring it inside.
    assert c["certified"] and c["problem"] == "", c
    assert 1 <= c["rounds"] <= 5
    assert c["speed_factor"] == pytest.approx(0.8 ** c["rounds"], rel=1e-12)
    assert c["outside_body_max_m"] == 0 and c["rope_clearance_min_m"] > 0
    assert c["rope_clearance_min_m"] == flight.rope_summary["clearance_min"]


def test_certification_options_reach_the_pipeline(corridor_turn):
    scene, path, _ = corridor_turn
    unrepaired = tp.simulate(scene, path, certify_max_rounds=0)
    c = unrepaired.certification
    assert not c["certified"] and c["rounds"] == 0 and c["speed_factor"] == 1
    assert c["outside_body_max_m"] > 0 and "certified body" in c["problem"], c
    assert "budget of 0" in c["problem"], c
    off = tp.simulate(scene, path, certify_repair=False).certification
    assert not off["certified"] and "repair is off" in off["problem"], off
    with pytest.raises(tp.TetherplanError, match="speed_step"):
        tp.simulate(scene, path, certify_speed_step=1.0)
    with pytest.raises(tp.TetherplanError, match="max_rounds"):
        tp.simulate(scene, path, certify_max_rounds=51)


def test_cli_fly_reports_the_certification(corridor_turn, corridor_turn_file, tmp_path):
    _, path, _ = corridor_turn
    path.save(tmp_path / "path.json")
    fly = ("fly", corridor_turn_file, "--path", tmp_path / "path.json")
    result = run_cli(*fly, "--out", tmp_path / "repaired")
    assert result.returncode == 0, result.stderr
    line = result.stdout.strip()
    assert ", certified, speed factor " in line, line
    factor = float(line.split(", certified, speed factor ")[1].split()[0])
    assert 0 < factor < 1, line

    result = run_cli(*fly, "--out", tmp_path / "unrepaired", "--max-repair-rounds", "0")
    assert result.returncode == 2, result.stderr
    line = result.stdout.strip()
    assert "NOT certified (" in line and "left the certified body" in line, line
    assert "speed factor 1 after 0 repair rounds" in line, line
    assert (tmp_path / "unrepaired" / "sim.csv").exists()
