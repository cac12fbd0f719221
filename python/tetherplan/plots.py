"""Figures: scenes with formation paths, ropes and V bodies.

Figures are made without pyplot (:func:`new_figure`): no global figure list to close and no
interactive backend to look for; Agg draws them.
"""

from __future__ import annotations

import contextlib
import threading

import numpy as np

from .geometry import body_mesh, decompose, rope_points
from .lowlevel import TetherplanError

_preloader = None


def preload() -> None:
    """Starts importing the matplotlib modules :func:`new_figure` needs in a background thread,
    for a caller with something else to do meanwhile (a C call, which releases the GIL): about
    half a second of ``fly`` that then overlaps the flight. A failed import is left to the
    later one to report. :func:`finish_preload` waits for it."""
    global _preloader

    def work():
        with contextlib.suppress(Exception):
            import matplotlib.backends.backend_agg  # noqa: F401
            import matplotlib.figure  # noqa: F401
            import mpl_toolkits.mplot3d.art3d  # noqa: F401

    if _preloader is None:
        _preloader = threading.Thread(target=work, name="tetherplan-preload", daemon=True)
        _preloader.start()


def finish_preload() -> None:
    """Returns once the :func:`preload` thread, if any, has ended (before a fork)."""
    if _preloader is not None:
        _preloader.join()


def new_figure(figsize) -> "matplotlib.figure.Figure":  # noqa: F821
    """A matplotlib Figure of ``figsize`` (inches) with an Agg canvas, outside pyplot's state
    (nothing to close: it is freed with its last reference)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=figsize)
    FigureCanvasAgg(figure)
    return figure


def sample_indices(count: int, limit: int) -> np.ndarray:
    """At most ``limit`` indices into ``count`` samples, evenly spread, first and last
    included: a time series drawn with more points than pixels only costs time."""
    if count <= limit:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, limit).round().astype(int))


def _obstacle_polys(meshes, max_triangles=6000):
    polys = []
    for vertices, triangles in meshes:
        polys.extend(vertices[triangles])
    polys = np.asarray(polys) if polys else np.zeros((0, 3, 3))
    if len(polys) > max_triangles:
        polys = polys[:: int(np.ceil(len(polys) / max_triangles))]
    return polys


def snapshot_indices(formation, count=8):
    if len(formation) <= count:
        return list(range(len(formation)))
    return sorted(set(np.linspace(0, len(formation) - 1, count).round().astype(int)))


#: Colour and marker of an invalid start or goal.
INVALID_COLOUR, INVALID_MARKER = "red", "x"


def _mark_invalid(ax3, top, side, state, text):
    """A red cross at the formation centre of an invalid ``state`` in all three views, labelled
    ``text`` ("start invalid: collision")."""
    centre = np.asarray(state[:3], dtype=float)
    ax3.scatter(*centre, color=INVALID_COLOUR, marker=INVALID_MARKER, s=120, linewidths=2.5,
                zorder=10)
    ax3.text(*centre, f"  {text}", color=INVALID_COLOUR, fontsize=9, fontweight="bold")
    for ax, (i, j) in ((top, (0, 1)), (side, (0, 2))):
        ax.plot(centre[i], centre[j], INVALID_MARKER, color=INVALID_COLOUR, ms=12, mew=2.5,
                zorder=10)
        ax.annotate(text, (centre[i], centre[j]), xytext=(6, 6), textcoords="offset points",
                    color=INVALID_COLOUR, fontsize=9, fontweight="bold")


def scene_figure(scene, path_data=None, snapshots=8):
    """Three views (3-D, top, side) of the obstacles and, if given, the formation path: the
    centre line, both UAV paths, and the rope and V body at up to ``snapshots`` waypoints. An
    invalid start or goal is marked with a red cross and "start invalid: <rule>"."""
    from matplotlib.collections import PolyCollection
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    info = scene.info
    meshes = scene.obstacle_meshes()
    polys = _obstacle_polys(meshes)
    # A floor under the bounds would hide everything in the top view.
    above_floor = _obstacle_polys(
        [m for m in meshes if m[0][:, 2].max() > info.bounds_min[2] + 0.01])
    figure = new_figure((15, 5.5))
    ax3 = figure.add_subplot(1, 3, 1, projection="3d")
    top = figure.add_subplot(1, 3, 2)
    side = figure.add_subplot(1, 3, 3)
    if len(polys):
        ax3.add_collection3d(Poly3DCollection(polys, facecolor="0.6", edgecolor="0.45",
                                              linewidths=0.1, alpha=0.18))
        for ax, (i, j), shown in ((top, (0, 1), above_floor), (side, (0, 2), polys)):
            if not len(shown):
                continue
            flat = shown[:, :, [i, j]]
            ax.add_collection(PolyCollection(flat, facecolor="0.75", edgecolor="none",
                                             alpha=0.25))
    lo, hi = np.array(info.bounds_min[:]), np.array(info.bounds_max[:])
    ax3.set_xlim(lo[0], hi[0]), ax3.set_ylim(lo[1], hi[1]), ax3.set_zlim(lo[2], hi[2])
    top.set_xlim(lo[0], hi[0]), top.set_ylim(lo[1], hi[1])
    side.set_xlim(lo[0], hi[0]), side.set_ylim(lo[2], hi[2])

    states = [("start", np.array(info.start[:]), "tab:green"),
              ("goal", np.array(info.goal[:]), "tab:red")]
    formation = None
    if path_data is not None and len(path_data.get("formation", [])):
        formation = np.asarray(path_data["formation"])
        uav1, uav2 = np.asarray(path_data["uav1"]), np.asarray(path_data["uav2"])
        for points, label, colour in ((formation[:, :3], "centre", "k"),
                                      (uav1, "UAV1", "tab:blue"), (uav2, "UAV2", "tab:orange")):
            ax3.plot(*points.T, color=colour, lw=1.2, label=label)
            top.plot(points[:, 0], points[:, 1], color=colour, lw=1.2, label=label)
            side.plot(points[:, 0], points[:, 2], color=colour, lw=1.2, label=label)
        states += [(None, formation[i], "tab:purple")
                   for i in snapshot_indices(formation, snapshots)]

    length = info.rope_length
    for label, state, colour in states:
        rule = scene.rule(state) if label else "valid"
        if rule != "valid":
            _mark_invalid(ax3, top, side, state, f"{label} invalid: {rule}")
        try:
            p1, p2 = decompose(state)
            rope = rope_points(p1, p2, length, n=60)
            vertices, triangles = body_mesh(state, length, **scene.body_options)
        except TetherplanError:
            if rule == "valid":
                raise
            continue  # e.g. a taut rope: only the mark is drawn
        ax3.add_collection3d(Poly3DCollection(vertices[triangles], facecolor=colour,
                                              edgecolor="none", alpha=0.12))
        for ax, (i, j) in ((top, (0, 1)), (side, (0, 2))):
            ax.plot(rope[:, i], rope[:, j], color=colour, lw=1.0)
            ax.plot([p1[i], p2[i]], [p1[j], p2[j]], "o", color=colour, ms=3)
        ax3.plot(*rope.T, color=colour, lw=1.2)
        ax3.scatter(*np.array([p1, p2]).T, color=colour, s=8)
        if label and rule == "valid":  # an invalid one carries its mark's label instead
            ax3.text(*state[:3], label, color=colour, fontsize=8)

    title = f"{scene.name}"
    if path_data is not None:
        waypoints = len(path_data.get("formation", []))
        title += f" — {path_data.get('status', '')}, {waypoints} waypoints"
    ax3.set_title(title)
    ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
    top.set_title("top view (x, y)"), top.set_xlabel("x [m]"), top.set_ylabel("y [m]")
    side.set_title("side view (x, z)"), side.set_xlabel("x [m]"), side.set_ylabel("z [m]")
    for ax in (top, side):
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    if formation is not None:
        top.legend(loc="upper right", fontsize=8)
    figure.tight_layout()
    return figure
