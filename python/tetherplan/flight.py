"""Trajectories, synchronized execution, MPC and the closed-loop simulation (m, s, rad)."""

from __future__ import annotations

import os
from ctypes import byref, c_double, c_int, c_size_t, c_void_p
from typing import Callable, Optional

import numpy as np

from . import lowlevel as _ll
from .cancel import CancellableCall, CancelToken, token_address

__all__ = ["Flight", "Mpc", "Sync", "Trajectory", "fly_options", "plan_and_fly", "simulate",
           "trajectory_pair"]


class Trajectory(_ll.TpTrajectory):
    """One UAV's degree-7 piecewise polynomial (positions in m, time in s)."""

    @classmethod
    def minimum_snap(cls, waypoints, durations) -> "Trajectory":
        """The minimum-snap trajectory through ``waypoints`` (N, 3) with ``durations`` (N − 1,):
        rest at both ends, C⁶ at interior waypoints."""
        waypoints = _ll.as_float64(waypoints, (-1, 3), "waypoints")
        durations = _ll.as_float64(durations, (-1,), "durations")
        if len(durations) != len(waypoints) - 1:
            raise ValueError(f"durations must have {len(waypoints) - 1} entries "
                             f"(one per segment), got {len(durations)}")
        handle = c_void_p()
        _ll.tp_trajectory_create(byref(handle), waypoints, len(waypoints), durations)
        return cls(handle)

    @property
    def duration(self) -> float:
        out = c_double()
        _ll.tp_trajectory_duration(self, byref(out))
        return out.value

    @property
    def durations(self) -> np.ndarray:
        return _ll.read_rows(lambda *buffer: _ll.tp_trajectory_durations(self, *buffer))

    @property
    def pieces(self) -> np.ndarray:
        """The polynomial pieces, (P, 25) rows of ``[duration, x0..x7, y0..y7, z0..z7]``: on
        piece k, starting at the sum of the earlier durations, each axis is Σ_i c_i τ^i in the
        local time τ ∈ [0, duration] (s; c_i in m / s^i), tp_trajectory_pieces's layout."""
        return _ll.read_rows(lambda *buffer: _ll.tp_trajectory_pieces(self, *buffer),
                             _ll.TP_TRAJECTORY_PIECE_COLUMNS)

    def evaluate(self, times, derivative: int = 0) -> np.ndarray:
        """Derivative ``derivative`` (0 position … 7) at ``times`` (scalar or (N,)), clamped to
        [0, duration]: (3,) or (N, 3)."""
        scalar = np.ndim(times) == 0
        times = _ll.as_float64(np.atleast_1d(times), (-1,), "times")
        out = _ll.empty_float64(len(times), 3)
        _ll.tp_trajectory_evaluate(self, times, len(times), int(derivative), out)
        return out[0] if scalar else out


def trajectory_pair(waypoints1, waypoints2, v_max: float = 1.0, a_max: float = 2.0):
    """Two minimum-snap trajectories on one shared time line (UAV i reaches waypoint k at the
    same time), stretched until both respect v_max (m/s) and a_max (m/s²)."""
    w1 = _ll.as_float64(waypoints1, (-1, 3), "waypoints1")
    w2 = _ll.as_float64(waypoints2, (-1, 3), "waypoints2")
    if len(w1) != len(w2):
        raise ValueError(f"waypoint lists differ in length: {len(w1)} and {len(w2)}")
    first, second = c_void_p(), c_void_p()
    _ll.tp_trajectory_pair_create(byref(first), byref(second), w1, w2, len(w1),
                                  _ll.as_double(v_max, "v_max"), _ll.as_double(a_max, "a_max"))
    return Trajectory(first), Trajectory(second)


class Sync(_ll.TpSync):
    """UAV2's side of synchronized execution: ``lookup(wp1)`` finds t with leader(t) = wp1 and
    returns ``(t, follower(t), exact)``. Keeps state between calls; not for several threads."""

    def __init__(self, leader: Trajectory, follower: Trajectory, tolerance: float = 1e-6):
        handle = c_void_p()
        _ll.tp_sync_create(byref(handle), leader, follower, _ll.as_double(tolerance, "tolerance"))
        super().__init__(handle)

    def lookup(self, leader_waypoint):
        waypoint = _ll.as_float64(leader_waypoint, (3,), "leader_waypoint")
        time, command, exact = c_double(), _ll.empty_float64(3), c_int()
        _ll.tp_sync_lookup(self, waypoint, byref(time), command, byref(exact))
        return time.value, command, bool(exact.value)


class Mpc(_ll.TpMpc):
    """One UAV's nonlinear MPC (Gauss–Newton by default, or NLopt). State [p(3), v(3), roll,
    pitch], input [T (m/s²), roll_ref, pitch_ref]. Keyword options are the fields of
    ``tp_mpc_options`` (e.g. ``horizon_steps=40, step=0.05, state_weight=[...8],
    separation_max=1.1``)."""

    def __init__(self, **options):
        opts = _ll.TpMpcOptions()
        _ll.tp_mpc_options_init(byref(opts), _ll.TP_MPC_OPTIONS_VERSION)
        names = {name for name, _ in _ll.TpMpcOptions._fields_} - {"version"}
        for key, value in options.items():
            if key not in names:
                raise TypeError(f"unknown MPC option {key!r}")
            field = getattr(opts, key)
            if hasattr(field, "_length_"):
                values = _ll.as_float64(value, (field._length_,), key)
                field[:] = list(values)
            elif isinstance(field, int):
                setattr(opts, key, _ll.as_count(value, key, bits=31))
            else:
                setattr(opts, key, _ll.as_double(value, key))
        self.horizon_steps = opts.horizon_steps
        handle = c_void_p()
        _ll.tp_mpc_create(byref(handle), byref(opts))
        super().__init__(handle)

    def solve(self, x0, reference, other_uav=None) -> dict:
        """Solves from ``x0`` (8,) tracking ``reference`` (N + 1, 8); ``other_uav`` (N + 1, 3)
        switches on the separation penalty. Returns u0, cost, evaluations, nlopt_result and
        solve_time (s)."""
        steps = self.horizon_steps + 1
        x0 = _ll.as_float64(x0, (8,), "x0")
        reference = _ll.as_float64(reference, (steps, 8), "reference")
        other = None if other_uav is None else _ll.as_float64(other_uav, (steps, 3), "other_uav")
        out = _ll.TpMpcSolution()
        _ll.tp_mpc_solve(self, x0, reference, other, byref(out))
        return {"u0": np.array(out.u0[:]), "cost": out.cost, "evaluations": out.evaluations,
                "nlopt_result": out.nlopt_result, "solve_time": out.solve_time}

    def reset(self) -> None:
        _ll.tp_mpc_reset(self)


class Flight(_ll.TpFlight):
    """A flown plan: ``valid``, ``problem``, ``summary`` (dict), ``log`` (rows × columns, see
    ``columns``), the two trajectories, and ``save_csv``."""

    @property
    def summary(self) -> dict:
        raw = _ll.TpFlightSummary()
        _ll.tp_flight_summary_get(self, byref(raw))
        out = {}
        for name, _ in raw._fields_:
            value = getattr(raw, name)
            out[name] = list(value) if hasattr(value, "_length_") else value
        out["valid"] = bool(out["valid"])
        return out

    @property
    def valid(self) -> bool:
        return self.summary["valid"]

    @property
    def problem(self) -> str:
        return _ll.read_text(lambda *buffer: _ll.tp_flight_problem(self, *buffer))

    @property
    def columns(self) -> list:
        return _ll.tp_flight_log_header().decode("ascii").split(",")

    @property
    def log(self) -> np.ndarray:
        return _read_table(self, _ll.tp_flight_log)

    def column(self, name: str) -> np.ndarray:
        return self.log[:, self.columns.index(name)]

    def trajectory(self, uav: int) -> Trajectory:
        handle = c_void_p()
        _ll.tp_flight_trajectory(self, int(uav), byref(handle))
        return Trajectory(handle)

    def save_csv(self, sim_csv=None, trajectory_csv=None) -> None:
        """Writes sim.csv (``columns`` then ``rope_columns``) and/or trajectory.csv (100 Hz),
        each atomically."""
        _ll.tp_flight_write_csv(self, _encoded(sim_csv), _encoded(trajectory_csv))

    @property
    def rope_summary(self) -> dict:
        """The flown rope's worst values (``tp_flight_rope_summary``): ``rope`` and ``plant``
        (the models flown, by name), ``monitored``, ``nodes``, ``clearance_min``,
        ``uav_clearance_min``, ``rope_collisions``, ``uav_collisions``, ``deviation_max``,
        ``outside_body_max``, ``outside_body_samples``, ``tension_max`` (m, N)."""
        raw = _ll.TpFlightRopeSummary()
        _ll.tp_flight_rope_summary_get(self, byref(raw))
        out = {}
        for name, _ in raw._fields_:
            value = getattr(raw, name)
            out[name] = list(value) if hasattr(value, "_length_") else value
        out["rope"] = _name_of(ROPE_MODELS, out.pop("rope_model"))
        out["plant"] = _name_of(PLANT_MODELS, out.pop("plant_model"))
        out["monitored"] = bool(out["monitored"])
        return out

    @property
    def rope_columns(self) -> list:
        """rope_clearance_m, rope_deviation_m, rope_outside_body_m, tension1_n, tension2_n."""
        return _ll.tp_flight_rope_log_header().decode("ascii").split(",")

    @property
    def rope_log(self) -> np.ndarray:
        """The rope monitor's log (rows of ``log`` × ``rope_columns``; m, N)."""
        return _read_table(self, _ll.tp_flight_rope_log)

    @property
    def rope_nodes(self) -> np.ndarray:
        """The rope's nodes per logged sample: (rows, 1 + 3N), t then x, y, z of node 0 (UAV1's
        mount) to node N − 1 (UAV2's), world frame, m."""
        return _read_table(self, _ll.tp_flight_rope_nodes)

    @property
    def certification(self) -> dict:
        """The verdict on the flight against its rope (``tp_flight_certification``):
        ``certified`` (bool), ``speed_factor`` (on v_max, 1 unless repaired), ``rounds`` (repair
        rounds flown), ``outside_body_max_m`` and ``rope_clearance_min_m`` (m, of the flight
        kept) and ``problem`` ("" when certified, else why not)."""
        raw = _ll.TpFlightCertification()
        _ll.tp_flight_certification_get(self, byref(raw))
        out = {name: getattr(raw, name) for name, _ in raw._fields_}
        out["certified"] = bool(out["certified"])
        out["problem"] = _ll.read_text(
            lambda *buffer: _ll.tp_flight_certification_problem(self, *buffer))
        return out

    def save_rope_csv(self, rope_csv) -> None:
        """Writes rope.csv atomically (header t,x0,y0,z0,…; rows as ``rope_nodes``)."""
        _ll.tp_flight_write_rope_csv(self, _encoded(rope_csv))


#: The names of tp_rope_model and tp_plant_model, in enum order ("scenario": its plant section).
ROPE_MODELS = ("static", "dynamic")
PLANT_MODELS = ("nominal", "scenario")


def _name_of(names, value: int) -> str:
    return names[value] if 0 <= value < len(names) else str(value)


def _read_table(flight, function) -> np.ndarray:
    """A rows × columns table of a tp_flight_* function taking (out, capacity, rows, columns)."""
    rows, columns = c_size_t(), c_size_t()
    _ll.query_sizes(lambda: function(flight, None, 0, byref(rows), byref(columns)))
    out = _ll.empty_float64(rows.value, columns.value)
    function(flight, out, rows.value, byref(rows), byref(columns))
    return out


def _encoded(path) -> Optional[bytes]:
    return None if path is None else os.fsencode(os.fspath(path))


#: The tp_fly_options fields that simulate() takes as keyword options.
_FLY_FIELDS = {name for name, _ in _ll.TpFlyOptions._fields_} - {
    "version", "progress", "progress_user", "cancel", "rope_model", "plant_model"}
_FLY_FLAGS = {"monitor_clearance", "monitor_rope", "certify_repair"}
_FLY_COUNTS = {"rope_nodes", "rope_substeps", "rope_iterations", "certify_max_rounds"}


def _model(names, value, what: str) -> int:
    if value not in names:
        raise ValueError(f"{what} must be one of {', '.join(names)}, got {value!r}")
    return names.index(value)


def fly_options(scene, disturbance: bool = False,
                progress: Optional[Callable[[float], None]] = None,
                cancel: Optional[CancelToken] = None, rope: Optional[str] = None,
                plant: Optional[str] = None, **options):
    """The ``tp_fly_options`` for ``scene`` (its flight limits, the library's defaults: the
    dynamic rope and the scenario's plant) with keyword overrides and ``cancel``, and the ctypes
    callback that must stay alive while they are used. ``rope`` is "dynamic" or "static" (the
    massless catenary), ``plant`` "scenario" (its ``plant:`` section) or "nominal" (the MPC's
    own model); None keeps the default. ``certify_repair``, ``certify_max_rounds`` and
    ``certify_speed_step`` set how the flight is certified against its rope (see
    ``Flight.certification``)."""
    opts = _ll.TpFlyOptions()
    _ll.tp_fly_options_init(byref(opts), _ll.TP_FLY_OPTIONS_VERSION)
    _ll.tp_scene_fly_options(scene, byref(opts))
    if disturbance:
        _ll.tp_fly_options_default_disturbance(byref(opts))
    if rope is not None:
        opts.rope_model = _model(ROPE_MODELS, rope, "rope")
    if plant is not None:
        opts.plant_model = _model(PLANT_MODELS, plant, "plant")
    for key, value in options.items():
        if key not in _FLY_FIELDS:
            raise TypeError(f"unknown simulation option {key!r}")
        if key == "wind":
            opts.wind[:] = list(_ll.as_float64(value, (3,), "wind"))
        elif key == "seed":
            opts.seed = _ll.as_count(value, key, bits=32)
        elif key in _FLY_FLAGS:
            setattr(opts, key, int(bool(value)))
        elif key in _FLY_COUNTS:
            setattr(opts, key, _ll.as_count(value, key, bits=31))
        else:
            setattr(opts, key, _ll.as_double(value, key))
    callback = None
    if progress is not None:
        def call(fraction, _user):
            progress(fraction)
        callback = _ll.PROGRESS_FN(call)
        opts.progress = callback
    opts.cancel = token_address(cancel)
    return opts, callback


def simulate(scene, path, disturbance: bool = False,
             progress: Optional[Callable[[float], None]] = None,
             cancel: Optional[CancelToken] = None, **options) -> Flight:
    """Builds the synchronized trajectories of a solved ``path``, repairs them until the flown
    formation is valid, and flies both UAVs in closed loop (one MPC each, UAV2 synchronized on
    UAV1's published set-points). ``disturbance=True`` applies the documented default wind and
    noise; ``rope`` and ``plant`` choose the flown rope and UAV (see :func:`fly_options`);
    keyword options are ``tp_fly_options`` fields (v_max, a_max, tracking_margin, wind,
    position_noise, command_delay, seed, rope_nodes, ...). ``progress(fraction)`` is called
    while flying; what it raises (KeyboardInterrupt too) stops the flight and is raised here.
    A requested ``cancel`` token stops it with :class:`Cancelled`."""
    call = CancellableCall(cancel)
    opts, _callback = fly_options(scene, disturbance, call.progress(progress), call.token,
                                  **options)

    def fly():
        handle = c_void_p()
        _ll.tp_fly(scene, path, byref(opts), byref(handle))
        return Flight(handle)

    return call.run(fly)


def plan_and_fly(scene, plan: Optional[dict] = None, disturbance: bool = False,
                 progress: Optional[Callable[[float], None]] = None,
                 cancel: Optional[CancelToken] = None, **options):
    """The flight pipeline in one call (``tp_fly_plan``): plans in the scene grown by the
    tracking margin with ``plan`` (keyword arguments of :meth:`Scene.plan_options`: planner,
    seed, time_limit, ...), then, when solved, flies the path as :func:`simulate` does.
    Returns ``(path, flight)``; ``flight`` is None unless the path was solved. ``progress`` and
    ``cancel`` as for :func:`simulate`; the token stops the planning too."""
    from .scene import Path

    plan_opts = scene.plan_options(**(plan or {}))
    call = CancellableCall(cancel)
    opts, _callback = fly_options(scene, disturbance, call.progress(progress), call.token,
                                  **options)

    def fly_plan():
        path_handle, flight_handle = c_void_p(), c_void_p()
        _ll.tp_fly_plan(scene, byref(plan_opts), byref(opts), byref(path_handle),
                        byref(flight_handle))
        path = Path(path_handle, scene_name=scene.name, rope_length=scene.rope_length)
        return path, (Flight(flight_handle) if flight_handle.value else None)

    return call.run(fly_plan)
