"""Tests of tetherplan's geometry API (rope, formation state, V body) and, through it, of
lowlevel.py's errors, argument checks, buffers and library discovery (its handles, struct
layouts and version: test_lowlevel.py)."""

import ctypes
import math
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import tetherplan
from tetherplan import TetherplanError
from tetherplan import lowlevel as ll

Status = ll.Status
RNG_SEED = 20240611

# ---- the convention, in numpy (DEVELOPERS.md) -------------------------------------------------


def np_decompose(states):
    """p1 = c + h, p2 = c − h, h = (d/2)(cos θ cos ψ, cos θ sin ψ, sin θ); states (N, 6)."""
    c = states[:, :3]
    yaw, d, theta = states[:, 3], states[:, 4], states[:, 5]
    h = 0.5 * d[:, None] * np.stack(
        [np.cos(theta) * np.cos(yaw), np.cos(theta) * np.sin(yaw), np.sin(theta)], axis=1)
    return c + h, c - h


def np_compose(p1, p2):
    """ψ = atan2(y1−y2, x1−x2), d = |p1−p2|, θ = asin((z1−z2)/d); p1, p2 (N, 3)."""
    delta = p1 - p2
    d = np.linalg.norm(delta, axis=1)
    return np.column_stack([0.5 * (p1 + p2), np.arctan2(delta[:, 1], delta[:, 0]), d,
                            np.arcsin(delta[:, 2] / d)])


def wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def random_states(rng, n):
    return np.column_stack([
        rng.uniform(-10, 10, (n, 3)),
        rng.uniform(-np.pi, np.pi, n),
        rng.uniform(0.01, 5.0, n),
        rng.uniform(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3, n),
    ])


def in_plane(points, p1, p2):
    """(u, z) of points in the vertical plane through p1 → p2 (u from p1, horizontal)."""
    e = np.array([p2[0] - p1[0], p2[1] - p1[1], 0.0])
    e /= np.linalg.norm(e)
    return (points - p1) @ e, points[:, 2]


def polyline_length(points):
    return np.linalg.norm(np.diff(points, axis=0), axis=1).sum()


# Mounts and rope lengths (m): level, tilted, nearly taut, slack, steep (lowest point = mount),
# almost vertical, vertical.
ROPES = [
    ([0.0, 0.0, 1.0], [0.7, 0.0, 1.0], 1.0),
    ([1.0, 2.0, 3.0], [1.4, 2.3, 3.3], 1.0),
    ([0.0, 0.0, 0.0], [0.0, 0.98, 0.0], 1.0),
    ([0.0, 0.0, 0.0], [-0.2, -0.2, 0.1], 1.2),
    ([0.0, 0.0, 0.0], [0.95 * math.cos(math.pi / 3), 0.0, 0.95 * math.sin(math.pi / 3)], 1.0),
    ([0.0, 0.0, 0.0], [1e-3, 0.0, 0.5], 1.0),
]
VERTICAL_ROPE = ([0.0, 0.0, 0.0], [0.0, 0.0, 0.5], 1.0)

# ---- body options ---------------------------------------------------------------------------


def test_body_options_init_fills_version_and_defaults():
    options = ll.body_options()
    assert options.version == ll.TP_BODY_OPTIONS_VERSION
    assert (options.uav_radius, options.horizontal_offset, options.thickness,
            options.vertical_margin, options.directions) == (0.08, 0.05, 0.1, 0.03, 24)


# ---- formation state ------------------------------------------------------------------------


def test_decompose_matches_numpy_on_10k_states():
    states = random_states(np.random.default_rng(RNG_SEED), 10_000)
    want1, want2 = np_decompose(states)
    got = np.array([np.concatenate(tetherplan.decompose(s)) for s in states])
    np.testing.assert_allclose(got[:, :3], want1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got[:, 3:], want2, rtol=0, atol=1e-12)


def test_compose_matches_numpy_and_round_trips_on_10k_states():
    states = random_states(np.random.default_rng(RNG_SEED + 1), 10_000)
    p1, p2 = np_decompose(states)
    got = np.array([tetherplan.compose(a, b) for a, b in zip(p1, p2, strict=True)])
    want = np_compose(p1, p2)
    np.testing.assert_allclose(got[:, :3], want[:, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(wrap(got[:, 3] - want[:, 3]), 0, atol=1e-9)
    np.testing.assert_allclose(got[:, 4:], want[:, 4:], rtol=0, atol=1e-9)
    # compose(decompose(s)) == s
    np.testing.assert_allclose(got[:, :3], states[:, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(wrap(got[:, 3] - states[:, 3]), 0, atol=1e-9)
    np.testing.assert_allclose(got[:, 4], states[:, 4], rtol=1e-12, atol=0)
    np.testing.assert_allclose(got[:, 5], states[:, 5], rtol=0, atol=1e-9)
    # decompose(compose(p1, p2)) == (p1, p2)
    for s, a, b in zip(got[:200], p1[:200], p2[:200], strict=True):
        q1, q2 = tetherplan.decompose(s)
        np.testing.assert_allclose(q1, a, atol=1e-12)
        np.testing.assert_allclose(q2, b, atol=1e-12)


def test_compose_yaw_lies_in_half_open_interval():
    assert tetherplan.compose([-1.0, 0.0, 0.0], [0.0, 0.0, 0.0])[3] == math.pi
    assert tetherplan.compose([-1.0, -0.0, 0.0], [0.0, 0.0, 0.0])[3] == math.pi
    assert tetherplan.compose([0.0, 0.0, 2.0], [0.0, 0.0, 0.0])[5] == math.pi / 2


def test_inputs_are_converted_not_mutated():
    p1 = [1, 2, 3]  # ints, a list
    state = tetherplan.compose(p1, np.array([0, 0, 0], dtype=np.int32))
    assert state.dtype == np.float64 and state.shape == (6,)
    strided = np.zeros((6, 2))[:, 0]  # not C-contiguous
    strided[:] = [0, 0, 0, 0, 1, 0]
    p1, p2 = tetherplan.decompose(strided)
    np.testing.assert_allclose(p1, [0.5, 0, 0])
    np.testing.assert_allclose(p2, [-0.5, 0, 0])
    np.testing.assert_array_equal(strided, [0, 0, 0, 0, 1, 0])


def test_check_limits_rules():
    L = 1.2
    limits = dict(distance=(0.3, 1.0), theta=(-0.5, 0.5))
    assert tetherplan.check_limits([0, 0, 0, 0, 0.5, 0], L, **limits) == "ok"
    assert tetherplan.check_limits([0, 0, 0, 0, 0.2, 0], L, **limits) == "distance_below_min"
    assert tetherplan.check_limits([0, 0, 0, 0, 1.1, 0], L, **limits) == "distance_above_max"
    assert tetherplan.check_limits([0, 0, 0, 0, 0.5, -0.6], L, **limits) == "theta_below_min"
    assert tetherplan.check_limits([0, 0, 0, 0, 0.5, 0.6], L, **limits) == "theta_above_max"
    assert tetherplan.check_limits([0, 0, np.nan, 0, 0.5, 0], L, **limits) == "non_finite"
    # distance is checked before theta
    assert tetherplan.check_limits([0, 0, 0, 0, 0.2, 0.6], L, **limits) == "distance_below_min"
    # boundaries are inside
    assert tetherplan.check_limits([0, 0, 0, 0, 1.0, 0.5], L, **limits) == "ok"
    # defaults: 0.3..1.0 m, ±60°
    assert tetherplan.check_limits([0, 0, 0, 0, 0.5, math.radians(59)], L) == "ok"
    assert tetherplan.check_limits([0, 0, 0, 0, 0.5, math.radians(61)], L) == "theta_above_max"


@pytest.mark.parametrize("distance, theta, rope_length, words", [
    ((0.0, 1.0), (-0.5, 0.5), 1.2, "limits->distance_min"),
    ((0.8, 0.5), (-0.5, 0.5), 1.2, ">= the minimum"),
    ((0.3, 1.2), (-0.5, 0.5), 1.2, "rope_length"),
    ((0.3, 1.0), (-0.5, math.pi / 2), 1.2, "limits->theta_max"),
    ((0.3, 1.0), (0.5, -0.5), 1.2, "limits->theta_max must be >= the minimum"),
    ((0.3, 1.0), (-0.5, 0.5), math.nan, "finite"),
    ((0.3, math.inf), (-0.5, 0.5), 1.2, "finite"),
])
def test_check_limits_rejects_invalid_limits(distance, theta, rope_length, words):
    with pytest.raises(TetherplanError) as info:
        tetherplan.check_limits([0, 0, 0, 0, 0.5, 0], rope_length, distance=distance,
                                theta=theta)
    assert info.value.code == Status.TP_ERR_INVALID_ARGUMENT
    assert words in info.value.message


# ---- rope -------------------------------------------------------------------------------------


@pytest.mark.parametrize("p1, p2, L", ROPES + [VERTICAL_ROPE])
def test_rope_points_endpoints_and_arc_length(p1, p2, L):
    n = 4001
    points = tetherplan.rope_points(p1, p2, L, n)
    assert points.shape == (n, 3) and points.dtype == np.float64
    np.testing.assert_array_equal(points[0], p1)
    np.testing.assert_array_equal(points[-1], p2)
    # A polyline through points equally spaced in arc length is a little shorter than L.
    spacing = L / (n - 1)
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert np.all(chords <= spacing * (1 + 1e-9))
    assert polyline_length(points) == pytest.approx(L, rel=1e-4)
    assert polyline_length(points) <= L * (1 + 1e-12)


@pytest.mark.parametrize("p1, p2, L", ROPES[:5])
def test_rope_points_lie_on_the_catenary(p1, p2, L):
    cat = tetherplan.catenary(p1, p2, L)
    points = tetherplan.rope_points(p1, p2, L, 257)
    u, z = in_plane(points, np.array(p1), np.array(p2))
    # in the vertical plane through the mounts
    e = np.append(cat.direction[:2], 0.0)
    normal = np.cross(e, [0, 0, 1])
    np.testing.assert_allclose((points - p1) @ normal, 0, atol=1e-12)
    horizontal = np.subtract(p2, p1) * [1, 1, 0]
    np.testing.assert_allclose(cat.direction, horizontal / cat.horizontal_span)
    np.testing.assert_allclose(cat.a * np.cosh((u - cat.b) / cat.a) + cat.c, z, atol=1e-9)
    assert 0 <= u.min() + 1e-12 and u.max() <= cat.horizontal_span + 1e-12


@pytest.mark.parametrize("p1, p2, L", ROPES + [VERTICAL_ROPE])
def test_lowest_point_and_sag_against_dense_sampling(p1, p2, L):
    lowest = tetherplan.rope_lowest_point(p1, p2, L)
    cat = tetherplan.catenary(p1, p2, L)
    np.testing.assert_array_equal(lowest, cat.lowest_point)
    points = tetherplan.rope_points(p1, p2, L, 20001)
    i = np.argmin(points[:, 2])
    assert lowest[2] <= points[:, 2].min() + 1e-12
    assert lowest[2] == pytest.approx(points[i, 2], abs=1e-6)
    np.testing.assert_allclose(lowest, points[i], atol=L / 20000 + 1e-9)
    if not cat.vertical:
        u, z = in_plane(points, np.array(p1), np.array(p2))
        chord = p1[2] + (p2[2] - p1[2]) * u / cat.horizontal_span
        assert cat.sag == pytest.approx(np.max(chord - z), abs=1e-6)


def test_steep_rope_lowest_point_is_the_lower_mount():
    p1, p2, L = ROPES[4]
    cat = tetherplan.catenary(p1, p2, L)
    assert not 0 <= cat.b <= cat.horizontal_span
    np.testing.assert_array_equal(tetherplan.rope_lowest_point(p1, p2, L), p1)


def test_vertical_rope():
    p1, p2, L = VERTICAL_ROPE
    cat = tetherplan.catenary(p1, p2, L)
    assert cat.vertical is True and cat.a == 0
    np.testing.assert_allclose(cat.lowest_point, [0, 0, -0.25])
    # The chord-to-rope sag tends, as the mounts align vertically, to the depth of the lowest
    # point below the upper mount.
    assert cat["sag"] == cat.sag == pytest.approx(0.75)
    assert set(cat.as_dict()) == {"a", "b", "c", "horizontal_span", "direction",
                                  "lowest_point", "sag", "vertical"}


def test_rope_points_default_and_minimum_n():
    assert tetherplan.rope_points([0, 0, 0], [0.5, 0, 0], 1.0).shape == (100, 3)
    np.testing.assert_array_equal(tetherplan.rope_points([0, 0, 0], [0.5, 0, 0], 1.0, 2),
                                  [[0, 0, 0], [0.5, 0, 0]])


# ---- body -------------------------------------------------------------------------------------

BODY_STATES = [
    [0.0, 0.0, 2.0, 0.0, 0.7, 0.0],  # level
    [1.0, -2.0, 3.0, 0.8, 0.7, math.radians(40)],  # tilted
    [0.0, 0.0, 1.0, -2.5, 0.98, 0.0],  # nearly taut
    [5.0, 5.0, 1.0, math.pi, 0.3, 0.1],  # slack
    [0.0, 1.0, 1.0, 1.2, 0.95, math.radians(60)],  # steep: the lowest point is a mount
    [0.0, 0.0, 1.0, 0.3, 0.5, math.pi / 2],  # vertically aligned UAVs
]
BODY_OPTIONS = [
    {},
    dict(uav_radius=0.15, horizontal_offset=0.0, thickness=0.05, vertical_margin=0.0,
         directions=8),
    dict(uav_radius=0.02, horizontal_offset=0.2, thickness=0.4, vertical_margin=0.1,
         directions=256),
]
DEFAULTS = dict(uav_radius=0.08, horizontal_offset=0.05, thickness=0.1, vertical_margin=0.03,
                directions=24)


def face_planes(vertices, triangles):
    """Unit outward normals and offsets of the non-degenerate triangles."""
    a, b, c = (vertices[triangles[:, j]] for j in range(3))
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    keep = norms > 1e-12 * max(1.0, np.abs(vertices).max()) ** 2
    normals = normals[keep] / norms[keep, None]
    return normals, np.einsum("ij,ij->i", normals, a[keep])


def inside_margin(points, vertices, triangles):
    """Signed distance of points to the convex body's boundary (> 0 inside)."""
    normals, offsets = face_planes(vertices, triangles)
    return np.min(offsets[None, :] - points @ normals.T, axis=1)


def signed_volume(vertices, triangles):
    a, b, c = (vertices[triangles[:, j]] for j in range(3))
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6


@pytest.mark.parametrize("options", BODY_OPTIONS)
@pytest.mark.parametrize("state", BODY_STATES)
def test_body_mesh_is_closed_outward_and_contains_rope_and_uavs(state, options):
    L = 1.0
    vertices, triangles = tetherplan.body_mesh(state, L, **options)
    k = options.get("directions", 24)
    assert vertices.shape == (2 * k, 3) and vertices.dtype == np.float64
    assert triangles.shape == (4 * k - 4, 3) and triangles.dtype == np.int32
    assert vertices.flags.c_contiguous and triangles.flags.c_contiguous
    assert np.isfinite(vertices).all()
    assert triangles.min() == 0 and triangles.max() == 2 * k - 1

    # Closed and consistently oriented: each directed edge once, with its reverse.
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    assert len(directed) == len(edges)
    assert all((b, a) in directed for a, b in directed)

    # Outward: positive volume, every face facing away from the centroid, convex.
    volume = signed_volume(vertices, triangles)
    assert volume > 0
    normals, offsets = face_planes(vertices, triangles)
    centroid = vertices.mean(axis=0)
    assert np.all(offsets - normals @ centroid > 0)
    assert inside_margin(vertices, vertices, triangles).min() > -1e-9

    # Volume = profile area × extrusion (vertices 0..K−1 are the profile on one face).
    opts = {**DEFAULTS, **options}
    half = max(0.5 * opts["thickness"], opts["uav_radius"])
    yaw = state[3]
    u = (vertices[:k] - state[:3]) @ np.array([math.cos(yaw), math.sin(yaw), 0])
    w = vertices[:k, 2]
    area = 0.5 * abs(np.dot(u, np.roll(w, -1)) - np.dot(w, np.roll(u, -1)))
    assert volume == pytest.approx(area * 2 * half, rel=1e-9)
    np.testing.assert_allclose(np.linalg.norm(vertices[:k] - vertices[k:], axis=1), 2 * half)

    # Contains the UAV spheres, the rope and the rope swept down by the vertical margin.
    p1, p2 = tetherplan.decompose(state)
    radius = opts["uav_radius"]
    assert inside_margin(np.array([p1, p2]), vertices, triangles).min() >= radius - 1e-9
    rope = tetherplan.rope_points(p1, p2, L, 400)
    assert inside_margin(rope, vertices, triangles).min() >= -1e-9
    lowered = rope - [0, 0, opts["vertical_margin"]]
    assert inside_margin(lowered, vertices, triangles).min() >= -1e-9
    # ... and is not absurdly large. A vertex between support lines whose normals differ by
    # δ = 2π/K lies within (D/2)·tan(δ/2) of the hull (D: its diameter), so the deepest vertex
    # is at most that far below the lowest point of what the body must contain.
    lowest = tetherplan.rope_lowest_point(p1, p2, L)
    diameter = L + 2 * (radius + opts["horizontal_offset"] + opts["vertical_margin"])
    overshoot = 0.5 * diameter * math.tan(math.pi / k)
    must_contain_bottom = min(lowest[2] - opts["vertical_margin"], min(p1[2], p2[2]) - radius)
    assert vertices[:, 2].min() >= must_contain_bottom - overshoot - 1e-9


def test_body_mesh_topology_is_the_same_for_every_state():
    _, first = tetherplan.body_mesh(BODY_STATES[0], 1.0)
    for state in BODY_STATES[1:]:
        np.testing.assert_array_equal(tetherplan.body_mesh(state, 1.0)[1], first)


def test_body_mesh_directions_argument_range():
    with pytest.raises(TetherplanError) as info:
        tetherplan.body_mesh(BODY_STATES[0], 1.0, directions=7)
    assert info.value.code == Status.TP_ERR_INVALID_ARGUMENT
    assert "directions" in info.value.message
    with pytest.raises(ValueError, match="directions"):  # does not fit a C int
        tetherplan.body_mesh(BODY_STATES[0], 1.0, directions=2**32 + 24)
    with pytest.raises(TypeError, match="directions"):
        tetherplan.body_mesh(BODY_STATES[0], 1.0, directions=24.5)


@pytest.mark.parametrize("field, value", [
    ("uav_radius", 0.0), ("uav_radius", math.nan), ("horizontal_offset", -0.01),
    ("thickness", -1.0), ("vertical_margin", math.inf),
])
def test_body_mesh_rejects_bad_margins(field, value):
    with pytest.raises(TetherplanError) as info:
        tetherplan.body_mesh(BODY_STATES[0], 1.0, **{field: value})
    assert info.value.code == Status.TP_ERR_INVALID_ARGUMENT
    assert field in info.value.message


# ---- errors -----------------------------------------------------------------------------------

GOOD_P1, GOOD_P2, GOOD_L, GOOD_STATE = [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], 1.0, BODY_STATES[0]


def raises_code(code, *words):
    """Context manager: a TetherplanError of `code` whose message contains all `words`."""
    class _Check:
        def __enter__(self):
            self.raises = pytest.raises(TetherplanError)
            self.info = self.raises.__enter__()
            return self.info

        def __exit__(self, *exc):
            suppressed = self.raises.__exit__(*exc)
            error = self.info.value
            assert error.code == code, f"{error.code!r} != {code!r}: {error}"
            assert isinstance(error.code, Status)
            assert type(error) is ll.error_for(code, "").__class__
            for word in words:
                assert word in error.message, f"{word!r} not in {error.message!r}"
            assert error.code.name in str(error)
            return suppressed
    return _Check()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_values_are_rejected(bad):
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "tp_rope_points", "p1[1]", "not finite"):
        tetherplan.rope_points([0, bad, 0], GOOD_P2, GOOD_L)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "p2[2]", "not finite"):
        tetherplan.catenary(GOOD_P1, [0.5, 0, bad], GOOD_L)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "rope length"):
        tetherplan.rope_lowest_point(GOOD_P1, GOOD_P2, bad)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "p1[0]", "not finite"):
        tetherplan.compose([bad, 0, 0], GOOD_P2)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "state[4]", "not finite"):
        tetherplan.decompose([0, 0, 0, 0, bad, 0])
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "tp_body_mesh", "state[5]", "not finite"):
        tetherplan.body_mesh([0, 0, 0, 0, 0.5, bad], GOOD_L)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "rope_length"):
        tetherplan.body_mesh(GOOD_STATE, bad)


@pytest.mark.parametrize("d", [1.0, 1.0 + 1e-12, 3.0])
def test_taut_rope_is_rejected(d):
    with raises_code(Status.TP_ERR_TAUT_ROPE, "taut", "length = 1.000000 m"):
        tetherplan.rope_points(GOOD_P1, [d, 0, 0], 1.0)
    with raises_code(Status.TP_ERR_TAUT_ROPE, "taut"):
        tetherplan.catenary(GOOD_P1, [0, d * 0.6, d * 0.8], 1.0)
    with raises_code(Status.TP_ERR_TAUT_ROPE, "taut"):
        tetherplan.rope_lowest_point(GOOD_P1, [0, 0, d], 1.0)
    with raises_code(Status.TP_ERR_TAUT_ROPE, "tp_body_mesh", "taut"):
        tetherplan.body_mesh([0, 0, 0, 0, d, 0.3], 1.0)


@pytest.mark.parametrize("length", [-1.0, 0.0, -0.0])
def test_non_positive_rope_length_is_rejected(length):
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "rope length", "> 0"):
        tetherplan.rope_points(GOOD_P1, GOOD_P2, length)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "rope length"):
        tetherplan.catenary(GOOD_P1, GOOD_P2, length)
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "rope_length", "> 0"):
        tetherplan.body_mesh(GOOD_STATE, length)


@pytest.mark.parametrize("n", [0, 1])
def test_too_few_rope_points_are_rejected(n):
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "n must be >= 2", f"got {n}"):
        tetherplan.rope_points(GOOD_P1, GOOD_P2, GOOD_L, n)


def test_bad_counts_are_rejected_in_python():
    with pytest.raises(ValueError, match="n = -1"):
        tetherplan.rope_points(GOOD_P1, GOOD_P2, GOOD_L, -1)
    with pytest.raises(TypeError, match="n must be an integer"):
        tetherplan.rope_points(GOOD_P1, GOOD_P2, GOOD_L, 10.0)
    with pytest.raises(TypeError, match="length must be a real number"):
        tetherplan.rope_points(GOOD_P1, GOOD_P2, "1 m")


def test_coincident_uavs_cannot_be_composed():
    with raises_code(Status.TP_ERR_INVALID_ARGUMENT, "tp_formation_compose", "coincide"):
        tetherplan.compose([1, 2, 3], [1, 2, 3])


@pytest.mark.parametrize("call, name, shape", [
    (lambda a: tetherplan.compose(a, GOOD_P2), "p1", (3,)),
    (lambda a: tetherplan.compose(GOOD_P1, a), "p2", (3,)),
    (lambda a: tetherplan.rope_points(a, GOOD_P2, GOOD_L), "p1", (3,)),
    (lambda a: tetherplan.catenary(GOOD_P1, a, GOOD_L), "p2", (3,)),
    (lambda a: tetherplan.rope_lowest_point(a, GOOD_P2, GOOD_L), "p1", (3,)),
    (lambda a: tetherplan.decompose(a), "state", (6,)),
    (lambda a: tetherplan.body_mesh(a, GOOD_L), "state", (6,)),
    (lambda a: tetherplan.check_limits(a, 1.2), "state", (6,)),
    (lambda a: tetherplan.check_limits(GOOD_STATE, 1.2, distance=a), "distance", (2,)),
    (lambda a: tetherplan.check_limits(GOOD_STATE, 1.2, theta=a), "theta", (2,)),
])
def test_wrong_shapes_and_dtypes_are_rejected(call, name, shape):
    size = shape[0]
    for bad in (np.zeros(size + 1), np.zeros(size - 1), np.zeros((1, size)), np.float64(0.0),
                [[0.0] * size], [[0, 1], [2]]):
        with pytest.raises(ValueError, match=rf"^{name} must (have shape \({size},\)|be)"):
            call(bad)
    for bad in (np.zeros(size, dtype=complex), np.array(["0"] * size), np.zeros(size, dtype=bool),
                np.array([None] * size), ["x"] * size):
        with pytest.raises(TypeError, match=rf"^{name} must hold real numbers"):
            call(bad)


# ---- lowlevel: errcheck, NULL, versions, buffers, threads -------------------------------------


def test_null_pointers_raise_null_pointer_naming_the_argument():
    out = ll.TpCatenary()
    p = np.zeros(3)
    with raises_code(Status.TP_ERR_NULL_POINTER, "tp_catenary_solve", "p1 is NULL"):
        ll.tp_catenary_solve(None, p, 1.0, ctypes.byref(out))
    with raises_code(Status.TP_ERR_NULL_POINTER, "out is NULL"):
        ll.tp_catenary_solve(p, p, 1.0, None)
    with raises_code(Status.TP_ERR_NULL_POINTER, "out_p2 is NULL"):
        ll.tp_formation_decompose(np.zeros(6), np.zeros(3), None)
    with raises_code(Status.TP_ERR_NULL_POINTER, "limits is NULL"):
        ll.tp_formation_check_limits(None, 1.0, np.zeros(6), ctypes.byref(ctypes.c_int()))
    with raises_code(Status.TP_ERR_NULL_POINTER, "opts is NULL"):
        ll.tp_body_options_init(None, ll.TP_BODY_OPTIONS_VERSION)


def test_argtypes_refuse_wrong_arrays():
    with pytest.raises(ctypes.ArgumentError):
        ll.tp_formation_compose(np.zeros(3, dtype=np.float32), np.zeros(3), np.zeros(6))
    with pytest.raises(ctypes.ArgumentError):
        ll.tp_formation_compose(np.zeros(3), np.zeros(3), np.zeros(12)[::2])  # not contiguous
    readonly = np.zeros(6)
    readonly.flags.writeable = False
    with pytest.raises(ctypes.ArgumentError):
        ll.tp_formation_compose(np.ones(3), np.zeros(3), readonly)


def test_wrong_options_version():
    options = ll.TpBodyOptions()
    with raises_code(Status.TP_ERR_VERSION, "tp_body_options_init", "version 2"):
        ll.tp_body_options_init(ctypes.byref(options), 2)
    assert options.version == 0  # not written on failure
    options = ll.body_options()
    options.version = 0
    v, t = np.zeros((48, 3)), np.zeros((92, 3), dtype=np.int32)
    with raises_code(Status.TP_ERR_VERSION, "tp_body_mesh", "version 0"):
        ll.tp_body_mesh(np.array(GOOD_STATE), 1.0, ctypes.byref(options), v, 48, None, t, 92, None)


def test_buffer_too_small_reports_the_required_size_and_writes_nothing():
    required = ctypes.c_size_t(0)
    out = np.full((10, 3), 7.0)
    with raises_code(Status.TP_ERR_BUFFER_TOO_SMALL, "out_xyz holds 4 entries, 5 needed"):
        ll.tp_rope_points(np.zeros(3), np.array([0.5, 0, 0]), 1.0, 5, out, 4,
                          ctypes.byref(required))
    assert required.value == 5
    assert np.all(out == 7.0)
    vertex_count, triangle_count = ctypes.c_size_t(0), ctypes.c_size_t(0)
    with raises_code(Status.TP_ERR_BUFFER_TOO_SMALL, "tp_body_mesh"):
        ll.tp_body_mesh(np.array(GOOD_STATE), 1.0, None, None, 0, ctypes.byref(vertex_count),
                        None, 0, ctypes.byref(triangle_count))
    assert (vertex_count.value, triangle_count.value) == (48, 92)


def test_last_error_is_per_thread():
    messages = {}

    def fail(key, call):
        for _ in range(200):
            try:
                call()
            except TetherplanError as error:
                if key in messages and messages[key] != error.message:
                    messages[key] = "MIXED"
                    return
                messages.setdefault(key, error.message)

    threads = [
        threading.Thread(target=fail, args=("n", lambda: tetherplan.rope_points(
            GOOD_P1, GOOD_P2, GOOD_L, 1))),
        threading.Thread(target=fail, args=("taut", lambda: tetherplan.rope_points(
            GOOD_P1, [2, 0, 0], GOOD_L))),
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert "n must be >= 2" in messages["n"]
    assert "taut" in messages["taut"]


def test_error_objects():
    error = TetherplanError(-3, "boom")
    assert error.code is Status.TP_ERR_TAUT_ROPE and error.message == "boom"
    assert str(error) == "[TP_ERR_TAUT_ROPE] boom"
    assert isinstance(ll.error_for(-3, "x"), ll.TautRopeError)
    unknown = ll.error_for(-42, "odd")
    assert type(unknown) is TetherplanError and unknown.code == -42
    assert "tp_status(-42)" in str(unknown)
    assert ll.tp_status_string(-3) == b"taut rope"


# ---- library discovery -------------------------------------------------------------------------


def test_candidate_paths_order():
    assert ll.candidate_paths({"TETHERPLAN_LIB": "/x/libt.so"}) == [ll.pathlib.Path("/x/libt.so")]
    paths = ll.candidate_paths({})
    package_dir = ll.pathlib.Path(ll.__file__).resolve().parent
    assert paths[0].parent == package_dir and paths[0].name.startswith("libtetherplan.so")
    assert paths[-1] == package_dir.parent.parent / "build" / "libtetherplan.so"


def test_load_library_failure_lists_places_and_how_to_build(tmp_path):
    missing = tmp_path / "nowhere" / "libtetherplan.so"
    with pytest.raises(ImportError) as info:
        ll.load_library({"TETHERPLAN_LIB": str(missing)})
    text = str(info.value)
    assert str(missing) in text and "no such file" in text
    assert "TETHERPLAN_LIB" in text and "cmake" in text and "--target tetherplan" in text
    not_a_library = tmp_path / "libtetherplan.so"
    not_a_library.write_text("not ELF")
    with pytest.raises(ImportError, match="cannot load"):
        ll.load_library({"TETHERPLAN_LIB": str(not_a_library)})


def test_import_fails_clearly_without_the_library(tmp_path):
    env = dict(os.environ, TETHERPLAN_LIB=str(tmp_path / "missing.so"))
    python_dir = ll.pathlib.Path(ll.__file__).resolve().parent.parent
    result = subprocess.run(
        [sys.executable, "-c", f"import sys; sys.path.insert(0, {str(python_dir)!r}); "
                               "import tetherplan"],
        cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode != 0
    assert "libtetherplan could not be loaded" in result.stderr
    assert "missing.so" in result.stderr
