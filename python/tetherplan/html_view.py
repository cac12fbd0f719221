"""Interactive views as one self-contained HTML file (plotly; ``view --html``, fly's
``flight.html``).

plotly writes a single file with plotly.js embedded: it opens from ``file://`` offline, needs
no server (unlike meshcat or viser) and can be mailed or attached to an issue. Imported only by
the commands that write HTML: plotly takes a while to import.
"""

from __future__ import annotations

import pathlib
import re
from html import escape
from typing import Optional

import numpy as np

from ._files import write_atomically
from .geometry import body_mesh, compose, decompose, rope_points
from .lowlevel import TetherplanError
from .plots import snapshot_indices
from .scene import load_path_json

#: At most this many animation frames: the file grows by about 10 kB per frame.
MAX_FRAMES = 200
UAV1_COLOUR, UAV2_COLOUR, ROPE_COLOUR = "#1f77b4", "#ff7f0e", "#9467bd"
INVALID_COLOUR = "red"
#: Obstacles above the floor are drawn translucent so that the path inside a tunnel shows.
OBSTACLE_COLOUR, FLOOR_COLOUR = "#8c8c8c", "#c8b99a"


def scenario_note(scene, path_data: Optional[dict]) -> Optional[str]:
    """A warning when ``path_data`` (a path JSON) names another scenario than ``scene``; None
    when it names this one or no scenario at all (path files written before the key)."""
    planned_for = (path_data or {}).get("scenario")
    if planned_for is None or planned_for == scene.name:
        return None
    return f"path planned for scenario '{planned_for}', not '{scene.name}'"


def _mesh(vertices, triangles, **style):
    import plotly.graph_objects as go

    return go.Mesh3d(x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=triangles[:, 0],
                     j=triangles[:, 1], k=triangles[:, 2], hoverinfo="skip", **style)


def _line(points, **style):
    import plotly.graph_objects as go

    points = np.asarray(points)
    return go.Scatter3d(x=points[:, 0], y=points[:, 1], z=points[:, 2], mode="lines", **style)


def _obstacle_traces(scene) -> list:
    floor_z = scene.info.bounds_min[2] + 0.01
    traces, shown = [], set()
    for vertices, triangles in scene.obstacle_meshes():
        kind = "floor" if vertices[:, 2].max() <= floor_z else "obstacles"
        traces.append(_mesh(vertices, triangles, name=kind, flatshading=True,
                            color=FLOOR_COLOUR if kind == "floor" else OBSTACLE_COLOUR,
                            opacity=1.0 if kind == "floor" else 0.25, legendgroup=kind,
                            showlegend=kind not in shown,
                            lighting={"ambient": 0.6, "diffuse": 0.6, "specular": 0.1}))
        shown.add(kind)
    return traces


def _formation_traces(scene, state, colour: str, label: Optional[str],
                      legend: bool = True) -> list:
    """The V body, rope and UAVs of ``state``; for an invalid labelled state ("start",
    "goal") a red cross named "<label> invalid: <rule>" instead of its label."""
    import plotly.graph_objects as go

    traces = []
    rule = scene.rule(state) if label else "valid"
    if rule != "valid":
        traces.append(go.Scatter3d(
            x=[state[0]], y=[state[1]], z=[state[2]], mode="markers+text",
            name=f"{label} invalid: {rule}", text=[f"{label} invalid: {rule}"],
            textposition="top center", textfont={"color": INVALID_COLOUR, "size": 14},
            marker={"symbol": "x", "size": 9, "color": INVALID_COLOUR}))
    try:
        p1, p2 = decompose(state)
        rope = rope_points(p1, p2, scene.rope_length, n=40)
        vertices, triangles = body_mesh(state, scene.rope_length, **scene.body_options)
    except TetherplanError:
        if rule == "valid":
            raise
        return traces  # e.g. a taut rope: only the mark
    group = label or "bodies"
    traces.append(_mesh(vertices, triangles, color=colour, opacity=0.18, name=f"{group} body",
                        legendgroup=group, showlegend=False))
    traces.append(_line(rope, line={"color": colour, "width": 4}, legendgroup=group,
                        name=label or "V body and rope at waypoints",
                        showlegend=legend and rule == "valid"))
    points = np.array([p1, p2])
    traces.append(go.Scatter3d(
        x=points[:, 0], y=points[:, 1], z=points[:, 2], mode="markers", legendgroup=group,
        marker={"size": 3, "color": colour}, showlegend=False, name=group))
    return traces


def _path_traces(scene, path_data: Optional[dict]) -> list:
    """The planned centre line and UAV paths of a path JSON, and V bodies at its waypoints."""
    if path_data is None or not len(path_data.get("formation", [])):
        return []
    formation = np.asarray(path_data["formation"])
    traces = [_line(points, name=name, line={"color": colour, "width": 3, "dash": dash})
              for points, name, colour, dash in (
                  (formation[:, :3], "centre", "black", "dot"),
                  (np.asarray(path_data["uav1"]), "UAV1", UAV1_COLOUR, "solid"),
                  (np.asarray(path_data["uav2"]), "UAV2", UAV2_COLOUR, "solid"))]
    for number, index in enumerate(snapshot_indices(formation)):
        traces += _formation_traces(scene, formation[index], ROPE_COLOUR, None,
                                    legend=number == 0)
    return traces


def _scene_layout(scene, distance: float = 1.0) -> dict:
    """The 3-D scene: true proportions ('data'), the scene's bounds, a camera from the start's
    side, ``distance`` times the default's."""
    lo, hi = np.array(scene.info.bounds_min[:]), np.array(scene.info.bounds_max[:])
    axes = {f"{name}axis": {"range": [lo[i], hi[i]], "title": f"{name} [m]",
                            "backgroundcolor": "#f4f6fa"}
            for i, name in enumerate("xyz")}
    eye = {axis: distance * value for axis, value in zip("xyz", (-1.05, -1.45, 0.75), strict=True)}
    return {"aspectmode": "data", "camera": {"eye": eye,
                                             "center": {"x": 0.0, "y": 0.0, "z": -0.2}},
            **axes}


def _title(scene, path_data, note: Optional[str]) -> str:
    title = scene.name
    if path_data is not None:
        title += (f" — {path_data.get('status', '')}, "
                  f"{len(path_data.get('formation', []))} waypoints")
    if note:
        title += f" — <span style='color:{INVALID_COLOUR}'>warning: {note}</span>"
    return title


def scene_figure(scene, path_data: Optional[dict] = None):
    """The obstacles, start and goal (an invalid one marked), and, given a path JSON's data,
    the path, the V bodies and ropes at its waypoints."""
    import plotly.graph_objects as go

    traces = _obstacle_traces(scene)
    for label, state, colour in (("start", scene.start, "green"), ("goal", scene.goal, "red")):
        traces += _formation_traces(scene, state, colour, label)
    traces += _path_traces(scene, path_data)
    figure = go.Figure(traces)
    figure.update_layout(
        title=_title(scene, path_data, scenario_note(scene, path_data)),
        scene=_scene_layout(scene), margin={"l": 0, "r": 0, "t": 40, "b": 0},
        legend={"x": 0.01, "y": 0.98, "bgcolor": "rgba(255,255,255,0.7)"},
        paper_bgcolor="white")
    return figure


# ---- flights ------------------------------------------------------------------------------

def _read_csv(file: pathlib.Path) -> dict:
    with open(file) as stream:
        header = stream.readline().strip().split(",")
    table = np.loadtxt(file, delimiter=",", skiprows=1, ndmin=2)
    return {name: table[:, i] for i, name in enumerate(header)}


def _frames(count: int) -> np.ndarray:
    return np.unique(np.linspace(0, count - 1, min(count, MAX_FRAMES)).round().astype(int))


def _rope_at(scene, rope_nodes, row: int, p1, p2) -> np.ndarray:
    if rope_nodes is not None:
        return rope_nodes[row].reshape(-1, 3)
    try:
        return rope_points(p1, p2, scene.rope_length, n=30)
    except TetherplanError:
        return np.array([p1, p2])  # taut: the chord


def _body_at(scene, r1, r2, previous):
    """The V body of the reference formation (what the planner certified); the previous one
    where the reference has none (a taut rope)."""
    try:
        return body_mesh(compose(r1, r2), scene.rope_length, **scene.body_options)
    except TetherplanError:
        return previous


def _time_series(sim: dict) -> list:
    """(row, y label, [(name, values, colour, dash)]) of the linked plots."""
    yaw_ref = np.unwrap(sim["yaw_ref"])
    yaw = yaw_ref + np.angle(np.exp(1j * (sim["yaw"] - yaw_ref)))
    p1, r1 = _uav(sim, "", 1), _uav(sim, "r", 1)
    p2, r2 = _uav(sim, "", 2), _uav(sim, "r", 2)
    series = [
        ("yaw [deg]", [("desired", np.degrees(yaw_ref), "black", "dash"),
                       ("measured", np.degrees(yaw), UAV1_COLOUR, "solid")]),
        ("d [m]", [("desired", sim["d_ref"], "black", "dash"),
                   ("measured", sim["d"], UAV1_COLOUR, "solid")]),
        ("θ [deg]", [("desired", np.degrees(sim["theta_ref"]), "black", "dash"),
                     ("measured", np.degrees(sim["theta"]), UAV1_COLOUR, "solid")]),
        ("tracking error [cm]", [("UAV1", 100 * np.linalg.norm(p1 - r1, axis=1), UAV1_COLOUR,
                                  "solid"),
                                 ("UAV2", 100 * np.linalg.norm(p2 - r2, axis=1), UAV2_COLOUR,
                                  "solid")]),
        ("clearance [cm]", [("V body", 100 * sim["clearance"], "#2ca02c", "solid")]
         + ([("rope", 100 * sim["rope_clearance_m"], ROPE_COLOUR, "solid")]
            if "rope_clearance_m" in sim else [])),
    ]
    return series


def _uav(sim: dict, prefix: str, uav: int) -> np.ndarray:
    return np.stack([sim[f"{prefix}{axis}{uav}"] for axis in "xyz"], axis=1)


def flight_figure(scene, flight_dir) -> dict:
    """A plotly figure dict (its frames are plain, unvalidated dicts) animating a flight
    directory (``tetherplan fly``'s: path.json, sim.csv and rope.csv): both UAVs, the rope
    (rope.csv's nodes, else the catenary) and the reference's V body, planned vs flown paths,
    and the formation features, tracking errors and clearances over time with a moving time
    marker; play/pause and a time slider."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    flight_dir = pathlib.Path(flight_dir)
    path_file = flight_dir / "path.json"
    path_data = load_path_json(path_file) if path_file.exists() else None
    sim = _read_csv(flight_dir / "sim.csv")
    t = sim["t"]
    rope_nodes = None
    if (flight_dir / "rope.csv").exists():
        table = np.loadtxt(flight_dir / "rope.csv", delimiter=",", skiprows=1, ndmin=2)
        if len(table) == len(t) and np.array_equal(table[:, 0], t):
            rope_nodes = table[:, 1:]
    p1, p2, r1, r2 = (_uav(sim, prefix, uav) for prefix, uav in (("", 1), ("", 2), ("r", 1),
                                                                  ("r", 2)))
    series = _time_series(sim)
    rows = len(series)
    figure = make_subplots(
        rows=rows, cols=2, column_widths=[0.58, 0.42], shared_xaxes=True,
        horizontal_spacing=0.06, vertical_spacing=0.03,
        specs=[[{"type": "scene", "rowspan": rows}, {"type": "xy"}]]
        + [[None, {"type": "xy"}] for _ in range(rows - 1)])
    for trace in _obstacle_traces(scene):
        figure.add_trace(trace, row=1, col=1)
    for points, name, colour in ((r1, "UAV1 planned", UAV1_COLOUR),
                                 (r2, "UAV2 planned", UAV2_COLOUR)):
        figure.add_trace(_line(points, name=name, line={"color": colour, "width": 2,
                                                        "dash": "dash"}), row=1, col=1)
    for points, name, colour in ((p1, "UAV1 flown", UAV1_COLOUR), (p2, "UAV2 flown", UAV2_COLOUR)):
        figure.add_trace(_line(points, name=name, line={"color": colour, "width": 5}),
                         row=1, col=1)
    markers = []
    for row, (label, curves) in enumerate(series, start=1):
        low, high = np.inf, -np.inf
        for name, values, colour, dash in curves:
            figure.add_trace(go.Scatter(x=t, y=values, mode="lines", name=name,
                                        line={"color": colour, "dash": dash, "width": 1.5},
                                        showlegend=False, hovertemplate=f"{name}: %{{y:.3f}}"),
                             row=row, col=2)
            finite = values[np.isfinite(values)]
            if len(finite):
                low, high = min(low, finite.min()), max(high, finite.max())
        figure.update_yaxes(title_text=label, row=row, col=2, title_font={"size": 11})
        markers.append((row, (low, high) if low <= high else (0.0, 1.0)))
    figure.update_xaxes(title_text="t [s]", row=rows, col=2)

    frames = _frames(len(t))
    first = len(figure.data)  # the animated traces follow
    body = _body_at(scene, r1[0], r2[0], None)
    figure.add_trace(_mesh(*body, color=ROPE_COLOUR, opacity=0.15, name="V body (reference)"),
                     row=1, col=1)
    figure.add_trace(_line(_rope_at(scene, rope_nodes, 0, p1[0], p2[0]), name="rope",
                           line={"color": ROPE_COLOUR, "width": 6}), row=1, col=1)
    figure.add_trace(go.Scatter3d(x=[p1[0, 0], p2[0, 0]], y=[p1[0, 1], p2[0, 1]],
                                  z=[p1[0, 2], p2[0, 2]], mode="markers", name="UAVs",
                                  marker={"size": 6, "color": [UAV1_COLOUR, UAV2_COLOUR]}),
                     row=1, col=1)
    for row, (low, high) in markers:
        figure.add_trace(go.Scatter(x=[t[0], t[0]], y=[low, high], mode="lines",
                                    line={"color": "red", "width": 1}, showlegend=False,
                                    hoverinfo="skip", name="time"), row=row, col=2)
    animated = list(range(first, len(figure.data)))

    # Frames as plain dicts: plotly's per-object validation would cost seconds for 200 frames
    # (the traces they update were validated above).
    frame_list, names = [], []
    for index in frames:
        body = _body_at(scene, r1[index], r2[index], body)
        rope = _rope_at(scene, rope_nodes, index, p1[index], p2[index])
        uavs = np.array([p1[index], p2[index]])
        data = [{"type": "mesh3d", "x": body[0][:, 0], "y": body[0][:, 1], "z": body[0][:, 2]},
                {"type": "scatter3d", "x": rope[:, 0], "y": rope[:, 1], "z": rope[:, 2]},
                # Plain lists, which the page reads back as they are (tests/python/test_browser.py).
                {"type": "scatter3d", "x": uavs[:, 0].tolist(), "y": uavs[:, 1].tolist(),
                 "z": uavs[:, 2].tolist()}]
        data += [{"type": "scatter", "x": [t[index], t[index]], "y": [low, high]}
                 for _, (low, high) in markers]
        names.append(f"{t[index]:.2f}")
        frame_list.append({"data": data, "traces": animated, "name": names[-1]})

    step = {"frame": {"duration": 0, "redraw": True}, "mode": "immediate",
            "transition": {"duration": 0}}
    play = {"frame": {"duration": 1000 * (t[-1] - t[0]) / max(len(frames) - 1, 1),
                      "redraw": True}, "fromcurrent": True, "transition": {"duration": 0}}
    note = scenario_note(scene, path_data)
    figure.update_layout(
        title=_title(scene, path_data, note).replace(scene.name, f"{scene.name}: flight", 1),
        scene=_scene_layout(scene, distance=1.15), margin={"l": 10, "r": 20, "t": 80, "b": 40},
        legend={"orientation": "h", "x": 0.0, "y": 1.0, "yanchor": "bottom",
                "font": {"size": 10}},
        paper_bgcolor="white",
        updatemenus=[{"type": "buttons", "direction": "left", "x": 0.0, "y": -0.06,
                      "xanchor": "left", "yanchor": "top", "showactive": False,
                      "buttons": [{"label": "▶ play", "method": "animate", "args": [None, play]},
                                  {"label": "❚❚ pause", "method": "animate",
                                   "args": [[None], step]}]}],
        sliders=[{"active": 0, "x": 0.17, "len": 0.4, "y": 0.0, "yanchor": "top",
                  "currentvalue": {"prefix": "t = ", "suffix": " s"},
                  "steps": [{"label": name, "method": "animate", "args": [[name], step]}
                            for name in names]}])
    return {**figure.to_dict(), "frames": frame_list}


#: Links the time plots to the animation: a click on a plot shows the frame nearest its time.
#: (A point of the 3-D scene has no ``xaxis``: clicking the scene does nothing.)
SEEK_ON_CLICK = """
var gd = document.getElementById('{plot_id}');
gd.on('plotly_click', function (event) {
  var point = event.points && event.points[0];
  var frames = gd._transitionData ? gd._transitionData._frames : [];
  if (!point || !point.xaxis || !frames.length) return;
  var best = frames.reduce(function (a, b) {
    return Math.abs(b.name - point.x) < Math.abs(a.name - point.x) ? b : a;
  });
  Plotly.animate(gd, [best.name], {mode: 'immediate', frame: {duration: 0, redraw: true},
                                   transition: {duration: 0}});
});
"""


def write_html(figure, out) -> pathlib.Path:
    """Writes ``figure`` (a plotly figure or figure dict) as one self-contained HTML file
    (plotly.js embedded), atomically; the page's title is the figure's."""
    import plotly.io as pio

    out = pathlib.Path(out)
    spec = figure if isinstance(figure, dict) else figure.to_dict()
    html = pio.to_html(spec, validate=False, include_plotlyjs=True, full_html=True,
                       auto_play=False, post_script=SEEK_ON_CLICK if spec.get("frames") else None,
                       config={"displaylogo": False, "responsive": True})
    title = re.sub(r"<[^>]+>", "", spec.get("layout", {}).get("title", {}).get("text") or "")
    html = html.replace("<head>", f"<head><title>{escape(title)}</title>", 1)
    write_atomically(out, html.encode("utf-8"))
    return out


def write_flight_html(scene, flight_dir, out) -> pathlib.Path:
    """``flight.html`` of ``tetherplan fly``: :func:`flight_figure` of ``flight_dir``."""
    return write_html(flight_figure(scene, flight_dir), out)


def write_view_html(scene, source, out) -> pathlib.Path:
    """``view --html``: a flight animation when ``source`` is a flight directory, else the
    scene with the path JSON ``source`` (or none)."""
    if source is not None and pathlib.Path(source).is_dir():
        return write_html(flight_figure(scene, source), out)
    return write_html(scene_figure(scene, load_path_json(source) if source else None), out)
