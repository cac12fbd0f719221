#!/usr/bin/env python3
"""Issue-2 demo: the rope and the V body of a few formation states.

For each state (level, tilted 40°, nearly taut, slack, steep 60° where the lowest rope point is a
mount) the rope points and the body mesh come from the tetherplan package; the figure shows per
state the formation plane (body profile outline, rope, UAV discs, lowest point) and one 3-D view
of all bodies. The PNG is written atomically and its path printed.
"""

import argparse
import math
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

DEFAULT_OUT = REPO / "out" / "geometry.png"
UAV_RADIUS = 0.08  # m, the body_mesh default
COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:red", "tab:brown"]


def formation_states(rope_length):
    """(title, state [x, y, z, yaw, d, theta]); the centres lie on a 3 × 2 grid for the 3-D
    view."""
    L = rope_length
    cases = [
        ("level", 0.7 * L, 0.0, 0.0),
        ("tilted (θ = 40°)", 0.7 * L, math.radians(40), math.radians(15)),
        ("nearly taut (d = 0.98 L)", 0.98 * L, 0.0, math.radians(-10)),
        ("slack (d = 0.3 L)", 0.3 * L, 0.0, math.radians(25)),
        ("steep (θ = 60°)", 0.95 * L, math.radians(60), 0.0),
    ]
    spacing = 1.4 * L
    return [(title, np.array([(i % 3) * spacing, (i // 3) * spacing, 2.0, yaw, d, theta]))
            for i, (title, d, theta, yaw) in enumerate(cases)]


def in_plane(points, state):
    """(u, w) in the formation plane: u horizontal along the yaw from the centre, w = z − z_c."""
    e_u = np.array([math.cos(state[3]), math.sin(state[3]), 0.0])
    offset = np.atleast_2d(points) - state[:3]
    return np.column_stack([offset @ e_u, offset[:, 2]])


def compute(tetherplan, state, rope_length):
    p1, p2 = tetherplan.decompose(state)
    vertices, triangles = tetherplan.body_mesh(state, rope_length, uav_radius=UAV_RADIUS)
    k = len(vertices) // 2  # vertices 0..K−1: the profile on one face of the extrusion
    lowest = tetherplan.rope_lowest_point(p1, p2, rope_length)
    at_mount = next((name for name, p in (("UAV1", p1), ("UAV2", p2))
                     if np.allclose(lowest, p, atol=1e-12)), None)
    return dict(p1=p1, p2=p2, rope=tetherplan.rope_points(p1, p2, rope_length, 200),
                vertices=vertices, triangles=triangles, profile=in_plane(vertices[:k], state),
                lowest=lowest, lowest_at_mount=at_mount,
                sag=tetherplan.catenary(p1, p2, rope_length).sag)


def draw_plane(ax, title, state, geometry, colour, rope_length, limits):
    profile = geometry["profile"]
    ax.add_patch(Polygon(profile, closed=True, facecolor=matplotlib.colors.to_rgba(colour, 0.12),
                         edgecolor=colour, linewidth=1.8, label="V body profile"))
    rope = in_plane(geometry["rope"], state)
    ax.plot(rope[:, 0], rope[:, 1], color="black", linewidth=1.6, label="rope")
    for name, key in (("UAV1", "p1"), ("UAV2", "p2")):
        (u, w), = in_plane(geometry[key], state)
        ax.add_patch(Circle((u, w), UAV_RADIUS, facecolor="lightgrey", edgecolor="dimgrey",
                            linewidth=1.0, zorder=3))
        ax.text(u, w + 1.4 * UAV_RADIUS, name, ha="center", va="bottom", fontsize=8,
                color="dimgrey")
    (u, w), = in_plane(geometry["lowest"], state)
    ax.plot(u, w, marker="*", markersize=12, color="crimson", zorder=4, linestyle="none",
            label="lowest rope point")
    note = f"lowest point = {geometry['lowest_at_mount']} mount" if geometry["lowest_at_mount"] \
        else f"sag {geometry['sag']:.2f} m"
    d, theta = state[4], state[5]
    ax.set_title(f"{title}\nd = {d:.2f} m, θ = {math.degrees(theta):.0f}°, {note}",
                 fontsize=9.5)
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    ax.set_aspect("equal")
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_xlabel("u along heading [m]", fontsize=8)
    ax.set_ylabel("height above centre [m]", fontsize=8)
    ax.tick_params(labelsize=7)


def draw_3d(ax, states, geometries, rope_length):
    for (title, state), geometry, colour in zip(states, geometries, COLOURS, strict=False):
        faces = geometry["vertices"][geometry["triangles"]]
        ax.add_collection3d(Poly3DCollection(faces, facecolor=colour, alpha=0.18,
                                             edgecolor=colour, linewidth=0.25))
        rope = geometry["rope"]
        ax.plot(rope[:, 0], rope[:, 1], rope[:, 2], color="black", linewidth=1.3)
        uavs = np.array([geometry["p1"], geometry["p2"]])
        ax.scatter(uavs[:, 0], uavs[:, 1], uavs[:, 2], color="dimgrey", s=18, depthshade=False)
        ax.scatter(*geometry["lowest"], color="crimson", marker="*", s=60, depthshade=False)
        top = geometry["vertices"][:, 2].max()
        ax.text(state[0], state[1], top + 0.12, title.split(" (")[0], ha="center", fontsize=8,
                color=colour)
    everything = np.vstack([g["vertices"] for g in geometries])
    low, high = everything.min(axis=0) - 0.1, everything.max(axis=0) + 0.1
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2] + 0.2)
    ax.set_box_aspect(high - low + [0, 0, 0.2], zoom=1.25)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=24, azim=-58)
    ax.set_title(f"V bodies in the world frame (rope length {rope_length:.2f} m)", fontsize=10)


def plane_limits(states, geometries):
    points = np.vstack([g["profile"] for g in geometries])
    low, high = points.min(axis=0) - 0.08, points.max(axis=0) + 0.12
    return (low[0], high[0]), (low[1], high[1])


def figure(tetherplan, rope_length):
    states = formation_states(rope_length)
    geometries = [compute(tetherplan, state, rope_length) for _, state in states]
    steep = geometries[-1]
    if steep["lowest_at_mount"] is None:  # the demo's point: say so if it no longer holds
        print("plot_geometry: warning: the steep state's lowest point is not a mount",
              file=sys.stderr)
    fig = plt.figure(figsize=(19, 11))
    grid = fig.add_gridspec(2, len(states), height_ratios=[1.0, 1.9], hspace=0.08,
                            wspace=0.28, top=0.93)
    limits = plane_limits(states, geometries)
    for i, ((title, state), geometry) in enumerate(zip(states, geometries, strict=True)):
        ax = fig.add_subplot(grid[0, i])
        draw_plane(ax, title, state, geometry, COLOURS[i], rope_length, limits)
        if i == 0:
            handles, labels = ax.get_legend_handles_labels()
            disc = Circle((0, 0), 1, facecolor="lightgrey", edgecolor="dimgrey")
            fig.legend(handles + [disc], labels + [f"UAV disc (r = {UAV_RADIUS:.2f} m)"],
                       loc="upper center", ncol=4, fontsize=9, frameon=False,
                       bbox_to_anchor=(0.5, 0.965))
    draw_3d(fig.add_subplot(grid[1, :], projection="3d"), states, geometries, rope_length)
    fig.suptitle("tetherplan: rope catenary and V body per formation state "
                 f"(L = {rope_length:.2f} m, UAV radius {UAV_RADIUS:.2f} m)", fontsize=13)
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, default=DEFAULT_OUT,
                        help=f"PNG to write (default: {DEFAULT_OUT})")
    parser.add_argument("--rope-length", type=float, default=1.2, metavar="METRES",
                        help="rope length L in m (default: 1.2)")
    parser.add_argument("--dpi", type=int, default=110, help="resolution (default: 110)")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.rope_length) and args.rope_length > 0):
        parser.error("--rope-length must be a positive number of metres")
    try:
        import tetherplan
        from tetherplan._files import save_figure_atomically
    except ImportError as error:
        sys.exit(f"plot_geometry: {error}")
    fig = figure(tetherplan, args.rope_length)
    out = args.out.resolve()
    save_figure_atomically(fig, out, dpi=args.dpi, bbox_inches="tight")
    plt.close(fig)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
