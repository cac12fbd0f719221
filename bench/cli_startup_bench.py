#!/usr/bin/env python3
"""Wall time of whole CLI commands, start-up included: what a user waits for.

Runs each command N times as a fresh process (``subprocess``, output discarded) after one
untimed warm-up run (byte-code caches, page cache), and prints a Markdown table of the median
and the minimum wall time per command, with the load average before and after (this machine is
shared: the minimum is the least disturbed run). The commands, on the tunnel scenario:
``--version``, ``plan``, ``check``, ``fly`` with its figures and ``fly --no-figures``.

Usage::

    TETHERPLAN_LIB=build/libtetherplan.so python bench/cli_startup_bench.py --runs 10

``--cli`` times another launcher (e.g. the ``tetherplan`` console script of a ``pip
install``); ``--only plan,check`` a subset. Progress goes to stderr, the table to stdout (and to
--out-md).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "tunnel" / "scenario.yaml"


def commands(out_dir: pathlib.Path) -> dict:
    """Name -> arguments after the launcher."""
    return {
        "version": ["--version"],
        "plan": ["plan", str(SCENARIO)],
        "check": ["check", str(SCENARIO)],
        "fly": ["fly", str(SCENARIO), "--out", str(out_dir / "fly")],
        "fly-no-figures": ["fly", str(SCENARIO), "--out", str(out_dir / "fly_nofig"),
                           "--no-figures"],
    }


def wall_times(argv: list, runs: int) -> list:
    """Wall seconds of ``runs`` runs of ``argv`` (after one untimed warm-up run); a failing
    run (exit status other than 0) stops the benchmark."""
    times = []
    for index in range(runs + 1):
        start = time.perf_counter()
        done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True, check=False)
        elapsed = time.perf_counter() - start
        if done.returncode != 0:
            sys.exit(f"cli_startup_bench: {' '.join(argv)} exited {done.returncode}:\n"
                     f"{done.stderr}")
        if index > 0:
            times.append(elapsed)
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=10, help="timed runs per command")
    parser.add_argument("--fly-runs", type=int, help="timed runs of the fly commands "
                                                     "(default: --runs)")
    parser.add_argument("--cli", default=str(ROOT / "scripts" / "tetherplan"),
                        help="the launcher to time (default: scripts/tetherplan)")
    parser.add_argument("--only", help="comma-separated subset of "
                                       "version,plan,check,fly,fly-no-figures")
    parser.add_argument("--out-md", help="also write the table here")
    args = parser.parse_args()

    rows = []
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="cli_startup_bench.") as tmp:
        table = commands(pathlib.Path(tmp))
        names = args.only.split(",") if args.only else list(table)
        for name in names:
            runs = args.fly_runs if name.startswith("fly") and args.fly_runs else args.runs
            print(f"cli_startup_bench: {name} x {runs}", file=sys.stderr)
            times = wall_times([args.cli, *table[name]], runs)
            rows.append((name, " ".join(table[name]).replace(str(ROOT) + "/", ""), runs,
                         statistics.median(times), min(times)))
    load_after = os.getloadavg()[0]

    lines = [f"`{pathlib.Path(args.cli).name}`, {os.cpu_count()} cores, load average (1 min) "
             f"{load_before:.2f} before / {load_after:.2f} after", "",
             "| command | runs | median wall | min wall |", "| --- | --- | --- | --- |"]
    lines += [f"| `tetherplan {command}` | {runs} | {median:.3f} s | {least:.3f} s |"
              for _, command, runs, median, least in rows]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out_md:
        pathlib.Path(args.out_md).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
