"""Raced planners (``threads``, ``--threads``) and the checker override (``checker``,
``--checker``): reproducible, and the winner's path is its seed's own."""

import pathlib

import numpy as np
import pytest

import tetherplan as tp
from tetherplan import cli

REPO = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = REPO / "scenarios" / "tunnel" / "scenario.yaml"
# Ended by the planner, never by the clock: the same outcome at any machine speed.
CLOCK_FREE = {"time_limit": 3600.0, "simplify_time": 3600.0, "max_checks": 200_000}


@pytest.fixture(scope="module")
def tunnel():
    return tp.Scene.load(TUNNEL)


def test_threaded_race_is_reproducible_and_returns_the_winners_own_path(tunnel):
    raced = [tunnel.plan(seed=7, threads=2, **CLOCK_FREE) for _ in range(2)]
    assert raced[0].status == raced[1].status == "solved"
    assert raced[0].seed == raced[1].seed
    assert raced[0].seed in (7, 8)
    assert np.array_equal(raced[0].formation, raced[1].formation)
    alone = tunnel.plan(seed=raced[0].seed, threads=1, **CLOCK_FREE)
    assert np.array_equal(alone.formation, raced[0].formation)
    assert alone.stats.validity_checks == raced[0].stats.validity_checks


def test_one_thread_is_the_library_default(tunnel):
    default = tunnel.plan(seed=5, **CLOCK_FREE)
    one = tunnel.plan(seed=5, threads=1, **CLOCK_FREE)
    assert default.seed == one.seed == 5
    assert np.array_equal(default.formation, one.formation)


def test_bad_thread_count_names_the_field(tunnel):
    with pytest.raises(tp.TetherplanError) as error:
        tunnel.plan(seed=1, threads=257, **CLOCK_FREE)
    assert "threads" in error.value.message and "257" in error.value.message


def test_checker_override_loads_and_plans():
    fcl = tp.Scene.load(TUNNEL, checker="fcl")
    assert fcl.plan(seed=3, **CLOCK_FREE).status == "solved"
    with pytest.raises(ValueError, match="checker"):
        tp.Scene.load(TUNNEL, checker="gjk")


def test_cli_plan_names_the_winning_seed(capsys):
    assert cli.main(["plan", str(TUNNEL), "--seed", "7", "--threads", "2",
                     "--checker", "fcl"]) == 0
    out = capsys.readouterr().out
    assert "solved (seed 7)" in out or "solved (seed 8)" in out
