"""Rope, formation-state and V-body geometry (metres, radians).

A formation state is ``[x, y, z, yaw, d, theta]``: the centre between the UAVs (m), the heading
of the line from UAV2 to UAV1 (rad), their distance (m) and the elevation of that line (rad,
positive when UAV1 is higher). ``p1 = c + h``, ``p2 = c − h`` with
``h = (d/2)(cos θ cos ψ, cos θ sin ψ, sin θ)``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from ctypes import byref, c_int, c_size_t
from typing import Tuple

import numpy as np

from . import lowlevel as _ll

__all__ = [
    "Catenary",
    "body_mesh",
    "catenary",
    "check_limits",
    "compose",
    "decompose",
    "rope_lowest_point",
    "rope_points",
]


def compose(p1, p2) -> np.ndarray:
    """The formation state ``[x, y, z, yaw, d, theta]`` (m, rad) of UAV positions p1, p2 (m).

    yaw = atan2(y1 − y2, x1 − x2) in (−π, π], d = |p1 − p2|, theta = asin((z1 − z2)/d).
    Raises TetherplanError (TP_ERR_INVALID_ARGUMENT) if a coordinate is not finite or p1 == p2.
    """
    p1 = _ll.as_float64(p1, (3,), "p1")
    p2 = _ll.as_float64(p2, (3,), "p2")
    state = _ll.empty_float64(6)
    _ll.tp_formation_compose(p1, p2, state)
    return state


def decompose(state) -> Tuple[np.ndarray, np.ndarray]:
    """The UAV positions ``(p1, p2)`` (m) of a formation state ``[x, y, z, yaw, d, theta]``."""
    state = _ll.as_float64(state, (6,), "state")
    p1, p2 = _ll.empty_float64(3), _ll.empty_float64(3)
    _ll.tp_formation_decompose(state, p1, p2)
    return p1, p2


@dataclasses.dataclass(frozen=True, eq=False)
class Catenary:
    """A rope hanging between p1 and p2. In the vertical plane through the mounts, with u the
    horizontal coordinate from p1 (0) to p2 (``horizontal_span``) along ``direction``, the rope
    height is ``a·cosh((u − b)/a) + c`` (all m). For vertically aligned mounts ``vertical`` is
    True and a = 0."""

    a: float
    b: float
    c: float
    horizontal_span: float  #: m
    direction: np.ndarray  #: unit horizontal direction from p1 to p2
    lowest_point: np.ndarray  #: m; the vertex if inside the span, else the lower mount
    sag: float  #: largest vertical chord-to-rope distance, m
    vertical: bool

    def __getitem__(self, key: str):
        """Dict-style access: ``cat['sag']``."""
        return getattr(self, key)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _solve(p1, p2, length) -> _ll.TpCatenary:
    p1 = _ll.as_float64(p1, (3,), "p1")
    p2 = _ll.as_float64(p2, (3,), "p2")
    out = _ll.TpCatenary()
    _ll.tp_catenary_solve(p1, p2, _ll.as_double(length, "length"), byref(out))
    return out


def catenary(p1, p2, length) -> Catenary:
    """The catenary of a rope of ``length`` (m) between mounts p1 and p2 (m).

    Raises TetherplanError: TP_ERR_TAUT_ROPE when |p1 − p2| ≥ length, TP_ERR_INVALID_ARGUMENT
    for non-finite values or length ≤ 0.
    """
    out = _solve(p1, p2, length)
    return Catenary(
        a=out.a,
        b=out.b,
        c=out.c,
        horizontal_span=out.horizontal_span,
        direction=np.array(out.direction[:], dtype=np.float64),
        lowest_point=np.array(out.lowest_point[:], dtype=np.float64),
        sag=out.sag,
        vertical=bool(out.vertical),
    )


def rope_lowest_point(p1, p2, length) -> np.ndarray:
    """The lowest point (m) of a rope of ``length`` (m) between p1 and p2: the catenary's vertex
    if it lies within the span, else the lower mount."""
    return np.array(_solve(p1, p2, length).lowest_point[:], dtype=np.float64)


def rope_points(p1, p2, length, n: int = 100) -> np.ndarray:
    """``n`` ≥ 2 points (m), shape (n, 3), equally spaced in arc length along a rope of
    ``length`` (m) from p1 to p2; the first and last are exactly p1 and p2.

    Raises TetherplanError: TP_ERR_INVALID_ARGUMENT for n < 2, non-finite values or
    length ≤ 0; TP_ERR_TAUT_ROPE when |p1 − p2| ≥ length.
    """
    p1 = _ll.as_float64(p1, (3,), "p1")
    p2 = _ll.as_float64(p2, (3,), "p2")
    length = _ll.as_double(length, "length")
    n = _ll.as_count(n, "n")
    # n ≥ 2 is the library's rule (it reports n = 0 or 1); avoid allocating for those.
    points = _ll.empty_float64(max(n, 2), 3)
    required = c_size_t(0)
    _ll.tp_rope_points(p1, p2, length, n, points, n, byref(required))
    return points


#: tp_limit_rule values → the names returned by check_limits.
LIMIT_RULES = {rule.value: rule.rule_name for rule in _ll.LimitRule}


def check_limits(state, rope_length, distance=(0.3, 1.0),
                 theta=(-math.pi / 3, math.pi / 3)) -> str:
    """Which formation rule ``state`` breaks: ``'ok'``, ``'non_finite'``,
    ``'distance_below_min'``, ``'distance_above_max'``, ``'theta_below_min'`` or
    ``'theta_above_max'`` (the first that applies, in that order).

    ``distance = (min, max)`` in m with 0 < min ≤ max < rope_length (m); ``theta =
    (min, max)`` in rad within (−π/2, π/2). Invalid limits raise TetherplanError
    (TP_ERR_INVALID_ARGUMENT); a broken rule is an answer, not an error.
    """
    state = _ll.as_float64(state, (6,), "state")
    d_min, d_max = _pair(distance, "distance")
    t_min, t_max = _pair(theta, "theta")
    limits = _ll.TpFormationLimits(d_min, d_max, t_min, t_max)
    rule = c_int(-1)
    _ll.tp_formation_check_limits(byref(limits), _ll.as_double(rope_length, "rope_length"),
                                  state, byref(rule))
    try:
        return LIMIT_RULES[rule.value]
    except KeyError:
        raise _ll.error_for(
            _ll.Status.TP_ERR_INTERNAL,
            f"tp_formation_check_limits: unknown tp_limit_rule {rule.value}") from None


def _pair(value, name: str) -> Tuple[float, float]:
    pair = _ll.as_float64(value, (2,), name)
    return float(pair[0]), float(pair[1])


def body_mesh(state, length, uav_radius=0.08, horizontal_offset=0.05, thickness=0.1,
              vertical_margin=0.03, directions=24) -> Tuple[np.ndarray, np.ndarray]:
    """The closed, outward-oriented, convex V body of ``state`` for a rope of ``length`` (m).

    It encloses a sphere of ``uav_radius`` (m) around each UAV, the mounts pushed outward by
    ``horizontal_offset`` (m) and the rope swept down by ``vertical_margin`` (m), extruded by
    max(``thickness``, 2·uav_radius) (m) across the formation plane; ``directions`` (8..256) is
    the number K of support directions of the in-plane profile.

    Returns ``(vertices, triangles)``: float64 (2K, 3) world coordinates (m), vertices 0..K−1 on
    one face and K..2K−1 on the other, and int32 (4K − 4, 3) vertex indices.
    Raises TetherplanError: TP_ERR_TAUT_ROPE when d ≥ length, TP_ERR_INVALID_ARGUMENT for
    non-finite values or margins out of range.
    """
    state = _ll.as_float64(state, (6,), "state")
    length = _ll.as_double(length, "length")
    options = _ll.body_options(uav_radius=uav_radius, horizontal_offset=horizontal_offset,
                               thickness=thickness, vertical_margin=vertical_margin,
                               directions=directions)
    return _ll.read_mesh("tp_body_mesh", functools.partial(_ll.tp_body_mesh, state, length,
                                                           byref(options)))
