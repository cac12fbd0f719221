"""The CLI's start-up imports only what a command needs, the launcher keeps OpenBLAS to one
thread unless told otherwise, and fly's figures drawn in two processes (issue #11, item 3).
Timings are measured by bench/cli_startup_bench.py, not asserted here."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"

# Runs main(argv) and prints the heavy modules it imported (also when argparse exits).
_PROBE = """import sys
from tetherplan.cli import main
heavy = {"matplotlib", "mpl_toolkits", "PIL", "plotly", "yaml", "dask", "distributed",
         "rosbags", "tqdm"}
try:
    status = main(sys.argv[1:])
finally:
    print("IMPORTED", sorted({m.split(".")[0] for m in sys.modules} & heavy))
sys.exit(status)
"""


def _imported(tmp_path, *argv) -> list:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "python")}
    done = subprocess.run([sys.executable, "-c", _PROBE, *map(str, argv)], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    line = next(line for line in done.stdout.splitlines() if line.startswith("IMPORTED"))
    return eval(line.removeprefix("IMPORTED "))  # a list literal printed above


@pytest.mark.parametrize("argv", [("plan", TUNNEL), ("check", TUNNEL), ("--version",)],
                         ids=["plan", "check", "version"])
def test_commands_that_do_not_draw_import_no_plotting_module(tmp_path, argv):
    assert _imported(tmp_path, *argv) == []


def test_fly_without_figures_and_html_imports_no_plotting_module(tmp_path):
    out = tmp_path / "f"
    assert _imported(tmp_path, "fly", TUNNEL, "--out", out, "--no-figures", "--no-html") == []
    assert sorted(p.name for p in out.iterdir()) == [
        "path.json", "rope.csv", "sim.csv", "trajectory.csv", "trajectory_pieces.csv"]


def test_fly_html_alone_imports_no_matplotlib(tmp_path):
    imported = _imported(tmp_path, "fly", TUNNEL, "--out", tmp_path / "f", "--no-figures")
    assert "plotly" in imported and "matplotlib" not in imported
    assert (tmp_path / "f" / "flight.html").is_file()


def _fake_tree(tmp_path) -> pathlib.Path:
    """A copy of scripts/tetherplan whose .venv python prints the thread variables it got."""
    (tmp_path / "scripts").mkdir()
    shutil.copy2(ROOT / "scripts" / "tetherplan", tmp_path / "scripts" / "tetherplan")
    python = tmp_path / ".venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text('#!/bin/sh\necho "${OPENBLAS_NUM_THREADS-unset} ${OMP_NUM_THREADS-unset}"\n')
    python.chmod(0o755)
    return tmp_path / "scripts" / "tetherplan"


@pytest.mark.parametrize("given, expected", [
    ({}, "1 1"),
    ({"OPENBLAS_NUM_THREADS": "2"}, "2 unset"),
    ({"OMP_NUM_THREADS": "3"}, "unset 3"),
    ({"OPENBLAS_NUM_THREADS": ""}, " unset"),
])
def test_launcher_limits_blas_threads_unless_the_user_chose(tmp_path, given, expected):
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    done = subprocess.run([_fake_tree(tmp_path), "plan"], capture_output=True, text=True,
                          env={**env, **given}, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == expected + "\n"


def _write(path: pathlib.Path, text: str) -> None:
    path.write_text(text)


def test_run_split_runs_both_groups_and_raises_what_the_child_raised(tmp_path):
    from tetherplan._parallel import run_split

    def fail():
        raise ValueError("child job failed")

    run_split([lambda: _write(tmp_path / "a", f"{os.getpid()}")],
              [lambda: _write(tmp_path / "b", f"{os.getpid()}")])
    assert (tmp_path / "b").read_text() == str(os.getpid())
    assert (tmp_path / "a").read_text().isdigit()  # the child's pid, or ours on one CPU
    with pytest.raises(ValueError, match="child job failed"):
        run_split([fail], [lambda: _write(tmp_path / "c", "parent")])
    assert (tmp_path / "c").read_text() == "parent"  # this process's jobs ran to their end
