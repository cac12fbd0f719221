"""Piecewise polynomial tables: a trajectory's pieces as rows ``[duration, x0..x7, y0..y7,
z0..z7]`` (:attr:`tetherplan.Trajectory.pieces`, the C ABI's tp_trajectory_pieces), evaluated,
re-expanded about a new origin, split, and stored in a flight directory's
``trajectory_pieces.csv``.

On piece k, starting at the sum of the earlier durations, each axis is Σ_i c_i τ^i in the local
time τ ∈ [0, duration] (s; c_i in m / s^i).
"""

from __future__ import annotations

import math
import pathlib
from typing import Sequence

import numpy as np

from ._files import read_csv_table

#: The file ``tetherplan fly`` writes beside trajectory.csv: every UAV's pieces at full precision.
PIECES_CSV = "trajectory_pieces.csv"
#: Coefficients per axis (degree 7) and axes (x, y, z).
ORDER, AXES = 8, 3
#: Doubles per row: the duration, then ORDER coefficients per axis.
COLUMNS = 1 + AXES * ORDER
AXIS_NAMES = ("x", "y", "z")


def coefficient_names(axes: Sequence[str] = AXIS_NAMES) -> list:
    """``["x^0", …, "x^7", "y^0", …]``: the uav_trajectories column names of ``axes``."""
    return [f"{axis}^{i}" for axis in axes for i in range(ORDER)]


def as_pieces(pieces) -> np.ndarray:
    """``pieces`` as a checked (P, 25) float64 array: P ≥ 1, finite, durations > 0."""
    pieces = np.asarray(pieces, dtype=np.float64)
    if pieces.ndim != 2 or pieces.shape[1] != COLUMNS or len(pieces) == 0:
        raise ValueError(f"pieces must be (P >= 1, {COLUMNS}), got shape {pieces.shape}")
    if not np.isfinite(pieces).all():
        raise ValueError("pieces hold a value that is not finite")
    if not (pieces[:, 0] > 0).all():
        bad = int(np.argmin(pieces[:, 0] > 0))
        raise ValueError(f"piece {bad} has duration {pieces[bad, 0]!r}, not > 0")
    return pieces


def coefficients(pieces) -> np.ndarray:
    """The (P, 3, 8) coefficients of ``pieces``: [k, axis, i] multiplies τ^i."""
    return np.asarray(pieces)[:, 1:].reshape(-1, AXES, ORDER)


def _derivative_factors(derivative: int) -> np.ndarray:
    """i (i−1) … (i−d+1) for i = 0..7: the factor of c_i in the d-th derivative's τ^(i−d)."""
    i = np.arange(ORDER)
    return np.array([math.perm(k, derivative) for k in i], dtype=np.float64)


def horner(c: np.ndarray, tau, derivative: int = 0) -> np.ndarray:
    """Derivative ``derivative`` (0..7) of Σ_i c[..., i] τ^i at ``tau`` by Horner's rule (c's
    last axis holds the 8 coefficients; c and tau broadcast), in c's floating-point type
    (float32 coefficients evaluate as the Crazyflie firmware does)."""
    if not 0 <= derivative < ORDER:
        raise ValueError(f"derivative must be within 0..{ORDER - 1}, got {derivative}")
    c = np.asarray(c)
    dtype = c.dtype if c.dtype == np.float32 else np.float64
    d = (_derivative_factors(derivative) * c).astype(dtype)
    tau = np.asarray(tau, dtype=dtype)
    value = np.zeros(np.broadcast_shapes(d.shape[:-1], tau.shape), dtype=dtype)
    for i in range(ORDER - 1, derivative - 1, -1):
        value = value * tau + d[..., i]
    return value


def evaluate(pieces, times, derivative: int = 0) -> np.ndarray:
    """Derivative ``derivative`` at global ``times`` (N,), clamped to [0, total duration], into
    (N, 3); at an interior knot the later piece is used (as tp_trajectory_evaluate)."""
    pieces = as_pieces(pieces)
    starts = np.concatenate([[0.0], np.cumsum(pieces[:, 0])[:-1]])
    times = np.clip(np.asarray(times, dtype=np.float64), 0.0, starts[-1] + pieces[-1, 0])
    k = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(pieces) - 1)
    tau = np.minimum(times - starts[k], pieces[k, 0])
    return horner(coefficients(pieces)[k], tau[:, None], derivative)


def shifted(c: np.ndarray, s: float) -> np.ndarray:
    """The coefficients of τ' ↦ p(s + τ'), p's coefficients on c's last axis: the exact
    re-expansion q_j = Σ_{i≥j} binom(i, j) c_i s^(i−j)."""
    c = np.asarray(c, dtype=np.float64)
    q = np.zeros_like(c)
    for j in range(ORDER):
        for i in range(j, ORDER):
            q[..., j] += math.comb(i, j) * c[..., i] * s ** (i - j)
    return q


def split(pieces, max_duration_s: float) -> np.ndarray:
    """``pieces`` with every piece longer than ``max_duration_s`` cut into the fewest equal
    parts that are not, each re-expanded about its own start (the positions do not change)."""
    pieces = as_pieces(pieces)
    if not (math.isfinite(max_duration_s) and max_duration_s > 0):
        raise ValueError(f"the longest piece duration must be finite and > 0, got "
                         f"{max_duration_s!r} s")
    rows = []
    for row in pieces:
        parts = max(1, math.ceil(row[0] / max_duration_s))
        length = row[0] / parts
        c = row[1:].reshape(AXES, ORDER)
        for part in range(parts):
            rows.append(np.concatenate([[length], shifted(c, part * length).ravel()]))
    return np.array(rows)


def save_csv(path, trajectories: Sequence) -> None:
    """Writes the pieces of every UAV (``trajectories[j]`` is UAV j+1's (P, 25) table) as CSV:
    header ``uav,duration,x^0,…,z^7``, one row per piece, 17 significant digits (exact). The
    file is written as is: put it in an ``_files.OutputDirectory`` for an atomic set."""
    lines = [",".join(["uav", "duration", *coefficient_names()])]
    for uav, pieces in enumerate(trajectories, start=1):
        for row in as_pieces(pieces):
            lines.append(",".join([str(uav), *(repr(float(v)) for v in row)]))
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


def load_csv(path) -> list:
    """The per-UAV (P, 25) tables of a :func:`save_csv` file, UAV 1 first.
    :raises ValueError: naming the file when it is malformed."""
    path = pathlib.Path(path)
    table = read_csv_table(path, ["uav", "duration", *coefficient_names()],
                           "trajectory pieces file")
    if table.shape[1:] != (1 + COLUMNS,) or len(table) == 0:
        raise ValueError(f"{path}: expected rows of {1 + COLUMNS} values, got {table.shape}")
    uavs = table[:, 0]
    if not np.isin(uavs, (1, 2)).all() or set(uavs) != {1.0, 2.0}:
        raise ValueError(f"{path}: the uav column must hold 1 and 2, got {sorted(set(uavs))}")
    try:
        return [as_pieces(table[uavs == uav, 1:]) for uav in (1, 2)]
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


__all__ = ["AXES", "COLUMNS", "ORDER", "PIECES_CSV", "as_pieces", "coefficient_names",
           "coefficients", "evaluate", "horner", "load_csv", "save_csv", "shifted", "split"]
