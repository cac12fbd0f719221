"""Scenes, state validity and formation path planning (metres, radians)."""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import pathlib
from ctypes import byref, c_char_p, c_int, c_uint32, c_void_p
from typing import Optional

import numpy as np

from . import lowlevel as _ll
from .cancel import token_address

__all__ = ["Path", "PlanStats", "Scene", "PLAN_STATUSES", "STATE_RULES"]



def _names(name_of) -> tuple:
    """The library's names of an enum's values 0, 1, ... (up to the first "unknown")."""
    names = []
    for value in range(256):
        name = name_of(value).decode("ascii")
        if name == "unknown":
            return tuple(names)
        names.append(name)
    raise _ll.error_for(_ll.Status.TP_ERR_INTERNAL, f"{name_of.__name__}: no end of the names")


#: tp_plan_status values, in order: "solved", "approximate", "timeout", ...
PLAN_STATUSES = _names(_ll.tp_plan_status_string)
#: tp_state_rule values, in order: "valid", "non_finite", "out_of_bounds", ...
STATE_RULES = _names(_ll.tp_state_rule_name)


def yaml_text(value) -> str:
    """``value`` as the YAML flow text of a scenario override: a str is passed as it is (YAML
    text), numbers, bools, lists and dicts are written out (floats exactly, by repr)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, dict):
        return "{" + ", ".join(f"{key}: {yaml_text(item)}" for key, item in value.items()) + "}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(yaml_text(item) for item in value) + "]"
    raise TypeError(f"an override value must be a number, bool, str, list or dict, got "
                    f"{type(value).__name__}")


class Scene(_ll.TpScene):
    """A loaded scenario: rope, margins, limits, obstacles, start and goal.

    ``Scene.load(path)`` reads the YAML file and its meshes; errors raise TetherplanError naming
    the file, the key and the value. Immutable; usable from several threads.
    """

    @classmethod
    def load(cls, path, overrides: Optional[dict] = None, checker: Optional[str] = None,
             **caps) -> "Scene":
        """Loads a scenario file. Keyword arguments set the resource caps of ``tp_load_options``
        (``max_file_bytes``, ``max_obstacles``, ``max_scene_triangles``, ``max_mesh_file_bytes``;
        the others keep the library's defaults, listed in the header and the README); a file
        beyond a cap raises InvalidArgumentError naming the cap and the value. ``checker``
        ("sat" or "fcl") overrides the scenario's ``checker`` key (the narrowphase).

        ``overrides`` replaces values of the file before it is read, e.g. ``{"rope_length":
        1.0, "body.vertical_margin": 0.05, "distance": [0.3, 0.9], "distance[1]": 0.9}``
        (dotted keys, list elements indexed); each is validated as the file's values are and
        errors name the key. A value is a number, bool, string, list or dict, or a str of YAML
        text. Values that depend on an overridden one are not adjusted (a shorter
        ``rope_length`` needs a ``distance`` below it): override them too."""
        handle = c_void_p()
        file = os.fsencode(os.fspath(path))
        with_options = bool(caps) or checker is not None
        options = byref(_ll.load_options(checker=checker, **caps)) if with_options else None
        if overrides:
            keys = [os.fsencode(str(key)) for key in overrides]
            values = [yaml_text(value).encode() for value in overrides.values()]
            _ll.tp_scene_load_with_overrides(byref(handle), file, options,
                                             (c_char_p * len(keys))(*keys),
                                             (c_char_p * len(values))(*values), len(keys))
        elif with_options:
            _ll.tp_scene_load_with_options(byref(handle), file, options)
        else:
            _ll.tp_scene_load(byref(handle), file)
        scene = cls(handle)
        scene.path = pathlib.Path(path)
        scene.overrides = dict(overrides or {})
        return scene

    @property
    def info(self) -> _ll.TpSceneInfo:
        info = _ll.TpSceneInfo()
        _ll.tp_scene_get_info(self, byref(info))
        return info

    @property
    def name(self) -> str:
        return _ll.read_text(lambda *buffer: _ll.tp_scene_name(self, *buffer))

    @property
    def rope_length(self) -> float:
        return self.info.rope_length

    @property
    def start(self) -> np.ndarray:
        return np.array(self.info.start[:])

    @property
    def goal(self) -> np.ndarray:
        return np.array(self.info.goal[:])

    @property
    def body_options(self) -> dict:
        """Keyword arguments of :func:`tetherplan.body_mesh` for this scene's margins."""
        body = self.info.body
        return {"uav_radius": body.uav_radius, "horizontal_offset": body.horizontal_offset,
                "thickness": body.thickness, "vertical_margin": body.vertical_margin,
                "directions": body.directions}

    def obstacle_meshes(self) -> list:
        """Every obstacle as ``(vertices (V, 3) float64, triangles (T, 3) int32)``, world frame."""
        return [_ll.read_mesh("tp_scene_obstacle_mesh",
                              functools.partial(_ll.tp_scene_obstacle_mesh, self, index))
                for index in range(self.info.obstacle_count)]

    def obstacle_files(self) -> list:
        """The mesh file of every obstacle, as loaded (resolved against the scenario's folder)."""
        return [_ll.read_text(functools.partial(_ll.tp_scene_obstacle_file, self, index))
                for index in range(self.info.obstacle_count)]

    def obstacle_report(self, index: int) -> dict:
        """What loading obstacle ``index`` did: ``triangles`` and ``vertices`` in the scene,
        ``triangles_read`` from the file, ``triangles_dropped`` (degenerate once placed),
        ``vertices_welded``, ``closed`` and the world-frame ``bounds_min`` / ``bounds_max`` (m)."""
        report = _ll.TpObstacleReport()
        _ll.tp_scene_obstacle_report(self, index, byref(report))
        values = {name: getattr(report, name) for name, _ in report._fields_}
        values["closed"] = bool(values["closed"])
        values["bounds_min"] = np.array(values["bounds_min"][:])
        values["bounds_max"] = np.array(values["bounds_max"][:])
        return values

    def obstacle_reports(self) -> list:
        """:meth:`obstacle_report` of every obstacle, in scenario order."""
        return [self.obstacle_report(index) for index in range(self.info.obstacle_count)]

    def check(self, states) -> np.ndarray:
        """The rule each state breaks, as indices into STATE_RULES (0 = valid).
        ``states`` is (6,) or (N, 6)."""
        single = np.shape(states) == (6,)
        array = _ll.as_float64([states] if single else states, (-1, 6), "states")
        rules = np.empty(len(array), dtype=np.int32)
        _ll.tp_scene_check_many(self, array, len(array), rules)
        return rules[0] if single else rules

    def rule(self, state) -> str:
        """The name of the first rule ``state`` breaks ("valid" when it is free)."""
        return STATE_RULES[int(self.check(_ll.as_float64(state, (6,), "state")))]

    def is_valid(self, state) -> bool:
        """True when ``state`` is inside bounds and limits and its V body is collision-free."""
        return self.rule(state) == "valid"

    def with_margin(self, margin: float) -> "Scene":
        """This scene with every V-body margin grown by ``margin`` (m): plan in it and fly in
        the original, leaving about ``margin`` for tracking errors."""
        handle = c_void_p()
        _ll.tp_scene_with_margin(self, _ll.as_double(margin, "margin"), byref(handle))
        scene = Scene(handle)
        scene.path = getattr(self, "path", None)
        return scene

    def plan_options(self, **overrides) -> _ll.TpPlanOptions:
        """The scenario's planner settings with keyword overrides: planner, time_limit (s),
        seed, simplify, motion_resolution (m), simplify_time (s), start, goal, threads (planners
        raced, 0: one per hardware thread; the library's default is 1, see ``tp_plan_options``)."""
        options = _ll.TpPlanOptions()
        options.version = _ll.TP_PLAN_OPTIONS_VERSION
        _ll.tp_scene_plan_options(self, byref(options))
        for key, value in overrides.items():
            if value is None:
                continue
            if key == "planner":
                if not isinstance(value, str):
                    raise TypeError("planner must be a string")
                options.algorithm = value.encode("ascii")
            elif key in ("time_limit", "motion_resolution", "simplify_time"):
                setattr(options, key, _ll.as_double(value, key))
            elif key == "seed":
                options.seed = _ll.as_count(value, "seed", bits=32)
            elif key == "simplify":
                options.simplify = 1 if value else 0
            elif key == "threads":
                options.threads = _ll.as_count(value, "threads", bits=31)
            elif key in ("start", "goal"):
                options.override_endpoints = 1
                getattr(options, key)[:] = list(_ll.as_float64(value, (6,), key))
            else:
                raise TypeError(f"unknown planning option {key!r}")
        if options.override_endpoints and ("start" not in overrides or "goal" not in overrides):
            info = self.info
            for key in ("start", "goal"):
                if overrides.get(key) is None:
                    getattr(options, key)[:] = getattr(info, key)[:]
        return options

    def plan(self, planner: Optional[str] = None, time_limit: Optional[float] = None,
             seed: Optional[int] = None, simplify: Optional[bool] = None,
             max_checks: Optional[int] = None, cancel=None, **more) -> "Path":
        """Plans a formation path; unset options come from the scenario file. ``max_checks``
        bounds the search in collision checks (``timeout`` once spent), as ``time_limit`` bounds
        it in seconds. Returns a :class:`Path` whatever the outcome: look at ``path.status``.
        ``cancel``, a :class:`CancelToken`, stops the planning once requested (from another
        thread): :class:`Cancelled` is raised."""
        options = self.plan_options(planner=planner, time_limit=time_limit, seed=seed,
                                    simplify=simplify, **more)
        options.cancel = token_address(cancel)
        handle = c_void_p()
        if max_checks is None:
            _ll.tp_plan(self, byref(options), byref(handle))
        else:
            budget = _ll.as_count(max_checks, "max_checks", bits=63)
            _ll.tp_plan_with_budget(self, byref(options), budget, byref(handle))
        return Path(handle, scene_name=self.name, rope_length=self.rope_length)


@dataclasses.dataclass(frozen=True)
class PlanStats:
    planning_time: float        #: s
    simplification_time: float  #: s
    validity_checks: int        #: FCL queries (plain or grown body); one decides many samples
    raw_waypoints: int
    simplification_reverted: bool
    uav1_length: float          #: m
    uav2_length: float          #: m


class Path(_ll.TpPath):
    """A planning result: ``status`` ("solved", "approximate", "timeout", "invalid_start",
    "invalid_goal"), ``failed_rule`` for invalid endpoints, ``formation`` (N, 6), ``uav1`` and
    ``uav2`` (N, 3), ``stats``."""

    def __init__(self, pointer, scene_name: str = "", rope_length: float = 0.0):
        super().__init__(pointer)
        self.scene_name = scene_name
        self.rope_length = rope_length

    @classmethod
    def from_formation(cls, scene: Scene, formation, motion_resolution: float = 0.01) -> "Path":
        """A solved path through given formation waypoints (N, 6), e.g. read back from a path
        JSON, after a dense re-check in ``scene`` at half of ``motion_resolution`` (m), as
        ``Scene.plan`` re-checks its own paths; TetherplanError names the first waypoint or
        segment that breaks a rule."""
        formation = _ll.as_float64(formation, (-1, 6), "formation")
        handle = c_void_p()
        _ll.tp_path_from_formation(scene, formation, len(formation),
                                   _ll.as_double(motion_resolution, "motion_resolution"),
                                   byref(handle))
        return cls(handle, scene_name=scene.name, rope_length=scene.rope_length)

    @property
    def status(self) -> str:
        status, rule = c_int(), c_int()
        _ll.tp_path_outcome(self, byref(status), byref(rule))
        return PLAN_STATUSES[status.value]

    @property
    def failed_rule(self) -> str:
        status, rule = c_int(), c_int()
        _ll.tp_path_outcome(self, byref(status), byref(rule))
        return STATE_RULES[rule.value]

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def formation(self) -> np.ndarray:
        return _ll.read_rows(lambda *buffer: _ll.tp_path_formation(self, *buffer), 6)

    def _uav(self, uav: int) -> np.ndarray:
        return _ll.read_rows(lambda *buffer: _ll.tp_path_uav(self, uav, *buffer), 3)

    @property
    def uav1(self) -> np.ndarray:
        return self._uav(1)

    @property
    def uav2(self) -> np.ndarray:
        return self._uav(2)

    @property
    def stats(self) -> PlanStats:
        raw = _ll.TpPlanStats()
        _ll.tp_path_stats(self, byref(raw))
        return PlanStats(raw.planning_time, raw.simplification_time, raw.validity_checks,
                         raw.raw_waypoints, bool(raw.simplification_reverted), raw.uav1_length,
                         raw.uav2_length)

    @property
    def provenance(self) -> dict:
        """How the path came to be, as its path JSON's ``provenance`` (docs/outputs.md):
        ``library_version``, ``origin`` ("planned" or "given_waypoints"), ``planner``,
        ``seed``, ``time_limit_s``, ``simplify``, ``simplify_time_s``, ``max_checks`` (None
        unless planned) and ``motion_resolution_m``."""
        raw = _ll.TpPathProvenance()
        raw.version = _ll.TP_PATH_PROVENANCE_VERSION
        _ll.tp_path_provenance_get(self, byref(raw))
        planned = bool(raw.planned)
        known = {"planner": raw.algorithm.decode("ascii") if planned else None,
                 "seed": raw.seed, "time_limit_s": raw.time_limit,
                 "simplify": bool(raw.simplify), "simplify_time_s": raw.simplify_time,
                 "max_checks": raw.max_checks}
        return {"library_version": _ll.tp_version().decode("ascii"),
                "origin": "planned" if planned else "given_waypoints",
                **{key: value if planned else None for key, value in known.items()},
                "motion_resolution_m": raw.motion_resolution}

    @property
    def seed(self) -> int:
        """The seed of the search whose path this is (the request's seed + the winner's index
        when ``threads`` raced planners)."""
        seed = c_uint32()
        _ll.tp_path_seed(self, byref(seed))
        return seed.value

    def save(self, path) -> None:
        """Writes the path JSON atomically (complete or not at all)."""
        _ll.tp_path_save_json(self, os.fsencode(os.fspath(path)))


def load_path_json(path) -> dict:
    """Reads a path JSON written by :meth:`Path.save` (arrays as numpy).
    :raises ValueError: naming the file when it is not a JSON object."""
    try:
        data = json.loads(pathlib.Path(path).read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not a path JSON ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a path JSON (a JSON {type(data).__name__}, not an object)")
    for key in ("formation", "uav1", "uav2"):
        if key in data:
            data[key] = np.asarray(data[key], dtype=np.float64)
    return data
