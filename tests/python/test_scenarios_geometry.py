"""The committed scenarios are reproducible from scripts/make_scenarios.py and geometrically sound.

* regenerating into a temporary directory reproduces scenarios/<name>/ byte for byte;
* every STL is a closed, consistently oriented triangle mesh (each undirected edge used by
  exactly two triangles, once per direction) with positive signed volume per shell;
* every scenario.yaml has exactly the documented keys and sane values;
* start and goal of every scenario pass the generator's independent numpy check (rope points
  and UAV spheres vs the triangles, not inside a shell, and the full safety body), and the
  naive straight start->goal path collides.
"""

import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dense_check import make_scenarios as gen

ROOT = Path(__file__).resolve().parents[2]
GENERATOR = ROOT / "scripts" / "make_scenarios.py"
SCENARIOS = ROOT / "scenarios"


def _scenario_names():
    return sorted(p.name for p in SCENARIOS.iterdir() if (p / "scenario.yaml").is_file())


def _stl_paths():
    return sorted(SCENARIOS.glob("*/*.stl"))


def _read_stl(path):
    """Independent binary STL reader: (N,3,3) float64."""
    data = path.read_bytes()
    assert len(data) >= 84, f"{path}: too short for a binary STL"
    (count,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * count, f"{path}: size does not match {count} triangles"
    tris = np.empty((count, 3, 3))
    for i in range(count):
        vals = struct.unpack_from("<12f", data, 84 + 50 * i)
        tris[i] = np.array(vals[3:]).reshape(3, 3)
    return tris


def _load_yaml(name):
    yaml = pytest.importorskip("yaml")
    with open(SCENARIOS / name / "scenario.yaml", encoding="utf-8") as f:
        return yaml.safe_load(f)


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("scenarios")
    subprocess.run([sys.executable, str(GENERATOR), "--out", str(out)], check=True,
                   capture_output=True)
    return out


def test_there_are_scenarios():
    names = _scenario_names()
    assert {"tunnel", "inclined_hole"} <= set(names)
    assert len(names) >= 5


def test_regeneration_is_byte_identical(regenerated):
    generated = sorted(p.name for p in regenerated.iterdir() if p.is_dir())
    assert generated == _scenario_names()
    for name in generated:
        new_files = sorted(p.name for p in (regenerated / name).iterdir())
        old_files = sorted(p.name for p in (SCENARIOS / name).iterdir())
        assert new_files == old_files, name
        for fname in new_files:
            assert (regenerated / name / fname).read_bytes() == \
                (SCENARIOS / name / fname).read_bytes(), f"{name}/{fname} differs"


@pytest.mark.parametrize("path", _stl_paths(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_stl_is_closed_oriented_and_positive(path):
    tris = _read_stl(path)
    assert 0 < len(tris) <= 5000
    # vertices are identified by their exact float32 coordinates
    _, ids = np.unique(tris.reshape(-1, 3), axis=0, return_inverse=True)
    ids = ids.reshape(-1, 3)
    assert np.all((ids[:, 0] != ids[:, 1]) & (ids[:, 1] != ids[:, 2]) & (ids[:, 2] != ids[:, 0]))
    directed = {}
    for a, b, c in ids.tolist():
        for e in ((a, b), (b, c), (c, a)):
            directed[e] = directed.get(e, 0) + 1
    assert all(n == 1 for n in directed.values()), "a directed edge is used twice"
    assert all((b, a) in directed for a, b in directed), "an edge is used once only"
    # positive signed volume, overall and per connected shell
    vol = np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])) / 6.0
    assert vol.sum() > 0
    shell_volumes = np.bincount(gen.shell_ids(ids), weights=vol)
    assert np.all(shell_volumes > 1e-6), shell_volumes
    # non-degenerate triangles
    area2 = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    assert area2.min() > 1e-8


@pytest.mark.parametrize("name", _scenario_names())
def test_yaml_keys_and_values(name):
    sc = _load_yaml(name)
    assert set(sc) == {"name", "rope_length", "uav_radius", "body", "bounds", "distance",
                       "theta_deg", "obstacles", "start", "goal", "planner"}
    assert sc["name"] == name
    assert set(sc["body"]) == {"horizontal_offset", "thickness", "vertical_margin"}
    assert set(sc["bounds"]) == {"min", "max"}
    assert set(sc["planner"]) == {"algorithm", "time_limit_s", "seed", "simplify"}
    assert 1.0 <= sc["rope_length"] <= 1.5
    assert 0.05 <= sc["uav_radius"] <= 0.1
    lo, hi = sc["distance"]
    assert 0 < lo < hi < sc["rope_length"]
    assert -90 < sc["theta_deg"][0] < sc["theta_deg"][1] < 90
    for ob in sc["obstacles"]:
        assert set(ob) <= {"mesh", "position", "rpy_deg", "scale"}
        assert (SCENARIOS / name / ob["mesh"]).is_file()
    for key in ("start", "goal"):
        assert len(sc[key]) == 6
        assert gen.in_ranges(sc, sc[key]), f"{key} outside bounds/ranges"


@pytest.mark.parametrize("name", _scenario_names())
def test_start_and_goal_are_free(name):
    sc = _load_yaml(name)
    obst = gen.load_obstacles(str(SCENARIOS / name), sc)
    for key in ("start", "goal"):
        ok, uav_slack, rope_slack, _ = gen.point_check(sc, obst, sc[key])
        assert ok, f"{key}: UAV slack {uav_slack:.3f} m, rope slack {rope_slack:.3f} m"
        assert gen.state_ok(sc, obst, sc[key]), f"{key}: safety body collides"


@pytest.mark.parametrize("name", _scenario_names())
def test_naive_path_collides(name):
    sc = _load_yaml(name)
    obst = gen.load_obstacles(str(SCENARIOS / name), sc)
    naive = [gen.interpolate(sc["start"], sc["goal"], t) for t in np.linspace(0, 1, 101)]
    assert any(not gen.state_ok(sc, obst, s, minimal=True) for s in naive)


def test_catenary_matches_the_convention():
    """Independent of the mesh: the rope ends at the UAVs and has the rope length."""
    for state in ([0, 0, 1, 90, 0.7, 0], [0.3, -0.2, 1.4, 30, 1.0, 35], [0, 0, 1, 200, 0.3, -60]):
        _, p1, p2, _, _ = gen.state_to_uavs(state)
        d = np.linalg.norm(p1 - p2)
        assert math.isclose(d, state[4], rel_tol=1e-12)
        assert math.isclose(math.degrees(math.asin((p1[2] - p2[2]) / d)), state[5], abs_tol=1e-9)
        pts = gen.catenary_points(p1, p2, 1.2, 20001)
        assert np.allclose(pts[0], p1) and np.allclose(pts[-1], p2, atol=1e-9)
        length = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        assert math.isclose(length, 1.2, rel_tol=1e-6)
        assert pts[:, 2].min() <= min(p1[2], p2[2]) + 1e-12
