"""SIGINT, SIGTERM and SIGKILL at seeded-random moments of ``scripts/tetherplan plan`` and
``fly`` (issue #9, item 6).

Every run must end with 130 (SIGINT) / 143 (SIGTERM), or 0 when it finished first, print no
traceback and exactly ``interrupted`` when interrupted, leave its output complete (every
expected file) or absent, and leave no temporary behind. SIGKILL cannot be handled: its runs
may leave hidden temporaries, ``.NAME.tmp-PID-*`` beside the target and nothing else, and the
next run of the command removes them (those of dead processes; ``_files``). Every file has the
mode 0666 and every directory 0777 less the umask the test sets (0o027).

Delays start at 0.3 s: before that the signal can reach bash before it execs Python, or
Python before it runs the script's first line, where no program can handle it.
"""

import json
import os
import pathlib
import random
import re
import signal
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "tetherplan"
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
UMASK = 0o027
FLY_FILES = {"path.json", "sim.csv", "trajectory.csv", "rope.csv", "formation.png",
             "flight3d.png", "tracking_error.png", "mpc_solve_time.png", "rope_dynamics.png",
             "flight.html", "trajectory_pieces.csv"}
EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}
HIDDEN_TEMPORARY = r"^\.{name}\.tmp-\d+-"


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """scripts/tetherplan with this interpreter as its python3 (as test_planning.run_cli)."""
    bin_dir = tmp_path_factory.mktemp("bin")
    shim = bin_dir / "python3"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
    shim.chmod(0o755)
    return dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}",
                MPLBACKEND="Agg")


def run(env, args, signum=None, delay_s=0.0):
    """Runs the CLI (umask UMASK), sends ``signum`` after ``delay_s``; (returncode, stderr)."""
    process = subprocess.Popen([str(CLI), *map(str, args)], env=env, umask=UMASK,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if signum is not None:
        try:
            process.wait(timeout=delay_s)
        except subprocess.TimeoutExpired:
            process.send_signal(signum)
    _, stderr = process.communicate(timeout=120)
    return process.returncode, stderr


def check_ending(signum, returncode, stderr, label):
    assert "Traceback" not in stderr, f"{label}: {stderr}"
    if signum == signal.SIGKILL:
        assert returncode in (0, -signal.SIGKILL), f"{label}: {returncode} {stderr}"
        return returncode == 0
    assert returncode in (0, EXIT_STATUS[signum]), f"{label}: {returncode} {stderr}"
    if returncode != 0:
        assert stderr == "interrupted\n", f"{label}: {stderr!r}"
    return returncode == 0


def check_modes(path: pathlib.Path, label):
    for entry in [path, *path.rglob("*")] if path.is_dir() else [path]:
        want = (0o777 if entry.is_dir() else 0o666) & ~UMASK
        assert entry.stat().st_mode & 0o777 == want, f"{label}: {entry} {oct(entry.stat().st_mode)}"


def check_leftovers(parent: pathlib.Path, target: pathlib.Path, killed: bool, label):
    """Nothing in ``parent`` but the target, and after a SIGKILL hidden temporaries of it."""
    pattern = re.compile(HIDDEN_TEMPORARY.format(name=re.escape(target.name)))
    for entry in parent.iterdir():
        if entry == target:
            continue
        assert killed and pattern.match(entry.name), f"{label}: left behind {entry.name}"


def delays(seed, count, low_s, high_s):
    generator = random.Random(seed)
    return [generator.uniform(low_s, high_s) for _ in range(count)]


def check_plan_output(out: pathlib.Path, finished: bool, label):
    if finished:
        assert out.exists(), label
    if out.exists():
        assert json.loads(out.read_text())["status"] == "solved", label
        check_modes(out, label)


def check_fly_output(out: pathlib.Path, finished: bool, label):
    if finished:
        assert out.is_dir(), label
    if out.exists():
        assert {p.name for p in out.iterdir()} == FLY_FILES, label
        check_modes(out, label)


# (command arguments, output check, delay range s, runs per signal): the delays spread over a
# run's length on the development machine, Python's start-up (~0.2 s) included. bitstar plans
# for its whole time limit (rrt solves the tunnel in ~0.3 s, before most signals), which leaves
# it time to solve on a loaded machine too.
COMMANDS = {
    "plan": (lambda out: ["plan", TUNNEL, "--out", out, "--planner", "bitstar", "--time-limit",
                          3, "--seed", 1],
             check_plan_output, (0.05, 3.3), 4),
    "fly": (lambda out: ["fly", TUNNEL, "--out", out, "--seed", 1],
            check_fly_output, (0.3, 7.0), 3),
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_signals_leave_complete_or_absent_outputs(command, env, tmp_path):
    arguments, check_output, (low_s, high_s), runs = COMMANDS[command]
    parent = tmp_path / "out"
    out = parent / ("path.json" if command == "plan" else "flight")
    parent.mkdir()
    parent.chmod(0o777 & ~UMASK)
    killed = False
    started, interrupted = time.monotonic(), 0
    # SIGKILL last, so that the final run below is the "next run" that cleans up after it.
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        for i, delay_s in enumerate(delays(int(signum), runs, low_s, high_s)):
            label = f"{command} {signal.Signals(signum).name} #{i} after {delay_s:.2f} s"
            returncode, stderr = run(env, arguments(out), signum, delay_s)
            finished = check_ending(signum, returncode, stderr, label)
            killed |= signum == signal.SIGKILL and not finished
            interrupted += not finished
            check_output(out, finished, label)
            check_leftovers(parent, out, killed, label)
    # The next, uninterrupted run completes its output and removes what the killed ones left.
    returncode, stderr = run(env, arguments(out))
    assert returncode == 0 and "Traceback" not in stderr, stderr
    check_output(out, True, f"{command} final run")
    check_leftovers(parent, out, False, f"{command} final run")
    print(f"{command}: {3 * runs + 1} runs ({interrupted} interrupted) in "
          f"{time.monotonic() - started:.1f} s")
    assert interrupted > 0, "every run finished before its signal: the test tested nothing"


def test_stale_temporaries_of_running_processes_stay(tmp_path):
    """A concurrent run's temporaries (a live PID) are not removed; a dead one's are."""
    from tetherplan._files import remove_stale_temporaries

    target = tmp_path / "flight"
    live = tmp_path / f".flight.tmp-{os.getpid()}-abc"
    dead_pid = 2 ** 22 + 1  # above Linux's pid_max default: never running
    dead = tmp_path / f".flight.tmp-{dead_pid}-abc"
    dead_file = tmp_path / f".flight.tmp-{dead_pid}-def"
    other = tmp_path / f".other.tmp-{dead_pid}-abc"
    for directory in (live, dead, other):
        directory.mkdir()
    (dead / "sim.csv").write_text("x")
    dead_file.write_text("x")
    remove_stale_temporaries(target)
    assert live.exists() and other.exists()
    assert not dead.exists() and not dead_file.exists()
