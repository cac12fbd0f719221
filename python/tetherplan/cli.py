"""The ``scripts/tetherplan`` command line: plan, view, check (and fly)."""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from . import bench_cli, export_cli, flight_cli
from ._cli_version import add_version_option
from ._files import remove_stale_temporaries, save_figure_atomically
from ._interrupts import Interrupted, Interrupts
from ._overrides import add_set_option, overrides_of
from ._planning_args import add_planning_arguments
from .lowlevel import TetherplanError
from .scene import Scene, load_path_json

EXIT_SOLVED, EXIT_BAD_INPUT, EXIT_NOT_SOLVED = 0, 1, 2


def _fail(message: str) -> int:
    print(f"tetherplan: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_plan(args, interrupts: Interrupts) -> int:
    scene = Scene.load(args.scenario, overrides_of(args), checker=args.checker)
    path = interrupts.run(scene.plan, planner=args.planner, time_limit=args.time_limit,
                          seed=args.seed, simplify=False if args.no_simplify else None,
                          threads=args.threads)
    stats = path.stats
    summary = f"{scene.name}: {path.status} (seed {path.seed})"
    if path.status in ("invalid_start", "invalid_goal"):
        summary += f" ({path.failed_rule})"
    summary += (f", {len(path.formation)} waypoints, planning {stats.planning_time * 1e3:.1f} ms"
                f" + simplify {stats.simplification_time * 1e3:.1f} ms,"
                f" {stats.validity_checks} checks, UAV path lengths {stats.uav1_length:.2f} /"
                f" {stats.uav2_length:.2f} m")
    if args.out:
        out = pathlib.Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(out)
        path.save(out)  # atomic: the old file or the whole new one
        summary += f" -> {args.out}"
    print(summary)
    return EXIT_SOLVED if path.status == "solved" else EXIT_NOT_SOLVED


def cmd_view(args, _interrupts: Interrupts) -> int:
    from . import html_view  # plotly (imported by what writes HTML) and matplotlib: when drawing

    scene = Scene.load(args.scenario)
    source = pathlib.Path(args.path) if args.path else None
    path_file = source / "path.json" if source is not None and source.is_dir() else source
    if path_file is not None and (path_file.exists() or path_file == source):
        path_data = load_path_json(path_file)  # a missing path JSON is an error, not a dir's
    else:
        path_data = None
    if path_data is not None and path_data.get("formation") is not None:
        if np.asarray(path_data["formation"]).ndim != 2:
            return _fail(f"{path_file}: 'formation' must be a list of [x, y, z, yaw, d, theta]")
    note = html_view.scenario_note(scene, path_data)
    if note:
        print(f"tetherplan: warning: {path_file}: {note}", file=sys.stderr)
    if args.png:
        from . import plots

        save_figure_atomically(plots.scene_figure(scene, path_data), args.png)
        print(f"wrote {args.png}")
    if args.html:
        html_view.write_view_html(scene, source, args.html)
        print(f"wrote {args.html}")
    return 0


def _xyz(point) -> str:
    return "[" + ", ".join(f"{value:.3f}" for value in point) + "]"


def cmd_check(args, _interrupts: Interrupts) -> int:
    scene = Scene.load(args.scenario, overrides_of(args))
    reports = scene.obstacle_reports()
    print(f"{scene.name}: {len(reports)} obstacles, "
          f"{sum(report['triangles'] for report in reports)} triangles")
    for index, (file, report) in enumerate(zip(scene.obstacle_files(), reports, strict=True)):
        dropped = (f" ({report['triangles_dropped']} degenerate dropped)"
                   if report["triangles_dropped"] else "")
        print(f"obstacle {index}: {file}: {report['triangles']} triangles{dropped}, bounds "
              f"{_xyz(report['bounds_min'])} .. {_xyz(report['bounds_max'])} m")
    valid = True
    for name, state in (("start", scene.start), ("goal", scene.goal)):
        rule = scene.rule(state)
        valid = valid and rule == "valid"
        verdict = "valid" if rule == "valid" else f"invalid ({rule})"
        print(f"{name}: {verdict}; centre {_xyz(state[:3])} m, yaw {np.rad2deg(state[3]):.1f} deg,"
              f" d {state[4]:.3f} m, theta {np.rad2deg(state[5]):.1f} deg")
    return EXIT_SOLVED if valid else EXIT_NOT_SOLVED


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tetherplan",
        description="Plan and fly two quadrotors carrying a slung rope through confined spaces.")
    add_version_option(parser)
    sub = parser.add_subparsers(dest="command", required=True)

    plan = sub.add_parser("plan", help="plan a formation path for a scenario",
                          description="Plan a collision-free formation path. Exit status: 0 "
                                      "solved, 2 not solved, 1 bad input.")
    plan.add_argument("scenario", help="scenario YAML file")
    plan.add_argument("--out", help="write the path JSON here")
    plan.add_argument("--planner", help="rrt (default), rrtconnect, rrtstar, informed_rrtstar, "
                                        "bitstar, prm, lazyprm, kpiece")
    plan.add_argument("--time-limit", type=float, help="planning time limit, s")
    plan.add_argument("--seed", type=int, help="random seed")
    plan.add_argument("--no-simplify", action="store_true", help="skip path simplification")
    add_planning_arguments(plan)
    add_set_option(plan)
    plan.set_defaults(run=cmd_plan)

    view = sub.add_parser("view", help="draw a scenario and optionally a path or a flight",
                          description="Draw the obstacles, the formation path, the rope and V "
                                      "body at the waypoints and the two UAV paths, as a PNG "
                                      "and/or an interactive HTML file (one self-contained "
                                      "file, opens offline). Given a flight directory ('fly "
                                      "--out'), the HTML animates the flight. Warns when the "
                                      "path was planned for another scenario.")
    view.add_argument("scenario", help="scenario YAML file")
    view.add_argument("path", nargs="?", help="path JSON from 'tetherplan plan', or a flight "
                                              "directory from 'tetherplan fly'")
    view.add_argument("--png", help="output PNG (of a flight directory: its path.json)")
    view.add_argument("--html", help="output interactive HTML (plotly)")
    view.set_defaults(run=cmd_view)

    check = sub.add_parser("check", help="load a scenario and check its start and goal",
                           description="Load a scenario without planning: print each "
                                       "obstacle's mesh file, triangle count and world bounds, "
                                       "and whether the start and the goal are valid (else the "
                                       "rule broken). Exit status: 0 both valid, 2 either "
                                       "invalid, 1 bad input.")
    check.add_argument("scenario", help="scenario YAML file")
    add_set_option(check)
    check.set_defaults(run=cmd_check)

    flight_cli.add_parser(sub)
    export_cli.add_parser(sub)
    bench_cli.add_parser(sub)
    return parser


def _run(argv, interrupts: Interrupts) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "view" and not (args.png or args.html):
        parser.error("view: give --png, --html or both")
    try:
        return args.run(args, interrupts)
    except TetherplanError as error:
        return _fail(error.reason)
    except (OSError, ValueError, KeyError) as error:
        return _fail(str(error))


def main(argv=None) -> int:
    """The command line; SIGINT and SIGTERM end it with one line ``interrupted`` and status
    130 / 143 (see ``_interrupts``)."""
    interrupts = Interrupts()
    try:
        interrupts.install()  # a signal pending since start-up arrives here
        status = _run(argv, interrupts)
        interrupts.finish()  # inside the try: a signal just before it still counts
    except Interrupted as interrupted:
        interrupts.finish()
        print("interrupted", file=sys.stderr)
        return interrupted.exit_status
    return status


if __name__ == "__main__":
    sys.exit(main())
