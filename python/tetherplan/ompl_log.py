"""Sweep rows as the log files of ``ompl::tools::Benchmark`` (``tetherplan bench --ompl-log``).

One file per experiment, i.e. per scenario and set of overrides, in the text format that
``Benchmark::saveResultsToStream`` writes and OMPL's ``ompl_benchmark_statistics.py`` reads
into the SQLite database that Planner Arena plots: a header (library and version, experiment
name, host, date, setup, seed, limits, run count, total time, the ``status`` enum), then per
planner its settings, the run properties (name and SQL type) and one line per run, values each
followed by ``"; "``. The experiment's seed is the first seed; each run carries its own as the
``seed`` property. A run that was not solved has no path: its path properties are ``nan``
(NULL in the database).
"""

from __future__ import annotations

import datetime
import math
import os
import pathlib
import platform
import re
import socket

#: Run properties: (name in the log, SQL type, the row's value).
_PROPERTIES = (
    ("time", "REAL", lambda row: row["planning_time_s"]),
    ("simplification time", "REAL", lambda row: row["simplification_time_s"]),
    ("solved", "BOOLEAN", lambda row: row["status"] == "solved"),
    ("approximate solution", "BOOLEAN", lambda row: row["status"] == "approximate"),
    ("status", "ENUM", lambda row: row["status"]),
    ("seed", "INTEGER", lambda row: row["seed"]),
    ("validity checks", "INTEGER", lambda row: row["validity_checks"]),
    ("raw waypoints", "INTEGER", lambda row: row["raw_waypoints"]),
    ("waypoints", "INTEGER", lambda row: row["waypoints"]),
    ("simplification reverted", "BOOLEAN", lambda row: row["simplification_reverted"]),
    ("uav1 path length", "REAL", lambda row: _if_solved(row, "uav1_length_m")),
    ("uav2 path length", "REAL", lambda row: _if_solved(row, "uav2_length_m")),
)


def _if_solved(row, field):
    return row[field] if row["status"] in ("solved", "approximate") else math.nan


def _value(value, statuses) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, str):
        return str(statuses.index(value))
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "nan"
    return repr(value) if isinstance(value, float) else str(value)


def _overrides_text(row) -> str:
    return ",".join(f"{key}={value}" for key, value in row["overrides"].items())


def experiment_name(row) -> str:
    """The scenario's name, with its overrides in brackets, without spaces: the script reads
    the name as the last word of its line."""
    overrides = _overrides_text(row)
    return "".join((row["scenario_name"] + (f"[{overrides}]" if overrides else "")).split())


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.=,-]+", "_", name).strip("_") + ".log"


def write_logs(rows: list, directory) -> list:
    """Writes the OMPL benchmark log of each experiment in ``rows`` into ``directory``
    (created if missing); returns the files written."""
    from .scene import PLAN_STATUSES

    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    experiments = {}
    for row in rows:
        experiments.setdefault(experiment_name(row), []).append(row)
    written = []
    for name, runs in experiments.items():
        path = directory / _file_name(name)
        temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
        temporary.write_text(_log_text(name, runs, PLAN_STATUSES), encoding="utf-8")
        os.replace(temporary, path)
        written.append(path)
    return written


def _log_text(name: str, runs: list, statuses) -> str:
    planners = {}
    for row in runs:
        planners.setdefault(row["planner"], []).append(row)
    first = runs[0]
    lines = [f"tetherplan version {first['tetherplan_version']}",
             f"Experiment {name}",
             "2 experiment properties",
             f"scenario file TEXT = {first['scenario']}",
             f"overrides TEXT = {_overrides_text(first) or '-'}",
             f"Running on {socket.gethostname()}",
             f"Starting at {datetime.datetime.now().strftime('%Y-%m-%d %H:%M:%S')}",
             "<<<|", f"tetherplan sweep of {first['scenario']}", "|>>>",
             "<<<|", f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs",
             "|>>>",
             f"{min(row['seed'] for row in runs)} is the random seed",
             f"{max(row['time_limit_s'] for row in runs)} seconds per run",
             "0 MB per run",
             f"{max(len(group) for group in planners.values())} runs per planner",
             f"{sum(row['wall_time_s'] for row in runs)} seconds spent to collect the data",
             "1 enum type",
             "|".join(("status",) + tuple(statuses)),
             f"{len(planners)} planners"]
    for planner, group in planners.items():
        lines += [f"tetherplan_{planner}",
                  "2 common properties",
                  f"time_limit REAL = {group[0]['time_limit_s']}",
                  f"simplify BOOLEAN = {int(group[0]['simplify'])}",
                  f"{len(_PROPERTIES)} properties for each run"]
        lines += [f"{prop} {kind}" for prop, kind, _ in _PROPERTIES]
        lines.append(f"{len(group)} runs")
        for row in sorted(group, key=lambda r: r["seed"]):
            lines.append("".join(_value(get(row), statuses) + "; " for _, _, get in _PROPERTIES))
        lines.append(".")
    return "\n".join(lines) + "\n"
