#!/usr/bin/env python3
"""tetherplan's rrt against the fair Python pipeline (tests/python/ompl_reference.py), seed for
seed: CPU time, outcome, waypoints and path length of each, and the median ratio.

    TETHERPLAN_LIB=build/libtetherplan.so nice .venv/bin/python bench/reference_bench.py \\
        --scenarios tunnel inclined_hole --seeds 1-10 [--report FILE.md] [--json FILE.json]
    .venv/bin/python bench/reference_bench.py --tables-from FILE.json ... [--report FILE.md]

For each scenario and seed, in turn: tetherplan (ctypes package, ``rrt``, ``threads=1``, the
scenario's other settings) ``--tp-repeats`` times in this process, its CPU time (process time
around ``Scene.plan``) the median of the repeats; then the reference in its own process
(``run_reference``: the wheel's libompl must stay out of this one), its CPU time measured
inside the child over search, simplification and re-check (the scene load excluded on both
sides). Both paths are also re-checked by the core (``Path.from_formation``). A reference seed
that fails, times out or crashes is reported as such; its CPU time then counts as a lower
bound. Progress goes to stderr, the table to stdout (and ``--report``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO / "python"), str(REPO / "tests" / "python")]

import tetherplan as tp  # noqa: E402

import ompl_reference  # noqa: E402  (imports neither ompl nor fcl in this process)


def parse_seeds(text: str) -> list:
    """'1-10,15,20-22' → [1, ..., 10, 15, 20, 21, 22]."""
    seeds = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        seeds += list(range(int(lo), int(hi or lo) + 1))
    return seeds


def scenario_path(name: str) -> pathlib.Path:
    path = pathlib.Path(name)
    return path if path.suffix in (".yaml", ".yml") else REPO / "scenarios" / name / "scenario.yaml"


def progress(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def core_accepts(scene, formation, resolution: float) -> bool:
    """Whether the core's dense re-check (CheckedPath) accepts the waypoints."""
    try:
        tp.Path.from_formation(scene, formation, resolution)
        return True
    except tp.TetherplanError:
        return False


def run_tetherplan(scene, seed: int, repeats: int) -> dict:
    cpu = []
    for _ in range(repeats):
        c0 = time.process_time()
        path = scene.plan(planner="rrt", seed=seed, threads=1)
        cpu.append(time.process_time() - c0)
    stats = path.stats
    solved = path.status == "solved"
    return {"status": path.status, "cpu_s": statistics.median(cpu),
            "waypoints": len(path.formation) if solved else 0,
            "length_m": 0.5 * (stats.uav1_length + stats.uav2_length) if solved else None,
            "checks": stats.validity_checks, "search_wall_s": stats.planning_time,
            "simplify_wall_s": stats.simplification_time,
            "core_ok": solved and core_accepts(scene, path.formation,
                                               scene.plan_options().motion_resolution)}


def run_python(scene, path: pathlib.Path, seed: int, args) -> dict:
    try:
        answer = ompl_reference.run_reference(path, seed, args.time_limit, python=args.python,
                                              timeout=args.timeout)
    except subprocess.TimeoutExpired:
        return {"status": "killed", "cpu_s": args.timeout, "waypoints": 0, "length_m": None,
                "checks": None, "core_ok": False, "note": f"killed after {args.timeout:.0f} s"}
    except (RuntimeError, ValueError) as error:  # a crash or an unreadable answer
        return {"status": "error", "cpu_s": None, "waypoints": 0, "length_m": None,
                "checks": None, "core_ok": False, "note": str(error).strip().splitlines()[-1]}
    solved = answer["status"] == "solved"
    return {"status": answer["status"], "cpu_s": answer.get("cpu_time_s"),
            "waypoints": len(answer["formation"]) if solved else 0,
            "length_m": (0.5 * (answer["uav1_length_m"] + answer["uav2_length_m"])
                         if solved else None),
            "checks": answer.get("validity_checks"), "search_wall_s": answer["planning_time_s"],
            "simplify_wall_s": answer["simplification_time_s"],
            "core_ok": solved and core_accepts(scene, answer["formation"],
                                               scene.plan_options().motion_resolution)}


def fmt(value, spec: str, none: str = "–") -> str:
    return none if value is None else format(value, spec)


def table(rows: list) -> list:
    lines = ["| scenario | seed | tetherplan | CPU ms | wp | length m | reference | CPU s | wp | "
             "length m | checks | ratio |", "|" + " --- |" * 12]
    for r in rows:
        t, p = r["tetherplan"], r["reference"]
        ratio = p["cpu_s"] / t["cpu_s"] if p["cpu_s"] and t["cpu_s"] else None
        mark = lambda x: x["status"] + ("" if x["status"] != "solved" or x["core_ok"]  # noqa: E731
                                        else " (core re-check FAILED)")
        lines.append(f"| {r['scenario']} | {r['seed']} | {mark(t)} | {t['cpu_s'] * 1e3:.1f} | "
                     f"{t['waypoints']} | {fmt(t['length_m'], '.2f')} | {mark(p)} | "
                     f"{fmt(p['cpu_s'], '.1f')} | {p['waypoints']} | {fmt(p['length_m'], '.2f')} | "
                     f"{fmt(p['checks'], 'd')} | {fmt(ratio, '.0f')} |")
    return lines


def summary(rows: list) -> list:
    lines = ["| scenario | seeds | tetherplan solved | median CPU | reference solved | "
             "median CPU | median of per-seed ratios | ratio of medians |", "|" + " --- |" * 8]
    for name in dict.fromkeys(r["scenario"] for r in rows):
        mine = [r for r in rows if r["scenario"] == name]
        t_cpu = [r["tetherplan"]["cpu_s"] for r in mine]
        p_cpu = [r["reference"]["cpu_s"] for r in mine if r["reference"]["cpu_s"] is not None]
        ratios = [r["reference"]["cpu_s"] / r["tetherplan"]["cpu_s"] for r in mine
                  if r["reference"]["cpu_s"] is not None]
        solved = {side: sum(r[side]["status"] == "solved" for r in mine)
                  for side in ("tetherplan", "reference")}
        p_median = statistics.median(p_cpu) if p_cpu else None
        lines.append(
            f"| {name} | {len(mine)} | {solved['tetherplan']} | "
            f"{statistics.median(t_cpu) * 1e3:.1f} ms | {solved['reference']} | "
            f"{fmt(p_median, '.2f')} s | "
            f"{fmt(statistics.median(ratios) if ratios else None, '.0f')}× | "
            f"{fmt(p_median / statistics.median(t_cpu) if p_cpu else None, '.0f')}× |")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenarios", nargs="+", default=["tunnel", "inclined_hole"],
                        help="bundled scenario names or scenario.yaml paths")
    parser.add_argument("--seeds", default="1-10", help="e.g. 1-10,15 (default 1-10)")
    parser.add_argument("--time-limit", type=float, default=600.0,
                        help="the reference's search time limit, s (default 600)")
    parser.add_argument("--timeout", type=float, default=900.0,
                        help="kill a reference process after this many s (default 900)")
    parser.add_argument("--tp-repeats", type=int, default=3,
                        help="tetherplan runs per seed, median CPU time (default 3)")
    parser.add_argument("--python", default=sys.executable,
                        help="the interpreter with the ompl wheel and python-fcl")
    parser.add_argument("--report", type=pathlib.Path, help="also write the tables here (.md)")
    parser.add_argument("--json", type=pathlib.Path, help="also write every row here")
    parser.add_argument("--tables-from", type=pathlib.Path, nargs="+", metavar="JSON",
                        help="only print the tables of rows --json wrote (one file or more)")
    args = parser.parse_args(argv)

    if args.tables_from:
        rows = [row for path in args.tables_from for row in json.loads(path.read_text())]
        return write_tables(rows, args.report)
    rows = []
    seeds = parse_seeds(args.seeds)
    for name in args.scenarios:
        path = scenario_path(name)
        scene = tp.Scene.load(path)
        scene.plan(planner="rrt", seed=seeds[0], threads=1)  # warm-up, untimed
        for seed in seeds:
            t = run_tetherplan(scene, seed, args.tp_repeats)
            progress(f"[{scene.name} seed {seed}] tetherplan {t['status']} "
                     f"{t['cpu_s'] * 1e3:.1f} ms CPU; reference ...")
            p = run_python(scene, path, seed, args)
            progress(f"[{scene.name} seed {seed}] reference {p['status']} "
                     f"{fmt(p['cpu_s'], '.1f')} s CPU {p.get('note', '')}")
            rows.append({"scenario": scene.name, "seed": seed, "tetherplan": t, "reference": p})
            if args.json:
                args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return write_tables(rows, args.report)


def write_tables(rows: list, report) -> int:
    text = "\n".join(table(rows) + [""] + summary(rows)) + "\n"
    sys.stdout.write(text)
    if report:
        report.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
