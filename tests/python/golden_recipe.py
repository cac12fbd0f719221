"""How a golden path or flight is made: one recipe for the replay test and for re-recording.

``tests/python/test_golden_paths.py`` compares what these functions return with
``tests/data/golden_paths.json``; ``tests/python/record_golden.py`` writes it.
"""

import hashlib
import pathlib

import numpy as np

import tetherplan as tp

REPO = pathlib.Path(__file__).resolve().parents[2]
GOLDEN_FILE = REPO / "tests" / "data" / "golden_paths.json"
# The recorded runs ended on their own (planner and simplifier) well before their limits, so
# limits that are never reached give the same paths at any machine speed (sanitized builds too).
NEVER_REACHED_S = 3600.0
# Wall-clock figures of a flight: they differ from run to run.
TIMED = ("mpc_ms", "real_time", "wall_time", "sync_lookup_us")


def scene(name, cache={}):  # noqa: B006 - a per-process cache of loaded scenes
    if name not in cache:
        cache[name] = tp.Scene.load(REPO / "scenarios" / name / "scenario.yaml")
    return cache[name]


def path_record(key):
    """The record of path ``scenario/planner/seed``: status, waypoints and counts."""
    scenario, planner, seed = key.split("/")
    path = scene(scenario).plan(planner=planner, seed=int(seed), time_limit=NEVER_REACHED_S,
                                simplify_time=NEVER_REACHED_S)
    # The doubles round-trip through JSON exactly, so lists compare bit for bit.
    return {
        "status": path.status,
        "formation": np.asarray(path.formation).tolist(),
        "uav1": np.asarray(path.uav1).tolist(),
        "uav2": np.asarray(path.uav2).tolist(),
        "validity_checks": path.stats.validity_checks,
        "raw_waypoints": path.stats.raw_waypoints,
        "reverted": path.stats.simplification_reverted,
    }


def flight_record(key):
    """The record of flight ``scenario/disturbed``: its summary without wall-clock figures, its
    log's columns and the SHA-256 of its log without the MPC's timings.

    The flights were recorded before the dynamic rope and the separate plant existed, and the
    bindings now default to both, so the recipe pins ``rope="static", plant="nominal"``.
    """
    scenario, disturbed = key.split("/")
    sc = scene(scenario)
    path = sc.with_margin(0.02).plan(seed=1, time_limit=NEVER_REACHED_S,
                                     simplify_time=NEVER_REACHED_S)
    flight = tp.simulate(sc, path, disturbance=disturbed == "True", seed=1,
                         tracking_margin=0.02, rope="static", plant="nominal")
    columns = flight.columns
    keep = [i for i, c in enumerate(columns) if not c.startswith("mpc_ms")]
    log = np.ascontiguousarray(flight.log[:, keep])
    return {
        "summary": untimed(flight.summary),
        "log_sha256": hashlib.sha256(log.tobytes()).hexdigest(),
        "columns": columns,
    }


def untimed(summary):
    return {k: v for k, v in summary.items() if not k.startswith(TIMED)}
