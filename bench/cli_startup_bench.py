#!/usr/bin/env python3
"""Wall time of whole CLI commands, start-up included: what a user waits for.

Runs each command N times as a fresh process (``subprocess``, output discarded) after one
untimed warm-up run (byte-code caches, page cache), and prints a Markdown table of the median
and the minimum wall time and the median CPU time (user + system, the command's children
included) per command, with the load average before and after (this machine is shared: the
minimum is the least disturbed run, and CPU time depends less on the others' load). The
commands, on the tunnel scenario: ``--version``, ``plan``, ``check``, ``fly`` with its figures
and flight.html, ``fly --no-html`` (the PNG figures only), and ``fly --no-figures --no-html``
(no drawing).

Usage::

    TETHERPLAN_LIB=build/libtetherplan.so python bench/cli_startup_bench.py --runs 10

``--cli`` times another launcher (e.g. the ``tetherplan`` console script of a ``pip
install``; given twice, both, their runs alternating); ``--only plan,check`` a subset. Progress
goes to stderr, the table to stdout (and to --out-md).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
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
        "fly-no-html": ["fly", str(SCENARIO), "--out", str(out_dir / "fly_nohtml"), "--no-html"],
        "fly-no-figures": ["fly", str(SCENARIO), "--out", str(out_dir / "fly_nofig"),
                           "--no-figures", "--no-html"],
    }


def timed_run(argv: list) -> tuple:
    """(wall s, CPU s) of one run of ``argv``: CPU is user + system of the process and of the
    children it waited for (fly's figure process); a failing run stops the benchmark."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"cli_startup_bench: {' '.join(map(str, argv))} exited {done.returncode}:\n"
                 f"{done.stderr}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=10, help="timed runs per command")
    parser.add_argument("--fly-runs", type=int, help="timed runs of the fly commands "
                                                     "(default: --runs)")
    parser.add_argument("--cli", action="append",
                        help="a launcher to time (default: scripts/tetherplan); given twice or "
                             "more, their runs alternate (a fair comparison on a loaded "
                             "machine)")
    parser.add_argument("--only", help="comma-separated subset of "
                                       "version,plan,check,fly,fly-no-html,fly-no-figures")
    parser.add_argument("--out-md", help="also write the table here")
    args = parser.parse_args()
    launchers = args.cli or [str(ROOT / "scripts" / "tetherplan")]

    rows = []
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="cli_startup_bench.") as tmp:
        table = commands(pathlib.Path(tmp))
        for name in args.only.split(",") if args.only else list(table):
            runs = args.fly_runs if name.startswith("fly") and args.fly_runs else args.runs
            print(f"cli_startup_bench: {name} x {runs}", file=sys.stderr)
            samples = {cli: [] for cli in launchers}
            for index in range(runs + 1):  # run 0: the untimed warm-up
                for cli in launchers:
                    sample = timed_run([cli, *table[name]])
                    if index > 0:
                        samples[cli].append(sample)
            shown = " ".join(table[name]).replace(str(ROOT) + "/", "").replace(tmp, "DIR")
            for cli in launchers:
                walls = [wall for wall, _ in samples[cli]]
                cpus = [cpu for _, cpu in samples[cli]]
                rows.append((cli, shown, runs, statistics.median(walls), min(walls),
                             statistics.median(cpus)))
    load_after = os.getloadavg()[0]

    lines = [f"{os.cpu_count()} cores, load average (1 min) {load_before:.2f} before / "
             f"{load_after:.2f} after", ""]
    several = len(launchers) > 1
    lines += ["| command |" + (" launcher |" if several else "") +
              " runs | median wall | min wall | median CPU |",
              "| --- |" + (" --- |" if several else "") + " --- | --- | --- | --- |"]
    lines += [f"| `tetherplan {command}` |" + (f" `{cli}` |" if several else "") +
              f" {runs} | {median:.3f} s | {least:.3f} s | {cpu:.3f} s |"
              for cli, command, runs, median, least, cpu in rows]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out_md:
        pathlib.Path(args.out_md).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
