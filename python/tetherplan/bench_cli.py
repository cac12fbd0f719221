"""``tetherplan bench``: a sweep of scenarios x overrides x planners x seeds (see sweep.py).

Rows go to a JSON-lines file as the runs complete; a rerun with the same file does only the
runs it lacks. At the end a Markdown summary (success rate, median and 90th percentile of the
time to solution, median checks per scenario, override set and planner) is printed, and
optionally written with a figure (``--report DIR``) and as OMPL benchmark logs
(``--ompl-log DIR``). tqdm, matplotlib and Dask are imported only when used.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import sys
import time

from ._overrides import parse_assignment, split_values

EPILOG = """\
example: tetherplan bench scenarios/tunnel/scenario.yaml scenarios/yaw_slot/scenario.yaml \\
  --planners rrt,rrtconnect --seeds 1-10 --set rope_length=1.15,1.3,1.5 \\
  --set 'distance=[0.3, 1.1]' --time-limit 5 --jobs 2 --out results.jsonl --report report/

Each --set KEY=V1,V2,... is an axis (commas inside [] or {} belong to a value); the sweep is
the product of the axes. Dependent values are not adjusted: a rope_length at or below the
file's distance maximum needs a --set distance=... too. Exit status: 0 done, 1 bad input."""


def add_parser(sub) -> None:
    bench = sub.add_parser(
        "bench", help="sweep scenarios x overrides x planners x seeds",
        description="Plan every combination of the axes, one row per run in a JSON-lines file "
                    "written as it goes (rerunning with the same --out skips recorded runs), "
                    "then summarise.", epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    bench.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario YAML files")
    bench.add_argument("--planners", default="rrt",
                       help="comma-separated planners (default rrt): rrt, rrtconnect, rrtstar, "
                            "informed_rrtstar, bitstar, prm, lazyprm, kpiece")
    bench.add_argument("--seeds", default="1-10", help="seeds, e.g. 1-100 or 1,5,9 (default "
                                                       "1-10)")
    bench.add_argument("--set", dest="axes", action="append", default=[],
                       metavar="KEY=V1,V2,...", help="an override axis (repeatable)")
    bench.add_argument("--time-limit", type=float, help="planning time limit per run, s "
                                                        "(default: each scenario's)")
    bench.add_argument("--planner-time-limit", action="append", default=[],
                       metavar="PLANNER=S", help="the time limit of one planner, e.g. "
                                                 "rrtstar=2 (repeatable)")
    bench.add_argument("--max-checks", type=int,
                       help="a budget of collision checks per run (timeout once spent): "
                            "unlike a time limit it ends a run at the same point whatever "
                            "the load")
    bench.add_argument("--fly", action="store_true",
                       help="also fly each path (tp_fly_plan: planned in the scene grown by "
                            "the tracking margin); the row gets the flight summary")
    bench.add_argument("--out", required=True, help="results file (JSON lines), appended to")
    executors = bench.add_mutually_exclusive_group()
    executors.add_argument("--jobs", type=int, default=1,
                           help="local worker processes (default 1: in this process)")
    executors.add_argument("--dask", metavar="ADDRESS",
                           help="run on the Dask cluster at ADDRESS (tcp://host:8786), or on a "
                                "new LocalCluster for 'local' (--dask-workers processes)")
    bench.add_argument("--dask-workers", type=int,
                       help="workers of --dask local (default: one per CPU)")
    bench.add_argument("--report", metavar="DIR",
                       help="write summary.md, sweep.png and sweep.html (success rate and time "
                            "distributions per planner and override set) here")
    bench.add_argument("--ompl-log", metavar="DIR",
                       help="also write OMPL benchmark logs here, one per scenario and "
                            "override set (for ompl_benchmark_statistics.py, Planner Arena)")
    bench.add_argument("--no-progress", action="store_true", help="no progress bar")
    bench.set_defaults(run=cmd_bench)


def runs_of(args) -> list:
    """The runs of the parsed command line; ValueError for a malformed axis."""
    from . import sweep  # only when benchmarking: keeps the CLI's start-up short

    axes = []
    for text in args.axes:
        key, values = parse_assignment(text)
        axes.append((key, split_values(values)))
    planners = [name.strip() for name in args.planners.split(",") if name.strip()]
    if not planners:
        raise ValueError("--planners: no planner given")
    if args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    limits = {}
    for text in args.planner_time_limit:
        name, equals, value = text.partition("=")
        if not equals or name not in planners:
            raise ValueError(f"--planner-time-limit {text}: expected PLANNER=S for a planner "
                             "of --planners")
        limits[name] = float(value)
    return sweep.product(args.scenarios, axes, planners, sweep.parse_seeds(args.seeds),
                         args.time_limit, args.max_checks, args.fly, limits)


def _progress_bar(disabled: bool):
    if disabled or not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(unit="run", file=sys.stderr, dynamic_ncols=True)

    def update(done, total):
        bar.total = total
        bar.n = done
        bar.refresh()

    return update, bar.close


def cmd_bench(args, interrupts) -> int:
    from . import sweep

    runs = runs_of(args)
    # Every scene once here, before any run: a bad override fails now, naming its key.
    for scenario, overrides in dict.fromkeys((run.scenario, run.overrides) for run in runs):
        sweep.scene_for(scenario, overrides)
    started = time.perf_counter()
    client = None
    if args.dask:
        client = sweep.dask_client(args.dask, args.dask_workers)
        executor = lambda todo: sweep.on_dask(todo, client)  # noqa: E731
    elif args.jobs > 1:
        executor = lambda todo: sweep.local_processes(todo, args.jobs)  # noqa: E731
    else:
        executor = lambda todo: sweep.serial(todo, interrupts.run)  # noqa: E731
    recorded = 0
    if os.path.exists(args.out):
        with sweep.ResultsFile(args.out) as results:
            recorded = len(results.done & {run.key for run in runs})
    print(f"bench: {len(runs)} runs -> {args.out} ({recorded} rows recorded already)",
          file=sys.stderr)
    update, close = _progress_bar(args.no_progress)
    try:
        rows = sweep.run_sweep(runs, args.out, executor, update)
    finally:
        close()
        if client is not None:
            cluster = getattr(client, "owned_cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    elapsed = time.perf_counter() - started
    table = markdown_summary(rows)
    print(table, end="")
    print(f"bench: {len(rows)} rows in {elapsed:.1f} s", file=sys.stderr)
    if args.report:
        report = pathlib.Path(args.report)
        report.mkdir(parents=True, exist_ok=True)
        (report / "summary.md").write_text(table, encoding="utf-8")
        write_figure(rows, report / "sweep.png")
        write_html_figure(rows, report / "sweep.html")
        print(f"wrote {report / 'summary.md'}, {report / 'sweep.png'} and "
              f"{report / 'sweep.html'}", file=sys.stderr)
    if args.ompl_log:
        from .ompl_log import write_logs

        files = write_logs(rows, args.ompl_log)
        print(f"wrote {len(files)} OMPL benchmark logs to {args.ompl_log}", file=sys.stderr)
    return 0


# ---- the summary ---------------------------------------------------------------------------

def _overrides_label(row) -> str:
    return ", ".join(f"{key}={value}" for key, value in row["overrides"].items()) or "-"


def groups_of(rows) -> dict:
    """Rows grouped by (scenario name, overrides label, planner), in first-seen order."""
    groups = {}
    for row in rows:
        groups.setdefault((row["scenario_name"], _overrides_label(row), row["planner"]),
                          []).append(row)
    return groups


def _time(row) -> float:
    """Time to solution (planning + simplification), +inf for an unsolved run."""
    if row["status"] != "solved":
        return math.inf
    return row["planning_time_s"] + row["simplification_time_s"]


def percentile(rows, q: float) -> float:
    """The nearest-rank q-th percentile of the times to solution, unsolved runs counting as
    slower than any solved one (+inf when one decides it)."""
    times = sorted(_time(row) for row in rows)
    return times[max(0, math.ceil(q / 100 * len(times)) - 1)]


def _format_time(seconds: float, limit: float) -> str:
    if not math.isfinite(seconds):
        return f"> {limit:g} s"
    return f"{seconds * 1e3:.0f} ms" if seconds < 1 else f"{seconds:.2f} s"


def markdown_summary(rows) -> str:
    lines = ["| scenario | overrides | planner | limit | success | median | p90 | "
             "median checks |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (scenario, overrides, planner), group in groups_of(rows).items():
        limit = max(row["time_limit_s"] for row in group)
        solved = sum(row["status"] == "solved" for row in group)
        checks = sorted(row["validity_checks"] for row in group)[len(group) // 2]
        lines.append(f"| {scenario} | {overrides} | {planner} | {limit:g} s | "
                     f"{solved}/{len(group)} ({100 * solved / len(group):.0f} %) | "
                     f"{_format_time(percentile(group, 50), limit)} | "
                     f"{_format_time(percentile(group, 90), limit)} | {checks} |")
    return "\n".join(lines) + "\n"


def write_figure(rows, out) -> None:
    """Success rate (bars) and time to solution of the solved runs (box plots) per planner,
    for each scenario and override set."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ._files import save_figure_atomically

    groups = groups_of(rows)
    cases = list(dict.fromkeys((scenario, overrides) for scenario, overrides, _ in groups))
    planners = list(dict.fromkeys(planner for _, _, planner in groups))
    width = 0.8 / len(planners)
    figure, (rate_axes, time_axes) = plt.subplots(
        2, 1, figsize=(max(6.0, 1.2 * len(cases) * len(planners) + 2), 6.5), sharex=True)
    for p, planner in enumerate(planners):
        positions, rates, times = [], [], []
        for c, (scenario, overrides) in enumerate(cases):
            group = groups.get((scenario, overrides, planner))
            if not group:
                continue
            positions.append(c + (p - (len(planners) - 1) / 2) * width)
            rates.append(100 * sum(row["status"] == "solved" for row in group) / len(group))
            times.append([_time(row) for row in group if row["status"] == "solved"] or [math.nan])
        colour = f"C{p}"
        rate_axes.bar(positions, rates, width * 0.9, color=colour, label=planner)
        boxes = time_axes.boxplot(times, positions=positions, widths=width * 0.8,
                                  patch_artist=True, manage_ticks=False,
                                  medianprops={"color": "black"})
        for box in boxes["boxes"]:
            box.set_facecolor(colour)
            box.set_alpha(0.6)
    rate_axes.set_ylabel("success rate (%)")
    rate_axes.set_ylim(0, 105)
    rate_axes.legend(loc="lower right", fontsize="small")
    time_axes.set_yscale("log")
    time_axes.set_ylabel("time to solution (s)\nplanning + simplification")
    time_axes.set_xticks(range(len(cases)))
    time_axes.set_xticklabels([f"{scenario}\n{overrides}" for scenario, overrides in cases],
                              fontsize="small")
    figure.suptitle(f"tetherplan bench: {len(rows)} runs")
    figure.tight_layout()
    save_figure_atomically(figure, out)
    plt.close(figure)


def write_html_figure(rows, out) -> None:
    """:func:`html_figure` as one self-contained interactive page (html_view.write_html)."""
    from .html_view import write_html

    write_html(html_figure(rows), out)


def html_figure(rows):
    """:func:`write_figure`'s content as an interactive plotly figure (the viewer's library):
    per planner, success-rate bars and the solved runs' times to solution as box plots whose
    points show each run's seed on hover."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    groups = groups_of(rows)
    figure = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.06,
                           subplot_titles=("success rate (%)",
                                           "time to solution (s): planning + simplification"))
    planners = list(dict.fromkeys(planner for _, _, planner in groups))
    for p, planner in enumerate(planners):
        colour = f"hsl({(p * 137) % 360}, 60%, 45%)"
        labels, rates, box_x, box_y, seeds = [], [], [], [], []
        for (scenario, overrides, name), group in groups.items():
            if name != planner:
                continue
            label = f"{scenario}<br>{overrides}"
            labels.append(label)
            rates.append(100 * sum(row["status"] == "solved" for row in group) / len(group))
            for row in group:
                if row["status"] == "solved":
                    box_x.append(label)
                    box_y.append(_time(row))
                    seeds.append(row["seed"])
        figure.add_trace(go.Bar(x=labels, y=rates, name=planner, marker_color=colour,
                                legendgroup=planner), row=1, col=1)
        figure.add_trace(go.Box(x=box_x, y=box_y, name=planner, marker_color=colour,
                                legendgroup=planner, showlegend=False, boxpoints="all",
                                jitter=0.4, pointpos=0, customdata=seeds,
                                hovertemplate="seed %{customdata}: %{y:.3f} s"), row=2, col=1)
    figure.update_layout(title=f"tetherplan bench: {len(rows)} runs", boxmode="group",
                         barmode="group", height=720, paper_bgcolor="white")
    figure.update_yaxes(range=[0, 105], row=1, col=1)
    figure.update_yaxes(type="log", row=2, col=1)
    return figure
