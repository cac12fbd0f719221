"""The ``scripts/tetherplan`` command line: plan, view (and fly)."""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from . import flight_cli
from ._files import remove_stale_temporaries, save_figure_atomically
from ._interrupts import Interrupted, Interrupts
from .lowlevel import TetherplanError
from .scene import Scene, load_path_json

EXIT_SOLVED, EXIT_BAD_INPUT, EXIT_NOT_SOLVED = 0, 1, 2


def _fail(message: str) -> int:
    print(f"tetherplan: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_plan(args, interrupts: Interrupts) -> int:
    scene = Scene.load(args.scenario)
    path = interrupts.run(scene.plan, planner=args.planner, time_limit=args.time_limit,
                          seed=args.seed, simplify=False if args.no_simplify else None)
    stats = path.stats
    summary = f"{scene.name}: {path.status}"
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
    from . import plots  # matplotlib: only when drawing

    scene = Scene.load(args.scenario)
    path_data = load_path_json(args.path) if args.path else None
    if path_data is not None and path_data.get("formation") is not None:
        if np.asarray(path_data["formation"]).ndim != 2:
            return _fail(f"{args.path}: 'formation' must be a list of [x, y, z, yaw, d, theta]")
    figure = plots.scene_figure(scene, path_data)
    save_figure_atomically(figure, args.png)
    print(f"wrote {args.png}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tetherplan",
        description="Plan and fly two quadrotors carrying a slung rope through confined spaces.")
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
    plan.set_defaults(run=cmd_plan)

    view = sub.add_parser("view", help="draw a scenario and optionally a path",
                          description="Draw the obstacles, the formation path, the rope and V "
                                      "body at the waypoints and the two UAV paths.")
    view.add_argument("scenario", help="scenario YAML file")
    view.add_argument("path", nargs="?", help="path JSON from 'tetherplan plan'")
    view.add_argument("--png", required=True, help="output PNG")
    view.set_defaults(run=cmd_view)

    flight_cli.add_parser(sub)
    return parser


def _run(argv, interrupts: Interrupts) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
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
