"""`tetherplan bench`: the same rows serially, on local processes, on a Dask LocalCluster and on
a subprocess `dask scheduler` / `dask worker` pair (one worker killed mid-sweep); resuming an
interrupted sweep; the OMPL log read by OMPL's own ompl_benchmark_statistics.py.

The sweep is the issue's: 2 scenarios x 3 rope lengths x 2 planners x 10 seeds = 120 runs, on
two small open scenes (a ground plane) so that each plan takes milliseconds.
"""

import json
import os
import pathlib
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from tetherplan import lowlevel, sweep
from tetherplan.bench_cli import markdown_summary

REPO = pathlib.Path(__file__).resolve().parents[2]
GROUND = REPO / "scenarios" / "tunnel" / "ground.stl"

SCENARIO = """\
name: {name}
rope_length: 1.2
uav_radius: 0.08
body: {{horizontal_offset: 0.05, thickness: 0.1, vertical_margin: 0.03}}
bounds: {{min: [-1.5, -1.5, 0.3], max: [1.5, 1.5, 2.0]}}
distance: [0.3, 1.1]
theta_deg: [-60.0, 60.0]
obstacles:
  - {{mesh: {ground}, position: [0, 0, 0]}}
  - {{mesh: pillar.stl, position: [0, 0, 0]}}
start: [-1.0, 0.0, 1.0, 0.0, 0.6, 0.0]
goal: {goal}
planner: {{algorithm: rrt, time_limit_s: 5.0, seed: 1, simplify: true}}
"""
ROPE_LENGTHS = ["1.15", "1.2", "1.3"]
PLANNERS = ["rrt", "rrtconnect"]
SEEDS = list(range(1, 11))


def _env() -> dict:
    return {**os.environ, "TETHERPLAN_LIB": str(lowlevel.LIBRARY_PATH),
            "PYTHONPATH": os.pathsep.join([str(REPO / "python"), os.environ.get("PYTHONPATH", "")]),
            "OPENBLAS_NUM_THREADS": "1"}


def _box_stl(lo, hi) -> str:
    """An ASCII STL of the box [lo, hi] (outward normals left to the reader: zero)."""
    corners = [[(lo, hi)[(i >> axis) & 1][axis] for axis in range(3)] for i in range(8)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    lines = ["solid pillar"]
    for a, b, c, d in faces:
        for triangle in ((a, b, c), (a, c, d)):
            lines += ["facet normal 0 0 0", "outer loop"]
            lines += [f"vertex {' '.join(map(str, corners[i]))}" for i in triangle]
            lines += ["endloop", "endfacet"]
    return "\n".join(lines + ["endsolid pillar"]) + "\n"


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bench_scenarios")
    # A pillar between start and goal: the planners must go round it.
    (folder / "pillar.stl").write_text(_box_stl((-0.2, -0.5, 0.0), (0.2, 0.5, 2.2)))
    files = []
    for name, goal in (("open_a", "[1.0, 0.5, 1.2, 90.0, 0.6, 0.0]"),
                       ("open_b", "[0.8, -1.0, 1.5, 45.0, 0.8, 10.0]")):
        file = folder / f"{name}.yaml"
        file.write_text(SCENARIO.format(name=name, ground=GROUND, goal=goal))
        files.append(file)
    return files


@pytest.fixture(scope="module")
def runs(scenarios):
    return sweep.product(scenarios, [("rope_length", ROPE_LENGTHS)], PLANNERS, SEEDS,
                         time_limit=2.0)


@pytest.fixture(scope="module")
def serial_rows(runs, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "rows.jsonl"
    return sweep.run_sweep(runs, out, sweep.serial)


def _stable(rows) -> dict:
    """The rows by key without the fields that differ from one execution to the next."""
    return {row["key"]: {k: v for k, v in row.items() if k not in sweep.VOLATILE_FIELDS}
            for row in rows}


def test_serial_rows_carry_every_input_and_output(serial_rows, runs):
    assert len(serial_rows) == 120 == len({row["key"] for row in serial_rows})
    row = serial_rows[0]
    assert row["overrides"] == {"rope_length": "1.15"}
    assert (row["planner"], row["seed"], row["time_limit_s"]) == ("rrt", 1, 2.0)
    for field in ("scenario", "scenario_name", "tetherplan_version", "status",
                  "planning_time_s", "simplification_time_s", "validity_checks", "waypoints",
                  "uav1_length_m", "uav2_length_m", "path_sha256"):
        assert field in row
    assert sum(row["status"] == "solved" for row in serial_rows) >= 110
    # The override reached the scene.
    for value in ROPE_LENGTHS:
        assert sweep.scene_for(row["scenario"], (("rope_length", value),)).rope_length == \
            float(value)
    # Seeds matter: the comparisons of executors below compare different paths.
    assert len({row["path_sha256"] for row in serial_rows}) > 100
    table = markdown_summary(serial_rows)
    assert "| open_b | rope_length=1.3 | rrtconnect | 2 s | " in table


def test_local_processes_give_the_serial_rows(serial_rows, runs, tmp_path):
    rows = sweep.run_sweep(runs, tmp_path / "jobs.jsonl",
                           lambda todo: sweep.local_processes(todo, 2))
    assert _stable(rows) == _stable(serial_rows)
    assert len({row["pid"] for row in rows}) == 2


@pytest.fixture(scope="module")
def local_cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        yield client


def test_dask_local_cluster_gives_the_serial_rows(serial_rows, runs, local_cluster, tmp_path):
    rows = sweep.run_sweep(runs, tmp_path / "dask.jsonl",
                           lambda todo: sweep.on_dask(todo, local_cluster))
    assert _stable(rows) == _stable(serial_rows)
    # Each worker process loaded each of the 6 scenes at most once and reused it.
    counts = local_cluster.run(lambda: len(sweep._SCENES))
    assert len(counts) == 2 and all(count <= 6 for count in counts.values())


def _start(command, **kwargs):
    return subprocess.Popen(command, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True, **kwargs)


def _stop(process):
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)


def test_subprocess_scheduler_and_workers_survive_a_killed_worker(serial_rows, runs, tmp_path):
    distributed = pytest.importorskip("distributed")
    scheduler_file = tmp_path / "scheduler.json"
    processes = [_start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                         "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                         str(scheduler_file)])]
    try:
        for _ in range(2):
            processes.append(_start([sys.executable, "-m", "distributed.cli.dask_worker",
                                     "--scheduler-file", str(scheduler_file), "--nthreads", "1",
                                     "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"]))
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        with distributed.Client(scheduler_file=str(scheduler_file), timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
            address = json.loads(scheduler_file.read_text())["address"]
            assert address.startswith("tcp://127.0.0.1:")
            victim = processes[1]

            def kill_one_worker(done, _total):
                if done == 10 and victim.poll() is None:
                    os.killpg(victim.pid, signal.SIGKILL)

            rows = sweep.run_sweep(runs, tmp_path / "cluster.jsonl",
                                   lambda todo: sweep.on_dask(todo, client), kill_one_worker)
            assert victim.poll() is not None, "the worker was not killed"
    finally:
        for process in reversed(processes):
            _stop(process)
    assert _stable(rows) == _stable(serial_rows)
    lines = (tmp_path / "cluster.jsonl").read_text().splitlines()
    assert len(lines) == 120  # the killed worker's in-flight runs were retried, none twice


def _bench(args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "tetherplan.cli", "bench", *map(str, args)],
                            env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kwargs)


def test_an_interrupted_sweep_resumes_without_repeating_runs(scenarios, tmp_path):
    out = tmp_path / "resume.jsonl"
    args = [scenarios[0], "--planners", "rrt", "--seeds", "1-40", "--time-limit", "2",
            "--set", "rope_length=1.15,1.3", "--out", out, "--no-progress"]
    first = _bench(args)
    deadline = time.monotonic() + 60
    while (not out.exists() or out.read_text().count("\n") < 10) and time.monotonic() < deadline:
        time.sleep(0.02)
    first.kill()
    first.communicate(timeout=30)
    kept = out.read_text().splitlines()
    assert 10 <= len(kept) < 80, "the sweep was not interrupted mid-way"
    # A process killed while writing leaves a half line: it is dropped and its run done again.
    with open(out, "a") as file:
        file.write('{"key": "[\\"half')
    second = _bench(args)
    stdout, stderr = second.communicate(timeout=300)
    assert second.returncode == 0, stderr
    assert f"({len(kept)} rows recorded already)" in stderr
    lines = out.read_text().splitlines()
    assert lines[:len(kept)] == kept  # finished runs were not repeated
    keys = [json.loads(line)["key"] for line in lines]
    assert len(keys) == 80 == len(set(keys))
    assert "| open_a | rope_length=1.3 | rrt |" in stdout


def test_a_bad_override_fails_before_any_run_naming_the_key(scenarios, tmp_path):
    out = tmp_path / "bad.jsonl"
    process = _bench([scenarios[0], "--set", "rope_length=1.2,0.9", "--out", out])
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 1
    assert "key 'distance' must be below rope_length = 0.9" in stderr
    assert not out.exists() or out.read_text() == ""


def test_axes_and_seeds_parse():
    from tetherplan._overrides import split_values

    assert split_values("0.8,[0.3, 0.7], {a: 1, b: 2},'x,y'") == [
        "0.8", "[0.3, 0.7]", "{a: 1, b: 2}", "'x,y'"]
    with pytest.raises(ValueError):
        split_values("[0.3, 0.7")
    assert sweep.parse_seeds("1-3,7,2") == [1, 2, 3, 7]
    with pytest.raises(ValueError):
        sweep.parse_seeds("3-1")


def test_ompl_benchmark_statistics_reads_the_log(serial_rows, tmp_path):
    pytest.importorskip("ompl")
    from tetherplan.ompl_log import write_logs

    logs = write_logs(serial_rows, tmp_path / "ompl")
    assert len(logs) == 6  # one experiment per scenario and rope length
    database = tmp_path / "benchmark.db"
    result = subprocess.run([sys.executable, "-m", "ompl.ompl_benchmark_statistics", "-d",
                             str(database), *map(str, logs)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    with sqlite3.connect(database) as db:
        experiments = dict(db.execute("SELECT name, runcount FROM experiments"))
        assert experiments["open_a[rope_length=1.15]"] == 10
        planners = {name for (name,) in db.execute("SELECT name FROM plannerConfigs")}
        assert planners == {"tetherplan_rrt", "tetherplan_rrtconnect"}
        solved, count = db.execute("SELECT SUM(solved), COUNT(*) FROM runs").fetchone()
        assert count == 120
        assert solved == sum(row["status"] == "solved" for row in serial_rows)
        # The views Planner Arena reads were computed.
        views = {name for (name,) in db.execute("SELECT name FROM sqlite_master WHERE "
                                                "type='view'")}
        assert "bestPlannerConfigs" in views
        seeds = db.execute("SELECT runs.seed, validity_checks FROM runs JOIN experiments ON "
                           "runs.experimentid = experiments.id JOIN plannerConfigs ON "
                           "runs.plannerid = plannerConfigs.id WHERE experiments.name = ? "
                           "AND plannerConfigs.name = 'tetherplan_rrt' ORDER BY runs.seed",
                           ("open_b[rope_length=1.2]",)).fetchall()
    expected = sorted((row["seed"], row["validity_checks"]) for row in serial_rows
                      if row["scenario_name"] == "open_b" and row["planner"] == "rrt"
                      and row["overrides"]["rope_length"] == "1.2")
    assert seeds == expected


def test_the_html_report_shows_every_group_and_solved_run(serial_rows, tmp_path):
    from tetherplan import bench_cli

    figure = bench_cli.html_figure(serial_rows)
    bars = {trace.name: trace for trace in figure.data if trace.type == "bar"}
    boxes = {trace.name: trace for trace in figure.data if trace.type == "box"}
    assert sorted(bars) == sorted(boxes) == sorted(PLANNERS)
    for planner in PLANNERS:
        mine = [row for row in serial_rows if row["planner"] == planner]
        solved = [row for row in mine if row["status"] == "solved"]
        groups = {(row["scenario_name"], row["overrides"]["rope_length"]) for row in mine}
        assert len(bars[planner].x) == len(groups)
        def label_of(row):
            return f"{row['scenario_name']}<br>rope_length={row['overrides']['rope_length']}"

        expected = [100 * sum(r["status"] == "solved" for r in mine if label_of(r) == label)
                    / len(SEEDS) for label in bars[planner].x]
        assert list(bars[planner].y) == expected
        assert sorted(boxes[planner].customdata) == sorted(row["seed"] for row in solved)
    bench_cli.write_html_figure(serial_rows, tmp_path / "sweep.html")
    html = (tmp_path / "sweep.html").read_text()
    assert "<script src=" not in html and "Plotly.newPlot" in html
