"""Loading with caps (``Scene.load(path, max_...=)``, ``tp_load_options``), the ``tetherplan
check`` command (obstacle files, triangle counts and bounds, start and goal validity, exit
status) and the mark ``view`` puts on an invalid start or goal."""

import pathlib

import numpy as np
import pytest
import yaml

import tetherplan as tp
from test_planning import run_cli, tunnel_yaml
from tetherplan import lowlevel as ll

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"


@pytest.fixture(scope="module")
def tunnel():
    return tp.Scene.load(TUNNEL)


def write_tunnel(directory, **overrides):
    """The tunnel scenario (mesh paths made absolute) with top-level keys replaced."""
    data = tunnel_yaml()
    data.update(overrides)
    path = pathlib.Path(directory) / "scenario.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# An invalid start of each kind the loader lets through (it refuses starts out of bounds).
# In tunnel: d above the distance limit of 1.1 m; the centre on the bulkhead at x = 0.
LIMIT_START = [-1.0, 1.2, 1.9, 90.0, 1.15, 0.0]
COLLIDING_START = [0.0, 1.2, 1.9, 90.0, 0.7, 0.0]


# ---- load caps -------------------------------------------------------------------------------

def test_load_options_defaults_are_the_library_defaults():
    options = ll.load_options()
    assert options.version == ll.TP_LOAD_OPTIONS_VERSION
    assert (options.max_file_bytes, options.max_obstacles, options.max_scene_triangles,
            options.max_mesh_file_bytes) == (1 << 20, 1000, 5_000_000, 512 << 20)
    assert ll.LOAD_CAPS == ("max_file_bytes", "max_obstacles", "max_scene_triangles",
                            "max_mesh_file_bytes")


def test_each_cap_refuses_the_scene_one_below_its_need(tunnel):
    triangles = sum(len(t) for _, t in tunnel.obstacle_meshes())
    need = {"max_file_bytes": TUNNEL.stat().st_size,
            "max_obstacles": 2,
            "max_scene_triangles": triangles,
            "max_mesh_file_bytes": max(pathlib.Path(f).stat().st_size
                                       for f in tunnel.obstacle_files())}
    for cap, value in need.items():
        with pytest.raises(ll.InvalidArgumentError) as error:
            tp.Scene.load(TUNNEL, **{cap: value - 1})
        message = error.value.message
        assert f"LoadLimits::{cap}" in message and str(value - 1) in message, message
        assert str(TUNNEL) in message, message
        scene = tp.Scene.load(TUNNEL, **{cap: value})
        assert scene.info.obstacle_count == 2


def test_load_caps_are_checked_in_python():
    with pytest.raises(TypeError, match="unknown load option 'max_vertices'"):
        tp.Scene.load(TUNNEL, max_vertices=10)
    with pytest.raises(ValueError, match="max_obstacles = -1 is out of range"):
        tp.Scene.load(TUNNEL, max_obstacles=-1)
    with pytest.raises(TypeError, match="max_file_bytes must be an integer"):
        tp.Scene.load(TUNNEL, max_file_bytes=1.5)
    top = (1 << 64) - 1
    assert tp.Scene.load(TUNNEL, max_file_bytes=top, max_mesh_file_bytes=top).name == "tunnel"


def test_obstacle_files_are_the_resolved_mesh_paths(tunnel):
    files = tunnel.obstacle_files()
    assert [pathlib.Path(f).name for f in files] == ["ground.stl", "tunnel.stl"]
    assert all(pathlib.Path(f).resolve().parent == TUNNEL.parent for f in files)


# ---- tetherplan check ------------------------------------------------------------------------

def test_check_prints_obstacles_and_valid_endpoints(tmp_path, tunnel):
    done = run_cli(tmp_path, "check", TUNNEL)
    assert done.returncode == 0, (done.stdout, done.stderr)
    assert done.stderr == ""
    lines = done.stdout.splitlines()
    meshes = tunnel.obstacle_meshes()
    assert lines[0] == f"tunnel: 2 obstacles, {sum(len(t) for _, t in meshes)} triangles"
    for index, (file, (vertices, triangles)) in enumerate(
            zip(tunnel.obstacle_files(), meshes, strict=True)):
        line = lines[1 + index]
        assert line.startswith(f"obstacle {index}: {file}: {len(triangles)} triangles, bounds ")
        # the printed bounds are the loaded mesh's, to the printed precision
        lo, hi = line.split("bounds ")[1].removesuffix(" m").split(" .. ")
        np.testing.assert_allclose(yaml.safe_load(lo), vertices.min(axis=0), atol=5e-4)
        np.testing.assert_allclose(yaml.safe_load(hi), vertices.max(axis=0), atol=5e-4)
    assert lines[3].startswith("start: valid; centre [-1.000, 1.200, 1.900] m, yaw 90.0 deg")
    assert lines[4].startswith("goal: valid; centre [3.000, -1.200, 0.800] m")
    assert len(lines) == 5


@pytest.mark.parametrize("start, rule", [(LIMIT_START, "distance_above_max"),
                                         (COLLIDING_START, "collision")])
def test_check_reports_an_invalid_start_with_its_rule(tmp_path, start, rule):
    scenario = write_tunnel(tmp_path, start=start)
    assert tp.Scene.load(scenario).rule(tp.Scene.load(scenario).start) == rule
    done = run_cli(tmp_path, "check", scenario)
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert "Traceback" not in done.stderr
    lines = done.stdout.splitlines()
    assert [line for line in lines if line.startswith("start: ")][0].startswith(
        f"start: invalid ({rule}); ")
    assert [line for line in lines if line.startswith("goal: ")][0].startswith("goal: valid; ")


def test_check_reports_an_invalid_goal(tmp_path):
    done = run_cli(tmp_path, "check", write_tunnel(tmp_path, goal=COLLIDING_START))
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert "start: valid; " in done.stdout and "goal: invalid (collision); " in done.stdout


@pytest.mark.parametrize("kind", ["missing", "unknown key", "directory"])
def test_check_bad_file_exits_1_without_traceback(tmp_path, kind):
    if kind == "missing":
        scenario = tmp_path / "missing.yaml"
    elif kind == "directory":
        scenario = tmp_path / "a_directory"
        scenario.mkdir()
    else:
        scenario = write_tunnel(tmp_path, colour="red")
    done = run_cli(tmp_path, "check", scenario)
    assert done.returncode == 1, (done.returncode, done.stdout, done.stderr)
    assert done.stdout == "" and "Traceback" not in done.stderr
    assert done.stderr.startswith("tetherplan: ") and str(scenario) in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_check_help(tmp_path):
    done = run_cli(tmp_path, "check", "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: tetherplan check")
    assert "scenario" in done.stdout


# ---- view marks an invalid start or goal ---------------------------------------------------

def marks(figure):
    """(texts in red naming an invalid endpoint, red cross markers as (x, y) per 2-D view)."""
    from matplotlib.colors import to_rgba

    red = to_rgba("red")
    texts = sorted({t.get_text().strip() for ax in figure.axes for t in ax.texts
                    if "invalid" in t.get_text() and to_rgba(t.get_color()) == red})
    crosses = [(ax.get_title(), tuple(np.ravel(line.get_xydata())))
               for ax in figure.axes for line in ax.get_lines()
               if line.get_marker() == "x" and to_rgba(line.get_color()) == red]
    return texts, crosses


@pytest.fixture
def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def test_view_of_valid_endpoints_has_no_mark(tunnel, pyplot):
    from tetherplan import plots

    assert marks(plots.scene_figure(tunnel)) == ([], [])


@pytest.mark.parametrize("start, rule", [(LIMIT_START, "distance_above_max"),
                                         (COLLIDING_START, "collision")])
def test_view_marks_an_invalid_start(tmp_path, pyplot, start, rule):
    from tetherplan import plots

    scene = tp.Scene.load(write_tunnel(tmp_path, start=start))
    texts, crosses = marks(plots.scene_figure(scene))
    assert texts == [f"start invalid: {rule}"]
    x, y, z = scene.start[:3]
    assert sorted(crosses) == sorted([("top view (x, y)", (x, y)), ("side view (x, z)", (x, z))])


@pytest.mark.parametrize("goal, rule", [
    ([3.0, -1.2, 0.8, 90.0, 1.3, 0.0], "distance_above_max"),  # beyond the 1.2 m rope
    ([3.0, -1.2, 0.8, 90.0, 0.7, 100.0], "theta_above_max"),  # |theta| > 90 deg
])
def test_view_marks_a_goal_that_has_no_rope(tmp_path, pyplot, goal, rule):
    from tetherplan import plots

    scene = tp.Scene.load(write_tunnel(tmp_path, goal=goal))
    assert scene.rule(scene.goal) == rule
    with pytest.raises(tp.TetherplanError):
        tp.body_mesh(scene.goal, scene.rope_length, **scene.body_options)
    texts, crosses = marks(plots.scene_figure(scene))
    assert texts == [f"goal invalid: {rule}"] and len(crosses) == 2


def test_cli_view_writes_a_figure_of_an_invalid_start(tmp_path):
    png = tmp_path / "view.png"
    done = run_cli(tmp_path, "view", write_tunnel(tmp_path, start=COLLIDING_START), "--png", png)
    assert done.returncode == 0, done.stderr
    assert png.stat().st_size > 0
