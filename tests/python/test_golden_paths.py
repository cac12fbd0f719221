"""Refactoring must not change behaviour: plans and flights replayed against recordings.

tests/data/golden_paths.json holds paths recorded before the layered-core refactor (every
reproducible planner, five scenarios, seeds 1-3, recorded with a 30 s limit; only the runs that
ended well before it, so that the clock did not end them) and the flights of the five scenarios
with and without the default disturbance. A planner change that is meant to change paths
re-records the file (the same plans and flights, written with these keys) and says why in its
commit.

The flights were recorded before the dynamic rope and the separate plant existed, and the
bindings now default to both, so the replay pins ``rope="static", plant="nominal"``: that it
still replays bit for bit is issue 10's oracle "a flight with --rope static --plant nominal
reproduces today's results exactly".
"""

import hashlib
import json
import pathlib

import numpy as np
import pytest

import tetherplan as tp

REPO = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = json.loads((REPO / "tests" / "data" / "golden_paths.json").read_text())
# The recorded runs ended on their own (planner and simplifier) well before their limits, so
# limits that are never reached give the same paths at any machine speed (sanitized builds too).
NEVER_REACHED_S = 3600.0
# Wall-clock figures of a flight: they differ from run to run.
TIMED = ("mpc_ms", "real_time", "wall_time", "sync_lookup_us")


def _scene(name, cache={}):  # noqa: B006 - a per-session cache of loaded scenes
    if name not in cache:
        cache[name] = tp.Scene.load(REPO / "scenarios" / name / "scenario.yaml")
    return cache[name]


@pytest.mark.parametrize("key", sorted(GOLDEN["paths"]))
def test_path_is_bit_identical(key):
    scenario, planner, seed = key.split("/")
    want = GOLDEN["paths"][key]
    path = _scene(scenario).plan(planner=planner, seed=int(seed), time_limit=NEVER_REACHED_S,
                                 simplify_time=NEVER_REACHED_S)
    assert path.status == want["status"]
    # Exact equality: the doubles round-trip through JSON, and the same seed must give the
    # same path bit for bit.
    assert np.asarray(path.formation).tolist() == want["formation"]
    assert np.asarray(path.uav1).tolist() == want["uav1"]
    assert np.asarray(path.uav2).tolist() == want["uav2"]
    assert path.stats.validity_checks == want["validity_checks"]
    assert path.stats.raw_waypoints == want["raw_waypoints"]


@pytest.mark.parametrize("key", sorted(GOLDEN["flights"]))
def test_flight_is_unchanged(key):
    scenario, disturbed = key.split("/")
    want = GOLDEN["flights"][key]
    scene = _scene(scenario)
    path = scene.with_margin(0.02).plan(seed=1, time_limit=NEVER_REACHED_S,
                                        simplify_time=NEVER_REACHED_S)
    flight = tp.simulate(scene, path, disturbance=disturbed == "True", seed=1,
                         tracking_margin=0.02, rope="static", plant="nominal")
    summary = {k: v for k, v in flight.summary.items() if not k.startswith(TIMED)}
    expected = {k: v for k, v in want["summary"].items() if not k.startswith(TIMED)}
    assert summary == expected
    columns = flight.columns
    assert columns == want["columns"]
    keep = [i for i, c in enumerate(columns) if not c.startswith("mpc_ms")]
    log = np.ascontiguousarray(flight.log[:, keep])
    assert hashlib.sha256(log.tobytes()).hexdigest() == want["log_sha256"]
