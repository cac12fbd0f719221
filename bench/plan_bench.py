#!/usr/bin/env python3
"""End-to-end planning benchmark: every shipped scenario x planner x seed.

For each scenario and planner it plans with seeds 1..N and reports the success rate (status
'solved') and the median and 90th percentile of the time to solution, i.e. planning plus
simplification as the library measures them (``path.stats``). Runs that do not solve count as
slower than any solved run ("> limit" when they decide a percentile). Beside it, the
OMPL-Python reference pipeline (``tests/python/ompl_reference.py``: the ``ompl`` wheel's RRT
with a python-fcl + ``tp.body_mesh`` validity callback, in its own process) on tunnel and
inclined_hole, as the ratio of its median to tetherplan's rrt median.

Usage::

    TETHERPLAN_LIB=build/libtetherplan.so python bench/plan_bench.py --seeds 20 --time-limit 10 \\
        --planners rrt,rrtconnect,rrtstar,informed_rrtstar,bitstar,prm,lazyprm,kpiece \\
        --planner-time-limit rrtstar=2 --out-md bench/results.md

Progress goes to stderr, the Markdown tables to stdout (and to --out-md).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import functools
import math
import os
import pathlib
import platform
import sys
import time

# numpy's OpenBLAS threads would spin beside the planner being timed (2 cores here).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "python"), str(ROOT / "tests" / "python")]

import tetherplan as tp  # noqa: E402

import dense_check  # noqa: E402
import ompl_reference  # noqa: E402  (the parent side only: it imports neither ompl nor fcl)

ALL_PLANNERS = "rrt,rrtconnect,rrtstar,informed_rrtstar,bitstar,prm,lazyprm,kpiece"
REFERENCE_SCENARIOS = ("tunnel", "inclined_hole")


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def percentile(times, solved, q):
    """q-th percentile of the times, unsolved runs counting as +inf (None if it is one)."""
    values = np.where(solved, times, np.inf)
    k = max(0, math.ceil(q / 100 * len(values)) - 1)   # nearest-rank
    value = np.sort(values)[k]
    return None if not np.isfinite(value) else float(value)


def source_revision() -> str:
    """The repository's commit (with '+changes' when the tree differs from it), or '?'."""
    import subprocess
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                                "core", "capi", "scenarios"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "?"
    return f"commit {head}{'+changes' if dirty else ''}" if head else "?"


def fmt_time(value, limit):
    if value is None:
        return f"> {limit:g} s"
    return f"{value * 1e3:.0f} ms" if value < 1 else f"{value:.2f} s"


def run_one(scene, planner, seed, time_limit, checker=None):
    path = scene.plan(planner=planner, seed=seed, time_limit=time_limit)
    with path:
        stats = path.stats
        record = {"status": path.status, "time": stats.planning_time + stats.simplification_time,
                  "planning": stats.planning_time, "checks": stats.validity_checks,
                  "waypoints": len(path.formation)}
        if checker is not None and path.status == "solved":
            record["dense_ok"] = checker.check(path.formation).ok
    return record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds 1..N (default 20)")
    parser.add_argument("--time-limit", type=float, default=10.0, help="s per plan (default 10)")
    parser.add_argument("--planners", default=ALL_PLANNERS, help=f"comma list ({ALL_PLANNERS})")
    parser.add_argument("--planner-time-limit", action="append", default=[], metavar="NAME=S",
                        help="time limit of one planner, e.g. rrtstar=2 (repeatable)")
    parser.add_argument("--scenarios", help="comma list (default: every shipped scenario)")
    parser.add_argument("--jobs", type=int, default=1,
                        help="plans run side by side (threads; default 1: timings undisturbed)")
    parser.add_argument("--reference-seeds", type=int, default=5,
                        help="seeds of the OMPL-Python reference per scenario (default 5; 0: skip)")
    parser.add_argument("--reference-time-limit", type=float, default=600.0,
                        help="s per reference plan (default 600)")
    parser.add_argument("--reference-concurrent", action="store_true",
                        help="run the reference (one process at a time) beside the tetherplan "
                             "runs instead of after them (saves time on a 2-core machine)")
    parser.add_argument("--verify", action="store_true",
                        help="dense-check every solved path (tests/python/dense_check.py)")
    parser.add_argument("--out-md", help="also write the Markdown tables here")
    args = parser.parse_args(argv)

    scenario_paths = dense_check.scenario_paths()
    if args.scenarios:
        wanted = args.scenarios.split(",")
        missing = [n for n in wanted if n not in scenario_paths]
        if missing:
            parser.error(f"unknown scenarios {missing} (have {sorted(scenario_paths)})")
        scenario_paths = {n: scenario_paths[n] for n in wanted}
    if not scenario_paths:
        parser.error(f"no scenarios in {dense_check.scenarios_dir()}")
    planners = args.planners.split(",")
    limits = {p: args.time_limit for p in planners}
    for item in args.planner_time_limit:
        name, _, value = item.partition("=")
        if name not in limits:
            parser.error(f"--planner-time-limit {item}: {name} is not in --planners")
        limits[name] = float(value)
    seeds = list(range(1, args.seeds + 1))
    scenes = {n: tp.Scene.load(p) for n, p in scenario_paths.items()}
    checkers = ({n: dense_check.DenseChecker.from_scene(s) for n, s in scenes.items()}
                if args.verify else {})

    t_start = time.perf_counter()
    load_before = os.getloadavg()
    reference_runs = [(n, s) for n in REFERENCE_SCENARIOS if n in scenes
                      for s in range(1, args.reference_seeds + 1)]
    reference_pool = concurrent.futures.ThreadPoolExecutor(
        1 if args.reference_concurrent else max(1, args.jobs))
    reference_futures = {}

    def start_reference():
        log(f"[OMPL-Python reference] {len(reference_runs)} runs, "
            f"{args.reference_time_limit:g} s each ...")
        for run in reference_runs:
            reference_futures[run] = reference_pool.submit(
                ompl_reference.run_reference, scenario_paths[run[0]], run[1],
                args.reference_time_limit)

    if args.reference_concurrent:
        start_reference()
    results = {}
    for name, scene in scenes.items():
        for planner in planners:
            limit = limits[planner]
            log(f"[{name} / {planner}] {len(seeds)} seeds, {limit:g} s ...")
            with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
                records = list(pool.map(functools.partial(
                    run_one, scene, planner, time_limit=limit, checker=checkers.get(name)), seeds))
            results[name, planner] = records
            solved = sum(r["status"] == "solved" for r in records)
            bad = sum(not r.get("dense_ok", True) for r in records)
            log(f"    solved {solved}/{len(records)}" + (f", {bad} FAILED the dense check" if bad
                                                       else ""))

    reference = {}
    if not args.reference_concurrent:
        start_reference()
    for run, future in reference_futures.items():
        answer = future.result()
        reference.setdefault(run[0], []).append(answer)
        log(f"    reference {run[0]} seed {run[1]}: {answer['status']}, "
            f"{answer['planning_time_s']:.1f} + {answer['simplification_time_s']:.1f} s, "
            f"{answer['validity_checks']} checks")
    reference_pool.shutdown()
    elapsed = time.perf_counter() - t_start
    load_after = os.getloadavg()

    # ---- tables ----
    lines = ["| scenario | planner | limit | success | median | p90 | median checks |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    medians = {}
    for (name, planner), records in results.items():
        times = np.array([r["time"] for r in records])
        solved = np.array([r["status"] == "solved" for r in records])
        median = percentile(times, solved, 50)
        p90 = percentile(times, solved, 90)
        medians[name, planner] = median
        checks = int(np.median([r["checks"] for r in records]))
        lines.append(f"| {name} | {planner} | {limits[planner]:g} s | "
                     f"{solved.sum()}/{len(records)} ({100 * solved.mean():.0f} %) | "
                     f"{fmt_time(median, limits[planner])} | {fmt_time(p90, limits[planner])} | "
                     f"{checks} |")
    if reference:
        lines += ["", "| scenario | OMPL-Python rrt: success | median (plan + simplify) | "
                      "median planning only | median checks | checks/s | tetherplan rrt median "
                      "| tetherplan checks/s | ratio of medians |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for name, answers in reference.items():
            solved = np.array([a["status"] == "solved" for a in answers])
            total = np.array([a["planning_time_s"] + a["simplification_time_s"] for a in answers])
            planning = np.array([a["planning_time_s"] for a in answers])
            ref_median = percentile(total, solved, 50)
            ref_plan = percentile(planning, solved, 50)
            ours = medians.get((name, "rrt"))
            ratio = (f"{ref_median / ours:.0f}x" if ref_median is not None and ours else "n/a")
            rate = np.median([a["validity_checks"] / max(a["planning_time_s"] +
                                                         a["simplification_time_s"], 1e-9)
                              for a in answers])
            own = results.get((name, "rrt"), [])
            own_rate = (f"{np.median([r['checks'] / max(r['time'], 1e-9) for r in own]):.0f}"
                        if own else "n/a")
            lines.append(
                f"| {name} | {solved.sum()}/{len(answers)} | "
                f"{fmt_time(ref_median, args.reference_time_limit)} | "
                f"{fmt_time(ref_plan, args.reference_time_limit)} | "
                f"{int(np.median([a['validity_checks'] for a in answers]))} | {rate:.0f} | "
                f"{fmt_time(ours, limits.get('rrt', args.time_limit))} | {own_rate} | {ratio} |")
    lines += ["", f"{len(seeds)} seeds per row; time = planning + simplification "
                  f"(path.stats); unsolved runs count as slower than any solved one. "
                  f"{platform.node()}, {os.cpu_count()} CPUs, load average "
                  f"{load_before[0]:.1f} -> {load_after[0]:.1f}, --jobs {args.jobs}"
                  f"{', reference run concurrently' if args.reference_concurrent else ''}, "
                  f"{elapsed / 60:.1f} min in all, tetherplan {tp.version()} "
                  f"({source_revision()})."]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.out_md:
        out = pathlib.Path(args.out_md)
        out.parent.mkdir(parents=True, exist_ok=True)
        temporary = out.with_name(out.name + ".tmp")
        temporary.write_text(text)
        os.replace(temporary, out)
    failed_dense = sum(not r.get("dense_ok", True) for recs in results.values() for r in recs)
    return 1 if failed_dense else 0


if __name__ == "__main__":
    sys.exit(main())
