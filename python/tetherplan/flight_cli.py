"""``tetherplan fly``: plan (unless given a path), build trajectories, fly, write figures."""

from __future__ import annotations

import functools
import pathlib
import sys

import numpy as np

from . import pieces, plots
from ._files import OutputDirectory, save_figure_atomically
from ._overrides import add_set_option, overrides_of
from ._parallel import run_split
from ._planning_args import add_planning_arguments
from .flight import ROPE_MODELS, plan_and_fly, simulate
from .geometry import rope_points
from .scene import Path, Scene, load_path_json

EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED = 0, 1, 2

#: --rope choices (tetherplan.flight.ROPE_MODELS) and --plant's, by the plant model they fly.
ROPES = ROPE_MODELS
PLANTS = {"default": "scenario", "nominal": "nominal"}


class ProgressBar:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, label: str, stream=sys.stderr, width: int = 30):
        self.label, self.stream, self.width = label, stream, width
        self.last = -1

    def __call__(self, fraction: float) -> None:
        if not self.stream.isatty():
            return
        percent = int(100 * min(max(fraction, 0.0), 1.0))
        if percent == self.last:
            return
        self.last = percent
        filled = self.width * percent // 100
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {percent:3d}%")
        if percent == 100:
            self.stream.write("\n")
        self.stream.flush()


def _parse_wind(text):
    if text is None:
        return None
    if text == "default":
        return "default"
    parts = text.split(",")
    if len(parts) != 3:
        raise ValueError(f"--wind must be 'default' or 'wx,wy,wz' in m/s², got {text!r}")
    return [float(p) for p in parts]


#: Points per drawn time series at most (plots.sample_indices): more than the pixels across.
SERIES_POINTS = 2000


def _columns(flight, limit: int = SERIES_POINTS) -> dict:
    """The flight log's columns by name, at most ``limit`` samples each, evenly spread."""
    log = flight.log  # a copy out of the library at each access
    pick = plots.sample_indices(len(log), limit)
    return {name: log[pick, i] for i, name in enumerate(flight.columns)}


def _positions(col: dict) -> tuple:
    """UAV1's and UAV2's flown, then planned positions (n x 3, m) from the log's columns."""
    return tuple(np.stack([col[f"{p}x{i}"], col[f"{p}y{i}"], col[f"{p}z{i}"]], axis=1)
                 for p, i in (("", 1), ("", 2), ("r", 1), ("r", 2)))


def _formation_figure(scene, flight, out: pathlib.Path) -> None:
    """formation.png: yaw, theta and d, desired vs measured."""
    col = _columns(flight)
    t = col["t"]
    figure = plots.new_figure((9, 7.5))
    axes = figure.subplots(3, 1, sharex=True)
    yaw_ref = np.unwrap(col["yaw_ref"])
    yaw = yaw_ref + np.angle(np.exp(1j * (col["yaw"] - yaw_ref)))
    for ax, measured, desired, label in (
            (axes[0], np.degrees(yaw), np.degrees(yaw_ref), "yaw [deg]"),
            (axes[1], np.degrees(col["theta"]), np.degrees(col["theta_ref"]), "theta [deg]"),
            (axes[2], col["d"], col["d_ref"], "d [m]")):
        ax.plot(t, desired, "--", color="tab:blue", label="desired")
        ax.plot(t, measured, color="tab:orange", lw=1.0, label="measured")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"{scene.name}: formation, desired vs measured")
    axes[2].set_xlabel("t [s]")
    # Fixed margins instead of tight_layout, which draws the figure once more to measure it.
    figure.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.95, hspace=0.1)
    save_figure_atomically(figure, out)


def _flight3d_figure(scene, flight, out: pathlib.Path) -> None:
    """flight3d.png: the obstacles, the planned and flown UAV paths and ten rope snapshots."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    col = _columns(flight)
    figure = plots.new_figure((9, 7))
    ax = figure.add_subplot(projection="3d")
    for vertices, triangles in scene.obstacle_meshes():
        ax.add_collection3d(Poly3DCollection(vertices[triangles], facecolor="0.6",
                                             edgecolor="0.45", linewidths=0.1, alpha=0.12))
    p1, p2, r1, r2 = _positions(col)
    ax.plot(*r1.T, "--", color="tab:blue", lw=0.8, label="UAV1 planned")
    ax.plot(*r2.T, "--", color="tab:orange", lw=0.8, label="UAV2 planned")
    ax.plot(*p1.T, color="tab:blue", lw=1.4, label="UAV1 flown")
    ax.plot(*p2.T, color="tab:orange", lw=1.4, label="UAV2 flown")
    for i in np.linspace(0, len(p1) - 1, 10).round().astype(int):
        if np.linalg.norm(p1[i] - p2[i]) < scene.rope_length:
            rope = rope_points(p1[i], p2[i], scene.rope_length, n=40)
            ax.plot(*rope.T, color="tab:purple", lw=0.9)
    lo, hi = np.array(scene.info.bounds_min[:]), np.array(scene.info.bounds_max[:])
    ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_zlim(lo[2], hi[2])
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]"), ax.set_zlabel("z [m]")
    ax.set_title(f"{scene.name}: flown paths and rope snapshots")
    ax.legend(loc="upper left", fontsize=8)
    figure.subplots_adjust(left=0.02, right=0.98, bottom=0.04, top=0.95)
    save_figure_atomically(figure, out)


def _tracking_error_figure(scene, flight, out: pathlib.Path) -> None:
    """tracking_error.png: each UAV's distance from its planned position over time."""
    col = _columns(flight)
    figure = plots.new_figure((9, 4))
    ax = figure.subplots()
    p1, p2, r1, r2 = _positions(col)
    ax.plot(col["t"], 100 * np.linalg.norm(p1 - r1, axis=1), label="UAV1")
    ax.plot(col["t"], 100 * np.linalg.norm(p2 - r2, axis=1), label="UAV2")
    ax.set_xlabel("t [s]"), ax.set_ylabel("position error [cm]")
    ax.set_title(f"{scene.name}: tracking error")
    ax.grid(alpha=0.3), ax.legend(fontsize=8)
    figure.subplots_adjust(left=0.09, right=0.97, bottom=0.13, top=0.91)
    save_figure_atomically(figure, out)


def _mpc_solve_time_figure(_scene, flight, out: pathlib.Path) -> None:
    """mpc_solve_time.png: the histogram of both MPCs' logged solve times (every sample: a
    histogram costs nothing per sample)."""
    col = _columns(flight, limit=sys.maxsize)
    figure = plots.new_figure((7, 4))
    ax = figure.subplots()
    times = np.concatenate([col["mpc_ms1"], col["mpc_ms2"]])
    times = times[np.isfinite(times) & (times > 0)]
    ax.hist(times, bins=60, color="tab:green")
    ax.set_xlabel("MPC solve time [ms]"), ax.set_ylabel("samples")
    ax.set_title("MPC solve time (logged at 100 Hz, both UAVs)")
    figure.subplots_adjust(left=0.11, right=0.97, bottom=0.13, top=0.91)
    save_figure_atomically(figure, out)


def _rope_dynamics_figure(scene, flight, out: pathlib.Path, points: int = 400) -> None:
    """rope_dynamics.png: the rope's deviation from the static catenary, its clearance and
    distance outside the certified body, and the tensions at both mounts over time (at most
    ``points`` samples per curve, so that it stays cheap for long flights)."""
    t, rope = flight.log[:, 0], flight.rope_log  # copies out of the library at each access
    pick = plots.sample_indices(len(t), points)
    t = t[pick]
    col = {name: rope[pick, i] for i, name in enumerate(flight.rope_columns)}
    figure = plots.new_figure((9, 7.5))
    axes = figure.subplots(3, 1, sharex=True)
    axes[0].plot(t, 100 * col["rope_deviation_m"], color="tab:purple",
                 label="deviation from the static catenary")
    axes[0].plot(t, 100 * col["rope_outside_body_m"], color="tab:red",
                 label="outside the certified body")
    axes[0].set_ylabel("[cm]")
    axes[1].plot(t, 100 * col["rope_clearance_m"], color="tab:green")
    axes[1].axhline(0, color="k", lw=0.6)
    axes[1].set_ylabel("rope clearance [cm]")
    axes[2].plot(t, col["tension1_n"], label="UAV1")
    axes[2].plot(t, col["tension2_n"], label="UAV2")
    axes[2].set_ylabel("rope force [N]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[2].legend(loc="best", fontsize=8)
    summary = flight.rope_summary
    axes[0].set_title(f"{scene.name}: {summary['rope']} rope ({summary['nodes']} nodes), "
                      f"{summary['plant']} plant")
    figure.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.95, hspace=0.1)
    save_figure_atomically(figure, out)


#: The figures of a flight: file name -> function(scene, flight, out path).
FIGURES = {
    "formation.png": _formation_figure,
    "flight3d.png": _flight3d_figure,
    "tracking_error.png": _tracking_error_figure,
    "mpc_solve_time.png": _mpc_solve_time_figure,
    "rope_dynamics.png": _rope_dynamics_figure,
}
#: Drawn by a forked child while this process draws the others (_parallel.run_split): about
#: half of the drawing time each.
CHILD_FIGURES = ("formation.png", "rope_dynamics.png")


def flight_figures(scene, flight, out_dir: pathlib.Path, figures: bool = True,
                   html: bool = False) -> list:
    """Writes :data:`FIGURES` (``figures``) and flight.html (``html``) into ``out_dir``, in two
    processes when two CPUs are usable: the page in the child when there is one, as it costs
    about what the five figures do; else some of the figures. Returns their paths."""
    jobs = {name: functools.partial(draw, scene, flight, out_dir / name)
            for name, draw in FIGURES.items()} if figures else {}
    if html:
        jobs["flight.html"] = functools.partial(_write_flight_html, scene, out_dir)
    child = ("flight.html",) if html and figures else CHILD_FIGURES
    if figures:
        plots.finish_preload()  # no thread may run across the fork
    run_split([job for name, job in jobs.items() if name in child],
              [job for name, job in jobs.items() if name not in child])
    return [out_dir / name for name in jobs]


def _write_flight_html(scene, out_dir: pathlib.Path) -> None:
    from .html_view import write_flight_html  # plotly: only when writing it

    write_flight_html(scene, out_dir, out_dir / "flight.html")


def cmd_fly(args, interrupts) -> int:
    """Writes every output into a temporary directory beside --out and renames it into place
    once complete (_files.OutputDirectory): an interrupted or failed run leaves the old outputs
    as they were."""
    wind = _parse_wind(args.wind)
    scene = Scene.load(args.scenario, overrides_of(args), checker=args.checker)
    with OutputDirectory(args.out) as outputs:
        return _fly_into(args, interrupts, scene, wind, outputs)


def _fly_into(args, interrupts, scene, wind, outputs: OutputDirectory) -> int:
    out_dir, staging = pathlib.Path(args.out), outputs.path
    options = {"seed": args.seed or 1, "rope": args.rope, "plant": PLANTS[args.plant]}
    if args.tracking_margin is not None:
        options["tracking_margin"] = args.tracking_margin
    if args.max_repair_rounds is not None:
        options["certify_max_rounds"] = args.max_repair_rounds
    if isinstance(wind, list):
        options["wind"] = wind
    disturbance = wind == "default"
    # A progress callback takes the GIL from C; none when there is no terminal to draw on.
    progress = ProgressBar("flying") if sys.stderr.isatty() else None
    if not args.no_figures:
        plots.preload()  # overlaps the flight below
    if args.path:
        if args.planner or args.seed is not None:
            print("tetherplan: --planner/--seed are ignored with --path", file=sys.stderr)
        path = _path_from_json(scene, args.path)
        flight = interrupts.run(simulate, scene, path, disturbance=disturbance,
                                progress=progress, **options)
    else:
        # One call: plan with the body grown by the tracking margin, then fly.
        path, flight = interrupts.run(plan_and_fly, scene,
                                      {"planner": args.planner, "seed": args.seed,
                                       "threads": args.threads},
                                      disturbance=disturbance, progress=progress, **options)
        if flight is None:
            print(f"tetherplan: planning did not solve the scenario: {path.status}"
                  + (f" ({path.failed_rule})" if path.status.startswith("invalid") else ""),
                  file=sys.stderr)
            return EXIT_FAILED
    path.save(staging / "path.json")
    if not flight.valid:
        with interrupts.deferred():
            outputs.commit()
        print(f"tetherplan: no valid trajectory: {flight.problem}", file=sys.stderr)
        return EXIT_FAILED
    flight.save_csv(staging / "sim.csv", staging / "trajectory.csv")
    # The exact pieces, for 'tetherplan export' (trajectory.csv holds only samples).
    pieces.save_csv(staging / pieces.PIECES_CSV, [flight.trajectory(uav).pieces for uav in (1, 2)])
    flight.save_rope_csv(staging / "rope.csv")
    flight_figures(scene, flight, staging, figures=not args.no_figures, html=not args.no_html)
    with interrupts.deferred():
        outputs.commit()
    s, r, c = flight.summary, flight.rope_summary, flight.certification
    verdict = "certified" if c["certified"] else f"NOT certified ({c['problem']})"
    print(f"{scene.name}: flight {s['flight_time']:.1f} s, tracking error max "
          f"{100 * s['position_error_max_overall']:.1f} cm / RMS "
          f"{100 * s['position_error_rms_overall']:.1f} cm, formation error max yaw "
          f"{np.degrees(s['yaw_error_max']):.1f} deg, d {100 * s['distance_error_max']:.1f} cm, "
          f"theta {np.degrees(s['theta_error_max']):.1f} deg, collisions {s['collisions']}, "
          f"taut {s['taut_samples']}, {r['rope']} rope: deviation max "
          f"{100 * r['deviation_max']:.1f} cm, clearance min {100 * r['clearance_min']:.1f} cm, "
          f"outside body max {100 * r['outside_body_max']:.1f} cm, {verdict}, speed factor "
          f"{c['speed_factor']:.3g} after {c['rounds']} repair rounds, MPC median "
          f"{s['mpc_ms_median']:.2f} ms / p99 {s['mpc_ms_p99']:.2f} ms, "
          f"{s['real_time_factor']:.0f}x real time -> {out_dir}/")
    # A static rope is inside its body by construction: only the dynamic rope's verdict counts.
    uncertified = r["rope"] == "dynamic" and not c["certified"]
    failed = s["collisions"] != 0 or s["taut_samples"] != 0 or uncertified
    return EXIT_FAILED if failed else EXIT_OK


def _path_from_json(scene, json_path):
    """The path of a path JSON, re-checked in ``scene`` before it is flown."""
    data = load_path_json(json_path)
    formation = data.get("formation")
    if data.get("status") != "solved" or formation is None or len(formation) < 2:
        raise ValueError(f"{json_path}: not a solved path (status {data.get('status')!r})")
    return Path.from_formation(scene, formation)


def add_parser(sub) -> None:
    fly = sub.add_parser(
        "fly", help="plan, build trajectories, fly in closed loop, write CSVs and figures",
        description="Plans the scenario (unless --path is given), builds synchronized "
                    "7th-degree trajectories, simulates both UAVs with one MPC each and writes "
                    "DIR/path.json, trajectory.csv, trajectory_pieces.csv (the polynomial "
                    "coefficients, for 'tetherplan export'), sim.csv, rope.csv, figures and "
                    "flight.html (an interactive animation). A flight whose dynamic rope leaves "
                    "the certified body or touches an obstacle is "
                    "flown again, slower, up to --max-repair-rounds "
                    "times; the summary line says whether it is certified (or why not), the "
                    "speed factor and the rounds. Exit status: 0 flown without collision (and "
                    "certified, for the dynamic rope), 2 not solved / collided / not certified, "
                    "1 bad input.")
    fly.add_argument("scenario", help="scenario YAML file")
    add_set_option(fly)
    fly.add_argument("--out", required=True, help="output directory")
    fly.add_argument("--path", help="fly this path JSON instead of planning")
    fly.add_argument("--planner", help="planner name (see 'tetherplan plan --help')")
    fly.add_argument("--seed", type=int, help="planner and disturbance seed")
    add_planning_arguments(fly)
    fly.add_argument("--wind", help="'default' (0.3 m/s² wind, gusts, 5 mm noise) or 'wx,wy,wz'"
                                    " constant wind in m/s²")
    fly.add_argument("--rope", choices=ROPES, default="dynamic",
                     help="the flown rope: 'dynamic' (default; lumped-mass, pulls on the UAVs) "
                          "or 'static' (the massless catenary the planner assumes)")
    fly.add_argument("--plant", choices=sorted(PLANTS), default="default",
                     help="the flown UAV: 'default' (the scenario's plant: section, its "
                          "defaults when absent) or 'nominal' (the MPC's own model); "
                          "--rope static --plant nominal flies as before the dynamic rope")
    fly.add_argument("--tracking-margin", type=float,
                     help="plan and check trajectories with the body grown by this (m; "
                          "default: the library's, tp_fly_options_init)")
    fly.add_argument("--max-repair-rounds", type=int, metavar="N",
                     help="slower flights tried after the first to certify the dynamic rope "
                          "(0 to 50; default: the library's, tp_fly_options_init)")
    fly.add_argument("--no-figures", action="store_true",
                     help="write no PNGs (and import no matplotlib); flight.html unless --no-html")
    fly.add_argument("--no-html", action="store_true",
                     help="do not write DIR/flight.html (the interactive animation)")
    fly.set_defaults(run=cmd_fly)
