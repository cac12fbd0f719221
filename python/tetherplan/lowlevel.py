"""Low-level interface to libtetherplan (the C ABI of ``capi/tetherplan.h``) through ctypes.

This module mirrors the C header one to one and is not meant to be used directly; the public
API lives in the package (``tetherplan.compose`` etc.). Rules, in the style of
openslide-python's ``lowlevel.py``:

* the shared library is found by :func:`load_library` (``$TETHERPLAN_LIB``, then the package
  directory, then ``<repo>/build``) and loaded once at import; its version must be the
  package's ``__version__`` (else ImportError);
* every C function is declared once, at module level, by :func:`_func` with its restype and
  argtypes: that list of declarations is the one table of the C functions;
* a function declared with restype :data:`_STATUS` returns a ``tp_status``; its errcheck raises
  :class:`TetherplanError` (a subclass per code) with the message of ``tp_last_error()``;
* each opaque handle type has its class (:class:`TpScene`, :class:`TpPath`, ...), used as the
  argtype: an argument of another type raises TypeError and a closed handle ValueError, both
  before the call reaches C;
* arrays cross the boundary only after :func:`as_float64` / :func:`empty_float64` made them
  float64, C-contiguous and of the right shape; pointer arguments accept ``None`` (NULL).

Units are those of the C ABI: metres and radians.
"""

from __future__ import annotations

import ctypes
import enum
import functools
import operator
import os
import pathlib
import re
from ctypes import (
    POINTER,
    Structure,
    byref,
    c_char_p,
    c_double,
    c_int,
    c_longlong,
    c_size_t,
    c_uint,
    c_uint32,
    c_uint64,
    c_void_p,
    create_string_buffer,
)
from typing import Callable, ClassVar, Mapping, Optional, Sequence

import numpy as np

from ._version import __version__

# The TP_*_OPTIONS_VERSION of the header these bindings mirror.
TP_BODY_OPTIONS_VERSION = 1
TP_PLAN_OPTIONS_VERSION = 3
TP_MPC_OPTIONS_VERSION = 1
TP_FLY_OPTIONS_VERSION = 3
TP_LOAD_OPTIONS_VERSION = 2
TP_PATH_PROVENANCE_VERSION = 1
#: Doubles per row of tp_trajectory_pieces: duration, x0..x7, y0..y7, z0..z7.
TP_TRAJECTORY_PIECE_COLUMNS = 25

_PACKAGE_DIR = pathlib.Path(__file__).resolve().parent
_REPO_DIR = _PACKAGE_DIR.parent.parent
ENV_VAR = "TETHERPLAN_LIB"

# ---- status codes and errors ------------------------------------------------------------------


class Status(enum.IntEnum):
    """``tp_status`` of the C ABI."""

    TP_OK = 0
    TP_ERR_NULL_POINTER = -1
    TP_ERR_INVALID_ARGUMENT = -2
    TP_ERR_TAUT_ROPE = -3
    TP_ERR_BUFFER_TOO_SMALL = -4
    TP_ERR_VERSION = -5
    TP_ERR_IO = -6
    TP_ERR_PARSE = -7
    TP_ERR_CANCELLED = -8
    TP_ERR_INTERNAL = -99


class LimitRule(enum.IntEnum):
    """``tp_limit_rule``: which formation rule a state breaks."""

    TP_LIMIT_OK = 0
    TP_LIMIT_NON_FINITE = 1
    TP_LIMIT_DISTANCE_BELOW_MIN = 2
    TP_LIMIT_DISTANCE_ABOVE_MAX = 3
    TP_LIMIT_THETA_BELOW_MIN = 4
    TP_LIMIT_THETA_ABOVE_MAX = 5

    @property
    def rule_name(self) -> str:
        """'ok', 'non_finite', 'distance_below_min', ..."""
        return self.name[len("TP_LIMIT_"):].lower()


#: The "tp_function: " that tp_last_error() messages start with.
_FUNCTION_PREFIX = re.compile(r"^tp_\w+: ")


class TetherplanError(Exception):
    """A failed libtetherplan call.

    ``code`` is the :class:`Status` (an ``int``; ``code.name`` is e.g. ``'TP_ERR_TAUT_ROPE'``),
    ``message`` the library's ``tp_last_error()`` text, which names the function and problem;
    ``reason`` is that text for people, without the function name.
    """

    def __init__(self, code: int, message: str):
        try:
            code = Status(code)
        except ValueError:
            pass  # an unknown code is still reported, as a plain int
        super().__init__(code, message)
        self.code = code
        self.message = message

    @property
    def reason(self) -> str:
        """``message`` without the C function's name that the library puts first
        ("tp_scene_load: x.yaml does not exist" -> "x.yaml does not exist")."""
        return _FUNCTION_PREFIX.sub("", self.message, count=1)

    @property
    def code_name(self) -> str:
        return self.code.name if isinstance(self.code, Status) else f"tp_status({self.code})"

    def __str__(self) -> str:
        return f"[{self.code_name}] {self.message}"


class NullPointerError(TetherplanError):
    """TP_ERR_NULL_POINTER: a required pointer argument was NULL."""


class InvalidArgumentError(TetherplanError):
    """TP_ERR_INVALID_ARGUMENT: a value is NaN, infinite or out of its range."""


class TautRopeError(TetherplanError):
    """TP_ERR_TAUT_ROPE: the UAVs are at least a rope length apart."""


class BufferTooSmallError(TetherplanError):
    """TP_ERR_BUFFER_TOO_SMALL: handled inside the package; seen only through ``lowlevel``."""


class VersionError(TetherplanError):
    """TP_ERR_VERSION: an options struct of an unknown version."""


class TetherplanIOError(TetherplanError):
    """TP_ERR_IO: a file could not be read or written."""


class ParseError(TetherplanError):
    """TP_ERR_PARSE: a file's content is malformed."""


class Cancelled(TetherplanError):
    """TP_ERR_CANCELLED: the call's cancel token was requested; it returned nothing."""


class InternalError(TetherplanError):
    """TP_ERR_INTERNAL: an unexpected failure inside the library (a bug)."""


_ERROR_CLASSES = {
    Status.TP_ERR_NULL_POINTER: NullPointerError,
    Status.TP_ERR_INVALID_ARGUMENT: InvalidArgumentError,
    Status.TP_ERR_TAUT_ROPE: TautRopeError,
    Status.TP_ERR_BUFFER_TOO_SMALL: BufferTooSmallError,
    Status.TP_ERR_VERSION: VersionError,
    Status.TP_ERR_IO: TetherplanIOError,
    Status.TP_ERR_PARSE: ParseError,
    Status.TP_ERR_CANCELLED: Cancelled,
    Status.TP_ERR_INTERNAL: InternalError,
}


def error_for(code: int, message: str) -> TetherplanError:
    """The TetherplanError subclass instance for a status code."""
    return _ERROR_CLASSES.get(code, TetherplanError)(code, message)


# ---- library discovery ------------------------------------------------------------------------


def candidate_paths(environ: Mapping[str, str] = os.environ) -> list:
    """The places searched for the shared library, in order."""
    env = environ.get(ENV_VAR)
    if env:
        # An explicit choice is never silently replaced by another build.
        return [pathlib.Path(env)]
    # libtetherplan.so first, then versioned names (libtetherplan.so.0, ...).
    local = sorted(_PACKAGE_DIR.glob("libtetherplan.so*"), key=lambda p: (len(p.name), p.name))
    if not local:
        local = [_PACKAGE_DIR / "libtetherplan.so"]  # listed so that the message names it
    return local + [_REPO_DIR / "build" / "libtetherplan.so"]


def _not_found_message(tried: Sequence[tuple]) -> str:
    lines = ["libtetherplan could not be loaded. Tried:"]
    lines += [f"  {path}: {why}" for path, why in tried]
    lines.append(f"Set {ENV_VAR} to the path of libtetherplan.so, or ")
    if (_REPO_DIR / "CMakeLists.txt").is_file():  # the package of a source tree
        lines[-1] += "build it with"
        lines.append(f"  cmake -S {_REPO_DIR} -B {_REPO_DIR / 'build'} && "
                     f"cmake --build {_REPO_DIR / 'build'} --target tetherplan")
    else:  # an installed package missing its library
        lines[-1] += "reinstall the package: pip install --force-reinstall <tetherplan source>"
    return "\n".join(lines)


def load_library(environ: Mapping[str, str] = os.environ) -> tuple:
    """Loads libtetherplan; returns ``(CDLL, path)`` or raises ImportError listing the places
    tried and how to build."""
    tried = []
    for path in candidate_paths(environ):
        if not path.exists():
            tried.append((path, "no such file"))
            continue
        try:
            return ctypes.CDLL(str(path)), path
        except OSError as error:
            tried.append((path, f"cannot load: {error}"))
    raise ImportError(_not_found_message(tried))


_lib, LIBRARY_PATH = load_library()

# ---- structures -------------------------------------------------------------------------------


class TpCatenary(Structure):
    """``tp_catenary``: z(u) = a·cosh((u − b)/a) + c along the horizontal direction (m)."""

    _fields_ = [
        ("a", c_double),
        ("b", c_double),
        ("c", c_double),
        ("horizontal_span", c_double),
        ("direction", c_double * 3),
        ("lowest_point", c_double * 3),
        ("sag", c_double),
        ("vertical", c_int),
    ]


class TpFormationLimits(Structure):
    """``tp_formation_limits``: distances in m, elevation angles in rad."""

    _fields_ = [
        ("distance_min", c_double),
        ("distance_max", c_double),
        ("theta_min", c_double),
        ("theta_max", c_double),
    ]


class TpBodyOptions(Structure):
    """``tp_body_options``; create with :func:`body_options` (fills the version and defaults)."""

    _fields_ = [
        ("version", c_uint),
        ("uav_radius", c_double),
        ("horizontal_offset", c_double),
        ("thickness", c_double),
        ("vertical_margin", c_double),
        ("directions", c_int),
    ]


class TpSceneInfo(Structure):
    """``tp_scene_info``: what a loaded scene holds (m, rad)."""

    _fields_ = [
        ("rope_length", c_double),
        ("body", TpBodyOptions),
        ("bounds_min", c_double * 3),
        ("bounds_max", c_double * 3),
        ("limits", TpFormationLimits),
        ("start", c_double * 6),
        ("goal", c_double * 6),
        ("obstacle_count", c_size_t),
        ("v_max", c_double),
        ("a_max", c_double),
    ]


class TpLoadOptions(Structure):
    """``tp_load_options``: the caps of loading a scene; create with :func:`load_options`."""

    _fields_ = [
        ("version", c_uint),
        ("max_file_bytes", c_uint64),
        ("max_obstacles", c_size_t),
        ("max_scene_triangles", c_size_t),
        ("max_mesh_file_bytes", c_uint64),
        ("checker", c_int),  # tp_checker (version 2)
    ]


class TpObstacleReport(Structure):
    """``tp_obstacle_report``: what loading did to one obstacle's mesh (bounds in m)."""

    _fields_ = [
        ("triangles", c_size_t),
        ("vertices", c_size_t),
        ("triangles_read", c_size_t),
        ("triangles_dropped", c_size_t),
        ("vertices_welded", c_size_t),
        ("closed", c_int),
        ("bounds_min", c_double * 3),
        ("bounds_max", c_double * 3),
    ]


class TpPlanOptions(Structure):
    """``tp_plan_options``; create with :func:`plan_options`."""

    _fields_ = [
        ("version", c_uint),
        ("algorithm", c_char_p),
        ("time_limit", c_double),
        ("seed", c_uint32),
        ("simplify", c_int),
        ("motion_resolution", c_double),
        ("simplify_time", c_double),
        ("override_endpoints", c_int),
        ("start", c_double * 6),
        ("goal", c_double * 6),
        ("cancel", c_void_p),  # tp_cancel* (version 2)
        ("threads", c_int),  # version 3
    ]


class TpPlanStats(Structure):
    """``tp_plan_stats``: times in s, lengths in m."""

    _fields_ = [
        ("planning_time", c_double),
        ("simplification_time", c_double),
        ("validity_checks", c_longlong),
        ("raw_waypoints", c_int),
        ("simplification_reverted", c_int),
        ("uav1_length", c_double),
        ("uav2_length", c_double),
    ]


class TpPathProvenance(Structure):
    """``tp_path_provenance``: how a path came to be (times in s, resolution in m)."""

    _fields_ = [
        ("version", c_uint),
        ("planned", c_int),
        ("algorithm", c_char_p),
        ("seed", c_uint32),
        ("time_limit", c_double),
        ("simplify", c_int),
        ("simplify_time", c_double),
        ("max_checks", c_longlong),
        ("motion_resolution", c_double),
    ]


class TpMpcOptions(Structure):
    """``tp_mpc_options``; create with :func:`mpc_options`."""

    _fields_ = [
        ("version", c_uint),
        ("horizon_steps", c_int),
        ("step", c_double),
        ("state_weight", c_double * 8),
        ("terminal_state_weight", c_double * 8),
        ("input_weight", c_double * 3),
        ("input_rate_weight", c_double * 3),
        ("thrust_min", c_double),
        ("thrust_max", c_double),
        ("roll_ref_max", c_double),
        ("pitch_ref_max", c_double),
        ("separation_weight", c_double),
        ("separation_min", c_double),
        ("separation_max", c_double),
        ("algorithm", c_int),
        ("ftol_rel", c_double),
        ("xtol_rel", c_double),
        ("max_evaluations", c_int),
        ("max_time", c_double),
        ("gravity", c_double),
        ("drag", c_double * 3),
        ("gain_roll", c_double),
        ("gain_pitch", c_double),
        ("tau_roll", c_double),
        ("tau_pitch", c_double),
    ]


class TpMpcSolution(Structure):
    _fields_ = [
        ("u0", c_double * 3),
        ("cost", c_double),
        ("evaluations", c_int),
        ("nlopt_result", c_int),
        ("solve_time", c_double),
    ]


PROGRESS_FN = ctypes.CFUNCTYPE(None, c_double, c_void_p)


class TpFlyOptions(Structure):
    """``tp_fly_options``; create with ``Scene.fly_options``."""

    _fields_ = [
        ("version", c_uint),
        ("v_max", c_double),
        ("a_max", c_double),
        ("tracking_margin", c_double),
        ("physics_rate", c_double),
        ("control_rate", c_double),
        ("publish_period", c_double),
        ("log_rate", c_double),
        ("position_noise", c_double),
        ("wind", c_double * 3),
        ("wind_gust", c_double),
        ("command_delay", c_double),
        ("seed", c_uint32),
        ("hover_after", c_double),
        ("monitor_clearance", c_int),
        ("progress", PROGRESS_FN),
        ("progress_user", c_void_p),
        ("cancel", c_void_p),  # tp_cancel* (version 2)
        ("rope_model", c_int),  # version 3 from here: RopeModel
        ("plant_model", c_int),  # PlantModel
        ("monitor_rope", c_int),
        ("rope_nodes", c_int),
        ("rope_substeps", c_int),
        ("rope_iterations", c_int),
        ("rope_radius", c_double),
        ("rope_linear_drag", c_double),
        ("rope_quadratic_drag", c_double),
        ("rope_compliance", c_double),
        ("certify_repair", c_int),  # certification against the rope (version 3)
        ("certify_max_rounds", c_int),
        ("certify_speed_step", c_double),
    ]


class Checker(enum.IntEnum):
    """``tp_checker``; the scenario key ``checker`` spells them ``sat`` and ``fcl``."""

    TP_CHECKER_SCENARIO = -1
    TP_CHECKER_SAT = 0
    TP_CHECKER_FCL = 1


#: The scenario key's names of ``tp_checker`` (``checker: sat|fcl``, ``--checker``).
CHECKERS = {"sat": Checker.TP_CHECKER_SAT, "fcl": Checker.TP_CHECKER_FCL}


class RopeModel(enum.IntEnum):
    """``tp_rope_model``."""

    TP_ROPE_STATIC = 0
    TP_ROPE_DYNAMIC = 1


class PlantModel(enum.IntEnum):
    """``tp_plant_model``."""

    TP_PLANT_NOMINAL = 0
    TP_PLANT_SCENARIO = 1


class TpFlightSummary(Structure):
    _fields_ = [
        ("valid", c_int),
        ("refinements", c_int),
        ("waypoints", c_int),
        ("flight_time", c_double),
        ("simulated_time", c_double),
        ("samples", c_int),
        ("position_error_max", c_double * 2),
        ("position_error_rms", c_double * 2),
        ("position_error_max_overall", c_double),
        ("position_error_rms_overall", c_double),
        ("yaw_error_max", c_double),
        ("distance_error_max", c_double),
        ("theta_error_max", c_double),
        ("collisions", c_int),
        ("taut_samples", c_int),
        ("rule_violations", c_int),
        ("min_clearance", c_double),
        ("mpc_solves", c_int),
        ("mpc_failures", c_int),
        ("mpc_ms_median", c_double),
        ("mpc_ms_p99", c_double),
        ("mpc_ms_max", c_double),
        ("sync_error_max", c_double),
        ("sync_error_mean", c_double),
        ("sync_lookup_us_mean", c_double),
        ("wall_time", c_double),
        ("real_time_factor", c_double),
    ]


class TpFlightRopeSummary(Structure):
    _fields_ = [
        ("rope_model", c_int),
        ("plant_model", c_int),
        ("monitored", c_int),
        ("nodes", c_int),
        ("clearance_min", c_double),
        ("uav_clearance_min", c_double),
        ("rope_collisions", c_int),
        ("uav_collisions", c_int),
        ("deviation_max", c_double),
        ("outside_body_max", c_double),
        ("outside_body_samples", c_int),
        ("tension_max", c_double * 2),
    ]


class TpFlightCertification(Structure):
    _fields_ = [
        ("certified", c_int),
        ("speed_factor", c_double),
        ("rounds", c_int),
        ("outside_body_max_m", c_double),
        ("rope_clearance_min_m", c_double),
    ]


# ---- array argument types ---------------------------------------------------------------------


def _ndpointer_or_null(dtype, flags: str):
    """An ``ndpointer`` argtype that also accepts ``None`` (passed as NULL)."""
    base = np.ctypeslib.ndpointer(dtype=dtype, flags=flags)

    def from_param(cls, obj):
        if obj is None:
            return None
        return base.from_param(obj)

    return type(f"{base.__name__}_or_null", (base,), {"from_param": classmethod(from_param)})


_F64_IN = _ndpointer_or_null(np.float64, "C_CONTIGUOUS,ALIGNED")
_F64_OUT = _ndpointer_or_null(np.float64, "C_CONTIGUOUS,ALIGNED,WRITEABLE")
_I32_OUT = _ndpointer_or_null(np.int32, "C_CONTIGUOUS,ALIGNED,WRITEABLE")
_SIZE_P = POINTER(c_size_t)
_INT_P = POINTER(c_int)
_HANDLE_OUT = POINTER(c_void_p)  # tp_x** of a create: the new handle's address

# ---- opaque handles ---------------------------------------------------------------------------


class _Handle:
    """Base of the owners of one type of opaque C handle (``tp_x_create`` / ``tp_x_free``).

    A subclass per C type names it (``c_type``) and frees it (``_free``). As an argtype the
    class passes only its own open instances, as their pointer (``from_param``): anything else
    raises TypeError naming the expected and the given type, a closed handle ValueError.
    ``close()`` frees once and is idempotent; the handle is a context manager and closes on
    garbage collection.
    """

    c_type: ClassVar[str] = "void"

    def __init__(self, pointer):
        if not isinstance(pointer, c_void_p):
            pointer = c_void_p(pointer)
        if not pointer:
            raise ValueError(f"{type(self).__name__}: NULL handle")
        self._pointer: Optional[c_void_p] = pointer

    @classmethod
    def from_param(cls, obj) -> c_void_p:
        if not isinstance(obj, cls):
            raise TypeError(f"expected {cls.__name__} ({cls.c_type}*), got {type(obj).__name__}")
        if obj.closed:
            raise ValueError(f"{type(obj).__name__} is closed")
        return obj._pointer

    @property
    def closed(self) -> bool:
        return getattr(self, "_pointer", None) is None

    def _free(self) -> None:
        """Frees the C object (the handle is still open while this runs)."""
        raise NotImplementedError

    def close(self) -> None:
        if self.closed:
            return
        try:
            self._free()
        finally:
            self._pointer = None

    def __enter__(self):
        if self.closed:
            raise ValueError(f"{type(self).__name__} is closed")
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may be gone already
            pass

    def __repr__(self) -> str:
        state = "closed" if self.closed else hex(self._pointer.value)
        return f"<{type(self).__name__} {state}>"


class TpScene(_Handle):
    """``tp_scene*``; owned by :class:`tetherplan.Scene`."""

    c_type = "tp_scene"

    def _free(self) -> None:
        tp_scene_free(self)


class TpPath(_Handle):
    """``tp_path*``; owned by :class:`tetherplan.Path`."""

    c_type = "tp_path"

    def _free(self) -> None:
        tp_path_free(self)


class TpTrajectory(_Handle):
    """``tp_trajectory*``; owned by :class:`tetherplan.Trajectory`."""

    c_type = "tp_trajectory"

    def _free(self) -> None:
        tp_trajectory_free(self)


class TpSync(_Handle):
    """``tp_sync*``; owned by :class:`tetherplan.Sync`."""

    c_type = "tp_sync"

    def _free(self) -> None:
        tp_sync_free(self)


class TpMpc(_Handle):
    """``tp_mpc*``; owned by :class:`tetherplan.Mpc`."""

    c_type = "tp_mpc"

    def _free(self) -> None:
        tp_mpc_free(self)


class TpFlight(_Handle):
    """``tp_flight*``; owned by :class:`tetherplan.Flight`."""

    c_type = "tp_flight"

    def _free(self) -> None:
        tp_flight_free(self)


class TpCancel(_Handle):
    """``tp_cancel*``; owned by :class:`tetherplan.CancelToken`."""

    c_type = "tp_cancel"

    def _free(self) -> None:
        tp_cancel_free(self)


# ---- the C functions --------------------------------------------------------------------------

#: restype of a function returning a ``tp_status``: c_int, checked by :func:`_check_status`.
_STATUS = "tp_status"


def _check_status(result, func, args):
    """errcheck of every status-returning function: raise on anything but TP_OK."""
    if result != Status.TP_OK:
        raise error_for(result, last_error() or f"{func.__name__} failed without a message")
    return result


def _func(name: str, restype, argtypes: list):
    """The library's function ``name`` with its restype (or :data:`_STATUS`) and argtypes."""
    try:
        func = getattr(_lib, name)
    except AttributeError as error:
        raise ImportError(
            f"{LIBRARY_PATH} has no symbol {name}: it is older than these bindings "
            f"({__version__}); rebuild the tetherplan target") from error
    func.argtypes = argtypes
    if restype is _STATUS:
        func.restype = c_int
        func.errcheck = _check_status
    else:
        func.restype = restype
    handles = [(index, argtype) for index, argtype in enumerate(argtypes)
               if isinstance(argtype, type) and issubclass(argtype, _Handle)]
    return _raising_handle_errors(func, handles) if handles else func


def _raising_handle_errors(func, handles: list):
    """``func`` raising the TypeError / ValueError of a refused handle argument itself, naming
    the function and argument (ctypes would wrap it in ``ctypes.ArgumentError``). Other
    argument errors pass unchanged; the ctypes function is ``__wrapped__``."""

    @functools.wraps(func)
    def call(*args):
        try:
            return func(*args)
        except ctypes.ArgumentError as error:
            for index, handle_type in handles:
                if index < len(args):
                    try:
                        handle_type.from_param(args[index])
                    except (TypeError, ValueError) as refused:
                        raise type(refused)(
                            f"{func.__name__} argument {index + 1}: {refused}") from error
            raise

    return call


def check_version(runtime: str) -> None:
    """Raises ImportError unless ``runtime`` (the loaded library's version) is ``__version__``:
    these bindings mirror the header of exactly their own version."""
    if runtime != __version__:
        raise ImportError(
            f"{LIBRARY_PATH} is libtetherplan {runtime}, but these bindings are {__version__}: "
            f"build the tetherplan target of this source tree or point {ENV_VAR} at a "
            f"libtetherplan {__version__}")


# The library and its version, checked before anything else is declared.
tp_version = _func("tp_version", c_char_p, [])
check_version(tp_version().decode("ascii"))
tp_version_number = _func("tp_version_number", c_int, [])
tp_last_error = _func("tp_last_error", c_char_p, [])
tp_status_string = _func("tp_status_string", c_char_p, [c_int])

# Cancellation.
tp_cancel_create = _func("tp_cancel_create", _STATUS, [_HANDLE_OUT])
tp_cancel_request = _func("tp_cancel_request", _STATUS, [TpCancel])
tp_cancel_reset = _func("tp_cancel_reset", _STATUS, [TpCancel])
tp_cancel_free = _func("tp_cancel_free", None, [TpCancel])

# Rope, formation state, V body.
tp_catenary_solve = _func("tp_catenary_solve", _STATUS,
                          [_F64_IN, _F64_IN, c_double, POINTER(TpCatenary)])
tp_rope_points = _func("tp_rope_points", _STATUS,
                       [_F64_IN, _F64_IN, c_double, c_size_t, _F64_OUT, c_size_t, _SIZE_P])
tp_formation_compose = _func("tp_formation_compose", _STATUS, [_F64_IN, _F64_IN, _F64_OUT])
tp_formation_decompose = _func("tp_formation_decompose", _STATUS, [_F64_IN, _F64_OUT, _F64_OUT])
tp_formation_check_limits = _func("tp_formation_check_limits", _STATUS,
                                  [POINTER(TpFormationLimits), c_double, _F64_IN, _INT_P])
tp_body_options_init = _func("tp_body_options_init", _STATUS, [POINTER(TpBodyOptions), c_uint])
tp_body_mesh = _func("tp_body_mesh", _STATUS,
                     [_F64_IN, c_double, POINTER(TpBodyOptions),
                      _F64_OUT, c_size_t, _SIZE_P, _I32_OUT, c_size_t, _SIZE_P])

# Scenes and state validity.
tp_scene_load = _func("tp_scene_load", _STATUS, [_HANDLE_OUT, c_char_p])
tp_load_options_init = _func("tp_load_options_init", _STATUS, [POINTER(TpLoadOptions), c_uint])
tp_scene_load_with_options = _func("tp_scene_load_with_options", _STATUS,
                                   [_HANDLE_OUT, c_char_p, POINTER(TpLoadOptions)])
tp_scene_load_with_overrides = _func(
    "tp_scene_load_with_overrides", _STATUS,
    [_HANDLE_OUT, c_char_p, POINTER(TpLoadOptions), POINTER(c_char_p), POINTER(c_char_p),
     c_size_t])
tp_scene_free = _func("tp_scene_free", None, [TpScene])
tp_state_rule_string = _func("tp_state_rule_string", c_char_p, [c_int])
tp_state_rule_name = _func("tp_state_rule_name", c_char_p, [c_int])
tp_scene_check = _func("tp_scene_check", _STATUS, [TpScene, _F64_IN, _INT_P])
tp_scene_check_many = _func("tp_scene_check_many", _STATUS, [TpScene, _F64_IN, c_size_t, _I32_OUT])
tp_scene_get_info = _func("tp_scene_get_info", _STATUS, [TpScene, POINTER(TpSceneInfo)])
tp_scene_name = _func("tp_scene_name", _STATUS, [TpScene, c_char_p, c_size_t, _SIZE_P])
tp_scene_obstacle_mesh = _func("tp_scene_obstacle_mesh", _STATUS,
                               [TpScene, c_size_t, _F64_OUT, c_size_t, _SIZE_P,
                                _I32_OUT, c_size_t, _SIZE_P])
tp_scene_obstacle_file = _func("tp_scene_obstacle_file", _STATUS,
                               [TpScene, c_size_t, c_char_p, c_size_t, _SIZE_P])
tp_scene_obstacle_report = _func("tp_scene_obstacle_report", _STATUS,
                                 [TpScene, c_size_t, POINTER(TpObstacleReport)])

# Planning.
tp_plan_options_init = _func("tp_plan_options_init", _STATUS, [POINTER(TpPlanOptions), c_uint])
tp_scene_plan_options = _func("tp_scene_plan_options", _STATUS,
                              [TpScene, POINTER(TpPlanOptions)])
tp_plan_status_string = _func("tp_plan_status_string", c_char_p, [c_int])
tp_plan = _func("tp_plan", _STATUS, [TpScene, POINTER(TpPlanOptions), _HANDLE_OUT])
tp_plan_with_budget = _func("tp_plan_with_budget", _STATUS,
                            [TpScene, POINTER(TpPlanOptions), c_longlong, _HANDLE_OUT])
tp_path_free = _func("tp_path_free", None, [TpPath])
tp_path_from_formation = _func("tp_path_from_formation", _STATUS,
                               [TpScene, _F64_IN, c_size_t, c_double, _HANDLE_OUT])
tp_path_outcome = _func("tp_path_outcome", _STATUS, [TpPath, _INT_P, _INT_P])
tp_path_stats = _func("tp_path_stats", _STATUS, [TpPath, POINTER(TpPlanStats)])
tp_path_seed = _func("tp_path_seed", _STATUS, [TpPath, POINTER(c_uint32)])
tp_path_formation = _func("tp_path_formation", _STATUS, [TpPath, _F64_OUT, c_size_t, _SIZE_P])
tp_path_uav = _func("tp_path_uav", _STATUS, [TpPath, c_int, _F64_OUT, c_size_t, _SIZE_P])
tp_path_save_json = _func("tp_path_save_json", _STATUS, [TpPath, c_char_p])
tp_path_provenance_get = _func("tp_path_provenance_get", _STATUS,
                               [TpPath, POINTER(TpPathProvenance)])

# Trajectories and synchronized execution.
tp_trajectory_create = _func("tp_trajectory_create", _STATUS,
                             [_HANDLE_OUT, _F64_IN, c_size_t, _F64_IN])
tp_trajectory_free = _func("tp_trajectory_free", None, [TpTrajectory])
tp_trajectory_duration = _func("tp_trajectory_duration", _STATUS,
                               [TpTrajectory, POINTER(c_double)])
tp_trajectory_evaluate = _func("tp_trajectory_evaluate", _STATUS,
                               [TpTrajectory, _F64_IN, c_size_t, c_int, _F64_OUT])
tp_trajectory_durations = _func("tp_trajectory_durations", _STATUS,
                                [TpTrajectory, _F64_OUT, c_size_t, _SIZE_P])
tp_trajectory_pieces = _func("tp_trajectory_pieces", _STATUS,
                             [TpTrajectory, _F64_OUT, c_size_t, _SIZE_P])
tp_trajectory_pair_create = _func("tp_trajectory_pair_create", _STATUS,
                                  [_HANDLE_OUT, _HANDLE_OUT, _F64_IN, _F64_IN, c_size_t,
                                   c_double, c_double])
tp_sync_create = _func("tp_sync_create", _STATUS,
                       [_HANDLE_OUT, TpTrajectory, TpTrajectory, c_double])
tp_sync_free = _func("tp_sync_free", None, [TpSync])
tp_sync_lookup = _func("tp_sync_lookup", _STATUS,
                       [TpSync, _F64_IN, POINTER(c_double), _F64_OUT, _INT_P])

# Model predictive control.
tp_mpc_options_init = _func("tp_mpc_options_init", _STATUS, [POINTER(TpMpcOptions), c_uint])
tp_mpc_create = _func("tp_mpc_create", _STATUS, [_HANDLE_OUT, POINTER(TpMpcOptions)])
tp_mpc_free = _func("tp_mpc_free", None, [TpMpc])
tp_mpc_solve = _func("tp_mpc_solve", _STATUS,
                     [TpMpc, _F64_IN, _F64_IN, _F64_IN, POINTER(TpMpcSolution)])
tp_mpc_reset = _func("tp_mpc_reset", _STATUS, [TpMpc])

# Flying a plan.
tp_scene_with_margin = _func("tp_scene_with_margin", _STATUS, [TpScene, c_double, _HANDLE_OUT])
tp_fly_options_init = _func("tp_fly_options_init", _STATUS, [POINTER(TpFlyOptions), c_uint])
tp_scene_fly_options = _func("tp_scene_fly_options", _STATUS, [TpScene, POINTER(TpFlyOptions)])
tp_fly_options_default_disturbance = _func("tp_fly_options_default_disturbance", _STATUS,
                                           [POINTER(TpFlyOptions)])
tp_fly = _func("tp_fly", _STATUS, [TpScene, TpPath, POINTER(TpFlyOptions), _HANDLE_OUT])
tp_fly_plan = _func("tp_fly_plan", _STATUS, [TpScene, POINTER(TpPlanOptions),
                                             POINTER(TpFlyOptions), _HANDLE_OUT, _HANDLE_OUT])
tp_flight_free = _func("tp_flight_free", None, [TpFlight])
tp_flight_summary_get = _func("tp_flight_summary_get", _STATUS,
                              [TpFlight, POINTER(TpFlightSummary)])
tp_flight_problem = _func("tp_flight_problem", _STATUS, [TpFlight, c_char_p, c_size_t, _SIZE_P])
tp_flight_trajectory = _func("tp_flight_trajectory", _STATUS, [TpFlight, c_int, _HANDLE_OUT])
tp_flight_log_header = _func("tp_flight_log_header", c_char_p, [])
tp_flight_log = _func("tp_flight_log", _STATUS, [TpFlight, _F64_OUT, c_size_t, _SIZE_P, _SIZE_P])
tp_flight_write_csv = _func("tp_flight_write_csv", _STATUS, [TpFlight, c_char_p, c_char_p])
tp_flight_rope_summary_get = _func("tp_flight_rope_summary_get", _STATUS,
                                   [TpFlight, POINTER(TpFlightRopeSummary)])
tp_flight_rope_log_header = _func("tp_flight_rope_log_header", c_char_p, [])
tp_flight_rope_log = _func("tp_flight_rope_log", _STATUS,
                           [TpFlight, _F64_OUT, c_size_t, _SIZE_P, _SIZE_P])
tp_flight_rope_nodes = _func("tp_flight_rope_nodes", _STATUS,
                             [TpFlight, _F64_OUT, c_size_t, _SIZE_P, _SIZE_P])
tp_flight_write_rope_csv = _func("tp_flight_write_rope_csv", _STATUS, [TpFlight, c_char_p])
tp_flight_certification_get = _func("tp_flight_certification_get", _STATUS,
                                    [TpFlight, POINTER(TpFlightCertification)])
tp_flight_certification_problem = _func("tp_flight_certification_problem", _STATUS,
                                        [TpFlight, c_char_p, c_size_t, _SIZE_P])

# Introspection.
tp_struct_layout = _func("tp_struct_layout", _STATUS, [c_char_p, c_char_p, _SIZE_P, _SIZE_P])


def last_error() -> str:
    """This thread's ``tp_last_error()`` as text."""
    return tp_last_error().decode("utf-8", errors="replace")


def version() -> str:
    """The runtime library's version string, "MAJOR.MINOR.PATCH"."""
    return tp_version().decode("ascii")


# ---- argument helpers -------------------------------------------------------------------------


def as_float64(value, shape: tuple, name: str) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``shape`` (−1 = any length).

    Lists and integer/float arrays are converted; other dtypes (complex, str, object, bool) raise
    TypeError and wrong shapes ValueError, both naming the argument. Values are not checked
    here: NaN and inf are the library's to reject.
    """
    if isinstance(value, np.ndarray):
        if value.dtype != np.float64 and value.dtype.kind not in "iuf":
            raise TypeError(f"{name} must hold real numbers (float64), got dtype {value.dtype}")
        array = value
    else:
        try:
            array = np.asarray(value)
        except (TypeError, ValueError) as error:
            raise ValueError(
                f"{name} must be an array of shape {_shape_text(shape)}: {error}") from error
        if array.dtype.kind not in "iuf":
            raise TypeError(
                f"{name} must hold real numbers, got {type(value).__name__} of dtype {array.dtype}")
    if array.ndim != len(shape) or any(
            want not in (-1, got) for want, got in zip(shape, array.shape, strict=True)):
        raise ValueError(
            f"{name} must have shape {_shape_text(shape)}, got {tuple(array.shape)}")
    return np.ascontiguousarray(array, dtype=np.float64)


def _shape_text(shape: tuple) -> str:
    inner = ", ".join("n" if size == -1 else str(size) for size in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"


def as_double(value, name: str) -> float:
    """A real scalar as a Python float (NaN/inf pass through to the library)."""
    if isinstance(value, (bool, np.bool_, str, bytes)):  # float("1") would accept text
        raise TypeError(f"{name} must be a real number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r}") from None


def as_count(value, name: str, bits: int = 64, signed: bool = False) -> int:
    """An integer that fits a C size_t (or int with signed=True); raises TypeError/ValueError."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    try:
        number = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {value!r}") from None
    low, high = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed else (0, (1 << bits) - 1)
    if not low <= number <= high:
        raise ValueError(f"{name} = {number} is out of range [{low}, {high}]")
    return number


def empty_float64(*shape: int) -> np.ndarray:
    return np.empty(shape, dtype=np.float64)


def body_options(**fields) -> TpBodyOptions:
    """A ``tp_body_options`` filled by ``tp_body_options_init`` (defaults of
    TP_BODY_OPTIONS_VERSION), with the given fields overridden (lengths in m)."""
    options = TpBodyOptions()
    tp_body_options_init(byref(options), TP_BODY_OPTIONS_VERSION)
    for key, value in fields.items():
        if key == "directions":
            options.directions = as_count(value, key, bits=8 * ctypes.sizeof(c_int), signed=True)
        elif key in ("uav_radius", "horizontal_offset", "thickness", "vertical_margin"):
            setattr(options, key, as_double(value, key))
        else:
            raise TypeError(f"unknown body option {key!r}")
    return options


def load_options(checker: Optional[str] = None, **caps) -> TpLoadOptions:
    """A ``tp_load_options`` filled by ``tp_load_options_init`` (the defaults of
    TP_LOAD_OPTIONS_VERSION), with the given caps overridden: max_file_bytes, max_obstacles,
    max_scene_triangles, max_mesh_file_bytes (non-negative integers); ``checker`` ("sat" or
    "fcl", see :data:`CHECKERS`) overrides the scenario's narrowphase."""
    options = TpLoadOptions()
    tp_load_options_init(byref(options), TP_LOAD_OPTIONS_VERSION)
    if checker is not None:
        if checker not in CHECKERS:
            raise ValueError(f"checker must be one of {', '.join(CHECKERS)}, got {checker!r}")
        options.checker = CHECKERS[checker]
    for key, value in caps.items():
        if key not in LOAD_CAPS:
            raise TypeError(f"unknown load option {key!r} (one of {', '.join(LOAD_CAPS)})")
        setattr(options, key, as_count(value, key, bits=8 * getattr(TpLoadOptions, key).size))
    return options


#: The fields of ``tp_load_options`` that are caps (all but ``version`` and ``checker``).
LOAD_CAPS = tuple(name for name, _ in TpLoadOptions._fields_ if name not in ("version", "checker"))


def query_sizes(call: Callable[[], object]) -> None:
    """Runs a capacity-0 call that must answer TP_ERR_BUFFER_TOO_SMALL (the size query); any
    other error propagates. Succeeding is accepted too (nothing was needed)."""
    try:
        call()
    except BufferTooSmallError:
        pass


# ---- the buffer protocol: a size query (capacity 0), then the call with the buffers ----------


def read_text(call: Callable[[Optional[ctypes.Array], int, object], object]) -> str:
    """The NUL-terminated text of ``call(buffer, capacity, byref(required))``."""
    required = c_size_t()
    query_sizes(lambda: call(None, 0, byref(required)))
    buffer = create_string_buffer(required.value)
    call(buffer, required.value, byref(required))
    return buffer.value.decode("utf-8")


def read_rows(call: Callable[[Optional[np.ndarray], int, object], object],
              *row_shape: int) -> np.ndarray:
    """The float64 array (count, *row_shape) of ``call(out, capacity, byref(count))``."""
    count = c_size_t()
    query_sizes(lambda: call(None, 0, byref(count)))
    out = empty_float64(count.value, *row_shape)
    call(out, count.value, byref(count))
    return out


def read_mesh(name: str, call: Callable[..., object]) -> tuple:
    """``(vertices (V, 3) float64, triangles (T, 3) int32)`` of ``call(vertices, vertex_capacity,
    byref(vertex_count), triangles, triangle_capacity, byref(triangle_count))``, the C function
    ``name``'s mesh protocol."""
    vertex_count, triangle_count = c_size_t(0), c_size_t(0)
    query_sizes(lambda: call(None, 0, byref(vertex_count), None, 0, byref(triangle_count)))
    vertices = empty_float64(vertex_count.value, 3)
    triangles = np.empty((triangle_count.value, 3), dtype=np.int32)
    call(vertices, len(vertices), byref(vertex_count), triangles, len(triangles),
         byref(triangle_count))
    if vertex_count.value != len(vertices) or triangle_count.value != len(triangles):
        raise error_for(
            Status.TP_ERR_INTERNAL,
            f"{name}: sizes changed between calls ({len(vertices)} -> {vertex_count.value} "
            f"vertices, {len(triangles)} -> {triangle_count.value} triangles)")
    return vertices, triangles
