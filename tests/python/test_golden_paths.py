"""Refactoring must not change behaviour: plans and flights replayed against recordings.

tests/data/golden_paths.json holds paths recorded before the layered-core refactor (every
reproducible planner, five scenarios, seeds 1-3, recorded with a 30 s limit; only the runs that
ended well before it, so that the clock did not end them) and the flights of the five scenarios
with and without the default disturbance. A change that is meant to change paths or
flights re-records them with ``tests/python/record_golden.py`` (the same keys, the recipe of
``golden_recipe.py``) and says why in its commit.

The flights were recorded before the dynamic rope and the separate plant existed, and the
bindings now default to both, so the replay pins ``rope="static", plant="nominal"``: that it
still replays bit for bit is issue 10's oracle "a flight with --rope static --plant nominal
reproduces today's results exactly".
"""

import json

import pytest

from golden_recipe import GOLDEN_FILE, flight_record, path_record, untimed

GOLDEN = json.loads(GOLDEN_FILE.read_text())


@pytest.mark.parametrize("key", sorted(GOLDEN["paths"]))
def test_path_is_bit_identical(key):
    assert path_record(key) == GOLDEN["paths"][key]


@pytest.mark.parametrize("key", sorted(GOLDEN["flights"]))
def test_flight_is_unchanged(key):
    want = dict(GOLDEN["flights"][key])
    want["summary"] = untimed(want["summary"])
    assert flight_record(key) == want
