"""tetherplan: planning for two quadrotors carrying a rope slung between them.

A ctypes binding of libtetherplan's C ABI (see ``lowlevel``). Units are metres and radians; a
formation state is ``[x, y, z, yaw, d, theta]``. Failures raise :class:`TetherplanError` with
``.code`` (a ``tp_status``) and ``.message`` (the library's explanation).
"""

from ._version import __version__
from .cancel import Cancelled, CancelToken
from .flight import Flight, Mpc, Sync, Trajectory, plan_and_fly, simulate, trajectory_pair
from .geometry import (
    body_mesh,
    catenary,
    check_limits,
    compose,
    decompose,
    rope_lowest_point,
    rope_points,
)
from .lowlevel import TetherplanError
from .lowlevel import version as _runtime_version
from .scene import Path, PlanStats, Scene, load_path_json


def version() -> str:
    """The version of the loaded libtetherplan, "MAJOR.MINOR.PATCH": ``__version__``, the
    version of these bindings (importing checks that they are the same)."""
    return _runtime_version()


__all__ = [
    "CancelToken",
    "Cancelled",
    "TetherplanError",
    "__version__",
    "body_mesh",
    "catenary",
    "check_limits",
    "compose",
    "decompose",
    "rope_lowest_point",
    "rope_points",
    "version",
    "Path",
    "PlanStats",
    "Scene",
    "load_path_json",
    "Flight",
    "Mpc",
    "Sync",
    "Trajectory",
    "plan_and_fly",
    "simulate",
    "trajectory_pair",
]
