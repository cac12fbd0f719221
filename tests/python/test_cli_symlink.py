"""scripts/tetherplan works through symlinks on PATH (issue #11): it finds its package and the
library from the file the links resolve to, from any working directory."""

import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"


def _env(bin_dir: pathlib.Path) -> dict:
    # No PYTHONPATH: the script itself must point Python at <repo>/python. A python3 shim for
    # trees without .venv (the script falls back to python3 on PATH).
    shim = bin_dir / "python3"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
    shim.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    return env


def test_a_chain_of_symlinks_on_path_runs_the_cli(tmp_path):
    bin_dir, elsewhere = tmp_path / "bin", tmp_path / "elsewhere"
    bin_dir.mkdir()
    elsewhere.mkdir()
    (elsewhere / "tp-link").symlink_to(ROOT / "scripts" / "tetherplan")
    (bin_dir / "tetherplan").symlink_to(os.path.relpath(elsewhere / "tp-link", bin_dir))
    env = _env(bin_dir)

    version = subprocess.run(["tetherplan", "--version"], capture_output=True, text=True,
                             env=env, cwd=tmp_path, timeout=120)
    assert version.returncode == 0, version.stderr
    assert version.stdout.startswith("tetherplan: bindings ")

    check = subprocess.run(["tetherplan", "check", str(TUNNEL)], capture_output=True, text=True,
                           env=env, cwd=tmp_path, timeout=120)
    assert check.returncode == 0, check.stderr
    assert "start: valid" in check.stdout and "goal: valid" in check.stdout
