"""Cancelling through the Python API: ``CancelToken`` with ``Scene.plan``, ``simulate`` and
``plan_and_fly``, exceptions (KeyboardInterrupt included) raised by a progress callback, and
error messages for people (``TetherplanError.reason``, the CLI's messages).

Progress is counted in callbacks; the only clock is a generous bound on joining a cancelled
call, which would otherwise run for an hour.
"""

import os
import pathlib
import subprocess
import sys
import threading
import time

import pytest

import tetherplan as tp
from tetherplan import lowlevel as ll

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
JOIN_BOUND_S = 60


@pytest.fixture(scope="module")
def scene():
    return tp.Scene.load(TUNNEL)


@pytest.fixture(scope="module")
def flyable(scene):
    """A tunnel path planned with the body grown by the default tracking margin."""
    return scene.with_margin(0.02).plan(seed=1, max_checks=200_000)


def test_a_token_requested_from_another_thread_stops_planning(scene):
    blocked = scene.with_margin(0.25)  # start and goal valid, the tunnel impassable
    assert blocked.plan(max_checks=20_000).status != "solved"
    token = tp.CancelToken()
    outcome = {}

    def plan():
        try:
            outcome["path"] = blocked.plan(planner="rrtstar", time_limit=3600, cancel=token)
        except BaseException as error:  # noqa: B036 -- checked below
            outcome["error"] = error

    worker = threading.Thread(target=plan, daemon=True)
    worker.start()
    time.sleep(0.2)
    assert worker.is_alive()
    token.request()
    worker.join(JOIN_BOUND_S)
    assert not worker.is_alive()
    assert isinstance(outcome.get("error"), tp.Cancelled), outcome
    assert outcome["error"].code == ll.Status.TP_ERR_CANCELLED
    assert outcome["error"].reason == "planning cancelled"


class Raising:
    """A progress callback that raises `error` once past `at`, counting its calls."""

    def __init__(self, error, at=0.1):
        self.error, self.at = error, at
        self.calls = self.calls_after = 0
        self.raised = False

    def __call__(self, fraction):
        self.calls += 1
        if self.raised:
            self.calls_after += 1
        elif fraction > self.at:
            self.raised = True
            raise self.error


@pytest.mark.parametrize("error", [KeyboardInterrupt(), ValueError("from the callback")])
def test_what_the_progress_callback_raises_stops_the_flight_and_is_raised(scene, flyable, error):
    progress = Raising(error)
    with pytest.raises(type(error)) as raised:
        tp.simulate(scene, flyable, progress=progress, monitor_clearance=False)
    assert raised.value is error
    assert progress.raised and progress.calls_after <= 1  # stopped, not flown to the end
    # The same options fly to the end without the exception.
    flight = tp.simulate(scene, flyable, progress=Raising(error, at=2.0), monitor_clearance=False)
    assert flight.valid


def test_keyboard_interrupt_in_plan_and_fly_progress(scene):
    progress = Raising(KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt):
        tp.plan_and_fly(scene, {"seed": 1}, progress=progress, monitor_clearance=False)
    assert progress.raised and progress.calls_after <= 1


def test_a_requested_token_cancels_and_a_reset_one_does_not(scene, flyable):
    token = tp.CancelToken()
    token.request()
    with pytest.raises(tp.Cancelled, match=r"tp_fly: flight \w+ cancelled"):
        tp.simulate(scene, flyable, cancel=token)
    with pytest.raises(tp.Cancelled):
        tp.plan_and_fly(scene, {"seed": 1}, cancel=token)
    with pytest.raises(tp.Cancelled):
        scene.plan(seed=1, cancel=token)
    token.reset()
    assert scene.plan(seed=1, cancel=token).status == "solved"
    assert isinstance(tp.Cancelled(-8, "x"), tp.TetherplanError)


def test_cancel_must_be_a_token(scene, flyable):
    with pytest.raises(TypeError, match="CancelToken"):
        scene.plan(cancel="yes")
    with pytest.raises(TypeError, match="CancelToken"):
        tp.simulate(scene, flyable, cancel=object())


def test_reason_is_the_message_without_the_function_name():
    with pytest.raises(tp.TetherplanError) as raised:
        tp.Scene.load(ROOT / "no" / "such.yaml")
    assert raised.value.message.startswith("tp_scene_load: ")
    assert raised.value.reason == raised.value.message[len("tp_scene_load: "):]
    assert "does not exist" in raised.value.reason


def run_cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "tetherplan.cli", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=120)


def test_cli_messages_name_the_problem_not_the_function(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    cases = {tmp_path / "missing.yaml": "does not exist", tmp_path: "is a directory",
             fifo: "is not a regular file"}
    if os.geteuid() != 0:  # root reads anything
        unreadable = tmp_path / "unreadable.yaml"
        unreadable.write_text(TUNNEL.read_text())
        unreadable.chmod(0)
        cases[unreadable] = "permission denied"
    for scenario, said in cases.items():
        done = run_cli("plan", scenario)
        assert done.returncode == 1, done.stderr
        assert said in done.stderr and "tp_" not in done.stderr, done.stderr
        assert "Traceback" not in done.stderr
    # A mesh path that is a directory.
    text = TUNNEL.read_text().replace("mesh: tunnel.stl", f"mesh: {tmp_path}")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text.replace("mesh: ground.stl", f"mesh: {TUNNEL.parent / 'ground.stl'}"))
    done = run_cli("plan", scenario)
    assert done.returncode == 1 and "is a directory" in done.stderr, done.stderr
    assert "tp_" not in done.stderr, done.stderr
