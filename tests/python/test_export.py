"""Trajectory coefficients and the exports to vehicles (issue #12, items 3–5).

* ``Trajectory.pieces`` (tp_trajectory_pieces) evaluated by Horner's rule against
  ``Trajectory.evaluate`` for derivatives 0..3;
* splitting a piece re-expands it exactly;
* ``tetherplan export --crazyflie``: positions rebuilt from uav1.csv / uav2.csv reproduce
  trajectory.csv; the memory report of a long flight that needs splitting; a trajectory that does
  not fit fails and writes nothing;
* ``tetherplan export --rosbag``: the bag read back with rosbags holds trajectory.csv's and
  path.json's numbers;
* bad flight directories and existing outputs.
"""

import json
import math
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import tetherplan as tp
from tetherplan import export
from tetherplan import pieces as pc

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
WAYPOINTS = [[0, 0, 1], [1, 0.5, 1.2], [2, -0.5, 1.0], [2.5, 1.5, 0.4], [3, 1, 1.1]]


def run_cli(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = str(ROOT / "python") + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "tetherplan.cli", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def flight_dir(tmp_path_factory):
    """A tunnel flight directory (static rope, nominal plant: the quickest flight)."""
    out = tmp_path_factory.mktemp("flight") / "tunnel"
    result = run_cli("fly", TUNNEL, "--out", out, "--rope", "static", "--plant", "nominal")
    assert result.returncode == 0, result.stderr
    return out


def read_crazyflie_csv(path: pathlib.Path) -> np.ndarray:
    with open(path) as f:
        assert f.readline().strip() == export.CRAZYFLIE_HEADER
        return np.loadtxt(f, delimiter=",", ndmin=2)


def positions_from_crazyflie(rows: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Positions at global ``times`` rebuilt from Crazyflie rows by the firmware's walk: find the
    piece, evaluate at the local time; yaw must be 0."""
    assert rows.shape[1] == 33 and not rows[:, 25:].any()
    return pc.evaluate(rows[:, :25], times)


# ---- the coefficients through the C ABI ------------------------------------------------------


def test_pieces_reproduce_evaluate_by_horner():
    beside = np.add(WAYPOINTS, [0, 0.7, 0])
    first, second = tp.trajectory_pair(WAYPOINTS, beside, v_max=1.5)
    single = tp.Trajectory.minimum_snap(WAYPOINTS, [1, 2.5, 0.75, 4])
    for trajectory, waypoints in ((first, WAYPOINTS), (second, beside), (single, WAYPOINTS)):
        table = trajectory.pieces
        assert table.shape == (len(WAYPOINTS) - 1, 25)
        assert np.array_equal(table[:, 0], trajectory.durations)
        # each piece starts at its waypoint: the constant coefficients
        assert np.allclose(table[:, [1, 9, 17]], np.array(waypoints[:-1], float), atol=1e-9)
        starts = np.concatenate([[0.0], np.cumsum(table[:, 0])[:-1]])
        # τ ∈ [0, duration): at τ = duration evaluate uses the next piece, equal only by continuity
        tau = np.linspace(0, 1, 201)[None, :-1] * table[:, :1]
        times = (starts[:, None] + tau).ravel()
        k = np.repeat(np.arange(len(table)), tau.shape[1])
        c = table[k, 1:].reshape(-1, 3, 8)
        for derivative in range(4):
            want = trajectory.evaluate(times, derivative)
            got = np.stack([pc.horner(c[:, axis], tau.ravel(), derivative) for axis in range(3)],
                           axis=1)
            scale = max(1.0, np.abs(want).max())
            assert np.abs(got - want).max() <= 1e-12 * scale * 10**derivative, derivative


def test_split_reexpands_exactly():
    trajectory = tp.Trajectory.minimum_snap(WAYPOINTS, [150.0, 20.0, 70.0, 131.08])
    table = trajectory.pieces
    split = pc.split(table, export.MAX_PIECE_DURATION_S)
    assert [int(math.ceil(d / export.MAX_PIECE_DURATION_S)) for d in table[:, 0]] == [3, 1, 2, 3]
    assert len(split) == 9 and (split[:, 0] <= export.MAX_PIECE_DURATION_S).all()
    assert split[:, 0].sum() == pytest.approx(trajectory.duration, rel=1e-15)
    times = np.linspace(0, trajectory.duration, 5001)
    for derivative in range(4):
        error = np.abs(pc.evaluate(split, times, derivative) - trajectory.evaluate(times,
                                                                                 derivative))
        assert error.max() <= 1e-9 / 10**derivative, derivative
    with pytest.raises(ValueError, match="duration must be finite and > 0"):
        pc.split(table, 0.0)


# ---- Crazyflie --------------------------------------------------------------------------------


def test_crazyflie_csvs_reproduce_trajectory_csv(flight_dir, tmp_path):
    out = tmp_path / "cf"
    result = run_cli("export", flight_dir, "--crazyflie", out)
    assert result.returncode == 0, result.stderr
    sampled = np.genfromtxt(flight_dir / "trajectory.csv", delimiter=",", names=True)
    planned = pc.load_csv(flight_dir / pc.PIECES_CSV)
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 2, result.stdout
    for uav, line in zip((1, 2), lines, strict=True):
        rows = read_crazyflie_csv(out / f"uav{uav}.csv")
        assert len(rows) == len(planned[uav - 1])  # no piece of this flight needs splitting
        got = positions_from_crazyflie(rows, sampled["t"])
        want = np.stack([sampled[f"{axis}{uav}"] for axis in "xyz"], axis=1)
        assert np.abs(got - want).max() <= 1e-9
        assert f"uav{uav}: {len(rows)} pieces" in line
        assert f"{132 * len(rows)} of 4096 bytes" in line, line
        # the firmware's float32 arithmetic costs micrometres, not nothing
        deviation_mm = float(line.split("float32 evaluation within ")[1].split(" mm")[0])
        assert 0 < deviation_mm < 0.1, line
    assert sorted(p.name for p in out.iterdir()) == ["uav1.csv", "uav2.csv"]


def synthetic_flight(directory: pathlib.Path, durations) -> list:
    """A flight directory holding only trajectory_pieces.csv, of two trajectories through
    WAYPOINTS (UAV 2 0.7 m beside UAV 1) with these segment durations."""
    directory.mkdir()
    trajectories = [tp.Trajectory.minimum_snap(np.add(WAYPOINTS, [0, dy, 0]), durations)
                    for dy in (0.0, 0.7)]
    pc.save_csv(directory / pc.PIECES_CSV, [t.pieces for t in trajectories])
    return trajectories


def test_long_flight_is_split_and_reported(tmp_path):
    trajectories = synthetic_flight(tmp_path / "slow", [150.0, 20.0, 70.0, 131.08])
    result = run_cli("export", tmp_path / "slow", "--crazyflie", tmp_path / "cf")
    assert result.returncode == 0, result.stderr
    for uav, line in zip((1, 2), result.stdout.strip().splitlines(), strict=True):
        # 3 + 1 + 2 + 3 pieces of at most 65.535 s: 9 × 132 bytes
        assert line.startswith(f"uav{uav}: 9 pieces (4 planned, 5 added by splitting at "
                               "65.535 s), 1188 of 4096 bytes of trajectory memory"), line
        rows = read_crazyflie_csv(tmp_path / "cf" / f"uav{uav}.csv")
        assert len(rows) == 9 and rows[:, 0].max() <= 65.535
        times = np.linspace(0, trajectories[uav - 1].duration, 3001)
        error = positions_from_crazyflie(rows, times) - trajectories[uav - 1].evaluate(times)
        assert np.abs(error).max() <= 1e-9


def test_a_trajectory_beyond_the_memory_fails_and_writes_nothing(flight_dir, tmp_path):
    planned = pc.load_csv(flight_dir / pc.PIECES_CSV)
    limit = 0.3  # s: the 11.8 s flight in pieces of at most 0.3 s
    needed = [int(np.ceil(p[:, 0] / limit).sum()) for p in planned]
    assert min(needed) > 31
    result = run_cli("export", flight_dir, "--crazyflie", tmp_path / "cf",
                     "--max-piece-duration", limit)
    assert result.returncode == 2
    for uav, n in zip((1, 2), needed, strict=True):
        assert (f"uav{uav}: {n} pieces × 132 bytes = {132 * n} bytes, more than the 4096-byte "
                "trajectory memory (31 pieces fit)") in result.stderr, result.stderr
    assert not (tmp_path / "cf").exists()
    assert not list(tmp_path.iterdir()), "temporaries left behind"
    # a bigger memory (a firmware built with a larger TRAJECTORY_MEMORY_SIZE) takes it
    result = run_cli("export", flight_dir, "--crazyflie", tmp_path / "cf",
                     "--max-piece-duration", limit, "--memory-bytes", 132 * max(needed))
    assert result.returncode == 0, result.stderr


# ---- ROS 2 ------------------------------------------------------------------------------------


def read_bag(bag: pathlib.Path) -> dict:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    messages = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        for connection, _, raw in reader.messages():
            assert connection.topic not in messages, "one message per topic"
            messages[connection.topic] = (connection.msgtype, reader.deserialize(raw,
                                                                                connection.msgtype))
    return messages


@pytest.mark.parametrize("storage, distro", [("mcap", "humble"), ("sqlite3", "jazzy")])
def test_rosbag_reads_back_with_the_same_numbers(flight_dir, tmp_path, storage, distro):
    bag = tmp_path / "bag"
    result = run_cli("export", flight_dir, "--rosbag", bag, "--storage", storage,
                     "--ros-distro", distro)
    assert result.returncode == 0, result.stderr
    suffix = {"mcap": ".mcap", "sqlite3": ".db3"}[storage]
    assert sorted(p.name for p in bag.iterdir()) == sorted(["metadata.yaml", "bag" + suffix])
    messages = read_bag(bag)
    assert sorted(messages) == ["/uav1/planned_path", "/uav1/trajectory", "/uav2/planned_path",
                                "/uav2/trajectory"]
    sampled = np.genfromtxt(flight_dir / "trajectory.csv", delimiter=",", names=True)
    path = json.loads((flight_dir / "path.json").read_text())
    for uav in (1, 2):
        msgtype, planned = messages[f"/uav{uav}/planned_path"]
        assert msgtype == "nav_msgs/msg/Path" and planned.header.frame_id == "world"
        poses = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                          for p in planned.poses])
        assert np.array_equal(poses, np.array(path[f"uav{uav}"]))
        msgtype, trajectory = messages[f"/uav{uav}/trajectory"]
        assert msgtype == "trajectory_msgs/msg/MultiDOFJointTrajectory"
        assert list(trajectory.joint_names) == [f"uav{uav}"]
        assert len(trajectory.points) == len(sampled)
        t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                      for p in trajectory.points])
        assert np.abs(t - sampled["t"]).max() <= 1e-9
        for field, prefix in (("transforms", ""), ("velocities", "v"), ("accelerations", "a")):
            got = []
            for point in trajectory.points:
                (value,) = getattr(point, field)
                vector = value.translation if field == "transforms" else value.linear
                got.append([vector.x, vector.y, vector.z])
            want = np.stack([sampled[f"{prefix}{axis}{uav}"] for axis in "xyz"], axis=1)
            assert np.array_equal(np.array(got), want), field


# ---- bad input --------------------------------------------------------------------------------


def test_bad_flight_directories_and_existing_outputs(flight_dir, tmp_path):
    missing = run_cli("export", tmp_path / "nothing", "--crazyflie", tmp_path / "cf")
    assert missing.returncode == 1 and "no such flight directory" in missing.stderr
    (tmp_path / "file").write_text("x")
    not_dir = run_cli("export", tmp_path / "file", "--rosbag", tmp_path / "bag")
    assert not_dir.returncode == 1 and "not a directory" in not_dir.stderr
    (tmp_path / "empty").mkdir()
    empty = run_cli("export", tmp_path / "empty", "--crazyflie", tmp_path / "cf")
    assert empty.returncode == 1 and "trajectory_pieces.csv is missing" in empty.stderr
    empty = run_cli("export", tmp_path / "empty", "--rosbag", tmp_path / "bag")
    assert empty.returncode == 1 and "path.json is missing" in empty.stderr
    broken = tmp_path / "broken"
    shutil.copytree(flight_dir, broken)
    (broken / pc.PIECES_CSV).write_text("uav,duration\n1,2\n")
    result = run_cli("export", broken, "--crazyflie", tmp_path / "cf")
    assert result.returncode == 1 and "not a trajectory pieces file" in result.stderr
    nothing = run_cli("export", flight_dir)
    assert nothing.returncode == 1 and "--crazyflie OUT_DIR and/or --rosbag OUT" in nothing.stderr
    assert "Traceback" not in missing.stderr + empty.stderr + result.stderr + nothing.stderr

    out = tmp_path / "cf"
    out.mkdir()
    (out / "old.txt").write_text("old")
    refused = run_cli("export", flight_dir, "--crazyflie", out)
    assert refused.returncode == 1 and "exists; give --force" in refused.stderr
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]
    forced = run_cli("export", flight_dir, "--crazyflie", out, "--force")
    assert forced.returncode == 0, forced.stderr
    assert sorted(p.name for p in out.iterdir()) == ["uav1.csv", "uav2.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["broken", "cf", "empty", "file"]), "temporaries left behind"
