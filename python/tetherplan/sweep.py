"""Sweeps of planning runs (``tetherplan bench``): scenarios x overrides x planners x seeds.

A :class:`Run` names every input of one plan; :func:`execute` performs it wherever it is sent
(this process, a local worker process, a Dask worker), loading each scene (scenario and
overrides) once per process and reusing it, and answers one row: the run's inputs and every
output. :class:`ResultsFile` keeps the rows as JSON lines, written as they arrive, so that a
sweep rerun with the same file skips the runs recorded already; :func:`run_sweep` ties them
together with an executor (:func:`serial`, :func:`local_processes`, :func:`dask_client`).
Planning is deterministic for a seed, so every executor gives the same rows but for the
timings and the worker fields (:data:`VOLATILE_FIELDS`).

Nothing here imports Dask, tqdm or matplotlib at module level.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import hashlib
import itertools
import json
import os
import pathlib
import socket
import time
from typing import Callable, Iterable, Iterator, Optional

#: Fields of a row that differ from one execution of the same run to the next.
VOLATILE_FIELDS = ("planning_time_s", "simplification_time_s", "wall_time_s", "host", "pid",
                   "flight_wall_time_s")


@dataclasses.dataclass(frozen=True)
class Run:
    """One plan of a sweep. ``overrides`` are (key, YAML text) pairs in the order given;
    ``time_limit`` None keeps the scenario's; ``max_checks`` None means no check budget."""

    scenario: str
    overrides: tuple
    planner: str
    seed: int
    time_limit: Optional[float] = None
    max_checks: Optional[int] = None
    fly: bool = False

    @property
    def key(self) -> str:
        """The identity of the run in a results file: every input, canonically written."""
        return json.dumps([self.scenario, [list(o) for o in self.overrides], self.planner,
                           self.seed, self.time_limit, self.max_checks, self.fly],
                          separators=(",", ":"))


def parse_seeds(text: str) -> list:
    """``"1-10,20,30-32"`` as [1, ..., 10, 20, 30, 31, 32] (ValueError when malformed)."""
    seeds = []
    for part in text.split(","):
        first, dash, last = part.strip().partition("-")
        try:
            lo = int(first)
            hi = int(last) if dash else lo
        except ValueError:
            raise ValueError(f"--seeds: {part!r} is not N or N-M") from None
        if lo < 0 or hi < lo:
            raise ValueError(f"--seeds: {part!r} is not a range of non-negative seeds")
        seeds.extend(range(lo, hi + 1))
    return list(dict.fromkeys(seeds))


def override_sets(axes: list) -> list:
    """The product of override axes ``[(key, [value, ...]), ...]`` as tuples of (key, value)
    pairs, the first axis varying slowest; ``[()]`` without axes."""
    keys = [key for key, _ in axes]
    return [tuple(zip(keys, values, strict=True))
            for values in itertools.product(*[values for _, values in axes])]


def product(scenarios, override_axes, planners, seeds, time_limit=None, max_checks=None,
            fly=False, planner_time_limits: Optional[dict] = None) -> list:
    """Every run of the sweep, scenario slowest, seed fastest; ``planner_time_limits`` gives
    some planners their own time limit (an optimising planner runs until it)."""
    limits = planner_time_limits or {}
    return [Run(str(pathlib.Path(scenario).resolve()), overrides, planner, seed,
                limits.get(planner, time_limit), max_checks, fly)
            for scenario in scenarios for overrides in override_sets(override_axes)
            for planner in planners for seed in seeds]


# ---- one run, in whichever process executes it --------------------------------------------

_SCENES: dict = {}


def scene_for(scenario: str, overrides: tuple):
    """The scene of a scenario with overrides, loaded once per process."""
    key = (scenario, overrides)
    scene = _SCENES.get(key)
    if scene is None:
        from .scene import Scene

        scene = _SCENES[key] = Scene.load(scenario, overrides=dict(overrides))
    return scene


def _path_digest(formation) -> str:
    import numpy as np

    return hashlib.sha256(np.ascontiguousarray(formation, dtype="<f8").tobytes()).hexdigest()[:16]


def execute(run: Run, cancel=None) -> dict:
    """Plans ``run`` (and flies it with ``run.fly``): its row."""
    from . import __version__

    started = time.perf_counter()
    scene = scene_for(run.scenario, run.overrides)
    plan = {"planner": run.planner, "seed": run.seed, "time_limit": run.time_limit}
    options = scene.plan_options(**plan)
    row = {"key": run.key, "scenario": run.scenario, "scenario_name": scene.name,
           "overrides": dict(run.overrides), "planner": run.planner, "seed": run.seed,
           "time_limit_s": options.time_limit, "simplify": bool(options.simplify),
           "simplify_time_s": options.simplify_time, "max_checks": run.max_checks,
           "fly": run.fly, "tetherplan_version": __version__}
    flight = None
    if run.fly:
        from .flight import plan_and_fly

        path, flight = plan_and_fly(scene, plan, cancel=cancel)
    else:
        path = scene.plan(**plan, max_checks=run.max_checks, cancel=cancel)
    with path:
        stats = path.stats
        formation = path.formation
        row.update({
            "status": path.status,
            "failed_rule": path.failed_rule if path.status.startswith("invalid") else None,
            "planning_time_s": stats.planning_time,
            "simplification_time_s": stats.simplification_time,
            "validity_checks": stats.validity_checks, "raw_waypoints": stats.raw_waypoints,
            "waypoints": len(formation), "simplification_reverted": stats.simplification_reverted,
            "uav1_length_m": stats.uav1_length, "uav2_length_m": stats.uav2_length,
            "path_sha256": _path_digest(formation)})
    if run.fly:
        row["flight"] = None
        if flight is not None:
            with flight:
                row["flight"] = flight.summary
                row["flight_problem"] = flight.problem
    row.update({"wall_time_s": time.perf_counter() - started, "host": socket.gethostname(),
                "pid": os.getpid()})
    return row


# ---- the results file ---------------------------------------------------------------------

class ResultsFile:
    """Rows as JSON lines, appended and flushed one by one. Opening reads the rows already
    there; an unfinished last line (a process killed while writing it) is cut off, so that its
    run is done again."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.rows = []
        if self.path.exists():
            data = self.path.read_bytes()
            complete = data[:data.rfind(b"\n") + 1]
            for number, line in enumerate(complete.splitlines(), 1):
                if line.strip():
                    try:
                        self.rows.append(json.loads(line))
                    except json.JSONDecodeError as error:
                        raise ValueError(f"{self.path}:{number}: not a JSON row ({error})") \
                            from None
            if len(complete) != len(data):
                with open(self.path, "r+b") as file:
                    file.truncate(len(complete))
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self.done = {row["key"] for row in self.rows}
        self._file = open(self.path, "a", encoding="utf-8")

    def append(self, row: dict) -> None:
        self._file.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._file.flush()
        self.rows.append(row)
        self.done.add(row["key"])

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()


# ---- executors: each yields the rows of `runs` as they complete ----------------------------

def serial(runs: list, call: Callable = None) -> Iterator[dict]:
    """In this process; ``call(function, *args)`` makes each call (the CLI's interruptible
    runner), by default a plain call."""
    for run in runs:
        yield call(execute, run) if call else execute(run)


def _submit_all(pool, runs) -> dict:
    return {pool.submit(execute, run): run for run in runs}


def local_processes(runs: list, jobs: int, max_restarts: int = 3) -> Iterator[dict]:
    """In ``jobs`` worker processes (spawned: nothing of this process's threads or state is
    inherited). A worker that dies loses only its in-flight runs: the pool is replaced and the
    runs not done are sent again, up to ``max_restarts`` times."""
    import multiprocessing

    pending = list(runs)
    for attempt in itertools.count():
        context = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=context) as pool:
            futures = _submit_all(pool, pending)
            try:
                for future in concurrent.futures.as_completed(futures):
                    yield future.result()
                    pending.remove(futures[future])
                return
            except concurrent.futures.process.BrokenProcessPool:
                if attempt >= max_restarts:
                    raise
                for future, run in futures.items():
                    if future.done() and not future.exception() and run in pending:
                        yield future.result()
                        pending.remove(run)


def dask_client(address: str, jobs: Optional[int] = None):
    """A ``distributed.Client`` of the scheduler at ``address``, or of a new LocalCluster
    (``jobs`` single-threaded worker processes, default one per CPU) for ``"local"``."""
    from distributed import Client, LocalCluster

    if address == "local":
        cluster = LocalCluster(n_workers=jobs or os.cpu_count(), threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
        client.owned_cluster = cluster
        return client
    return Client(address)


def on_dask(runs: list, client, retries: int = 3) -> Iterator[dict]:
    """On the workers of a Dask ``client``. A worker lost mid-sweep loses its in-flight runs;
    the scheduler runs them again elsewhere (and ``retries`` more times on an error)."""
    from distributed import as_completed

    futures = [client.submit(execute, run, key=f"tetherplan-run-{_digest(run.key)}",
                             pure=False, retries=retries) for run in runs]
    for future in as_completed(futures):
        yield future.result()
        future.release()


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def run_sweep(runs: list, out, executor: Callable[[list], Iterable[dict]],
              progress: Optional[Callable[[int, int], None]] = None) -> list:
    """Runs those of ``runs`` not recorded in the results file ``out`` with ``executor`` (a
    function of the list of runs to do yielding their rows), appending each row as it comes.
    ``progress(done, total)`` after each. Returns the rows of ``runs``, in their order."""
    with ResultsFile(out) as results:
        todo = [run for run in runs if run.key not in results.done]
        total, done = len(runs), len(runs) - len(todo)
        if progress:
            progress(done, total)
        for row in executor(todo) if todo else ():
            if row["key"] in results.done:
                continue  # a retried run whose first execution answered after all
            results.append(row)
            done += 1
            if progress:
                progress(done, total)
        by_key = {row["key"]: row for row in results.rows}
    return [by_key[run.key] for run in runs]
