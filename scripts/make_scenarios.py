#!/usr/bin/env python3
"""Generate the tetherplan benchmark scenarios: obstacle meshes (binary STL) and one
``scenario.yaml`` per scenario under ``scenarios/<name>/``.

Usage::

    python3 scripts/make_scenarios.py [--out DIR] [--only NAME ...] [--check] [--samples N]
    python3 scripts/make_scenarios.py --list      # one line per scenario: what it demands

Output is deterministic: running the script twice yields identical bytes.  Every mesh is a
union of closed convex shells (boxes and extruded convex polygons) with outward-facing
triangles; shells in one file share no vertex, so each undirected edge of a file is used by
exactly two triangles, once per direction.

``--check`` re-reads the written STL files and runs an independent numpy check (no tetherplan
code involved) for every scenario:

* start and goal are collision-free: the rope, sampled at 200 points, keeps
  ``rope_point_margin`` = max(vertical_margin, thickness/2) and the UAV centres keep
  ``uav_radius`` from every triangle, and no point lies inside a closed shell; and the full
  safety body (below) intersects no triangle and lies inside no shell;
* the naive path (straight interpolation start -> goal in state space) collides (printed);
* a hand-made witness path is collision-free for a body inflated by ``WITNESS_INFLATION``
  (so the scenario is solvable with room to spare);
* at the passage ("crux") each degree of freedom is swept on its own to show which values are
  required, uniform samples over the passage cross-section show how small the free set is, and
  the scenario's blocking claims (e.g. "in the wall theta is never within +-30 deg of level")
  are sampled.

Formation state ``[x, y, z, yaw, d, theta]`` (DEVELOPERS.md): centre ``c``,
``h = (d/2)(cos(theta)cos(yaw), cos(theta)sin(yaw), sin(theta))``, ``p1 = c + h``, ``p2 = c - h``.
The rope of length L hangs as a catenary in the vertical plane through p1 and p2,
``f(u) = a cosh((u-b)/a) + c`` with ``sinh(A)/A = sqrt(L^2-dz^2)/dh``, ``a = dh/(2A)``,
``b = dh/2 - a atanh(dz/L)`` (u horizontal from p1 toward p2, dz = z2 - z1).  The safety body is
the convex hull, in that plane, of a disc of radius ``uav_radius`` around each UAV and the rope
lowered by ``vertical_margin``, extruded +-max(thickness/2, uav_radius) across the plane; like
the core (core/body.h) the hull also takes the seed's mounts pushed outward horizontally by
``horizontal_offset`` (points at UAV height, inside the discs while horizontal_offset <
uav_radius).  The checker builds it as a polygon that contains that hull (circumscribed 16-gons
for the discs, rope chords lowered by their sagitta); the "minimal" variant used for the
collision claims (naive path, blocked poses) uses inscribed 16-gons and plain chords, so it never
exceeds the stated body.

The claims ("in the wall theta is never ...") are statistical: uniform samples of a 6-D box with
the minimal body, none of which may be free.  Random numbers come from fixed seeds.
"""

from __future__ import annotations

import argparse
import math
import os
import struct
import sys
import textwrap

import numpy as np

ROPE_SAMPLES = 200          # rope points of the point check
HULL_ROPE_SAMPLES = 64      # rope points of the body polygon (chord error compensated)
DISC_SIDES = 16             # circumscribed polygon for the UAV discs of the body
WITNESS_INFLATION = 0.02    # m added to uav_radius, vertical_margin and the half-thickness
STL_HEADER = b"tetherplan scenario mesh (scripts/make_scenarios.py)"

# Crazyflie-scale defaults shared by all scenarios.
ROPE_LENGTH = 1.2
UAV_RADIUS = 0.08
BODY = {"horizontal_offset": 0.05, "thickness": 0.1, "vertical_margin": 0.03}
DISTANCE = (0.3, 1.1)
THETA_DEG = (-60.0, 60.0)
WALL_T = 0.1                # wall thickness
EPS = 0.02                  # overlap between pieces of one wall (avoids shared vertices)


# ----------------------------------------------------------------------------------------
# Mesh construction
# ----------------------------------------------------------------------------------------

def _polygon_area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def extrude(poly, axis, lo, hi):
    """Closed convex prism: convex polygon ``poly`` (K,2) extruded along ``axis`` from lo to hi.

    The polygon coordinates are the two other axes in cyclic order (x: (y,z), y: (z,x),
    z: (x,y)).  Returns (vertices (2K,3), triangles (4K-4,3)) with outward orientation.
    """
    poly = np.asarray(poly, dtype=float)
    if _polygon_area(poly) < 0:
        poly = poly[::-1]
    if not hi > lo:
        raise ValueError("extrude: hi must exceed lo")
    k = len(poly)
    ia, ib = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    iw = {"x": 0, "y": 1, "z": 2}[axis]
    verts = np.zeros((2 * k, 3))
    for level, w in enumerate((lo, hi)):
        verts[level * k:(level + 1) * k, ia] = poly[:, 0]
        verts[level * k:(level + 1) * k, ib] = poly[:, 1]
        verts[level * k:(level + 1) * k, iw] = w
    tris = []
    for i in range(1, k - 1):
        tris.append((0, i + 1, i))              # bottom cap, normal -axis
        tris.append((k, k + i, k + i + 1))      # top cap, normal +axis
    for i in range(k):
        j = (i + 1) % k
        tris.append((i, j, k + j))
        tris.append((i, k + j, k + i))
    shell = (verts, np.array(tris, dtype=np.int64))
    _assert_outward(shell)
    return shell


def box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    rect = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
    return extrude(rect, "z", lo[2], hi[2])


def _assert_outward(shell):
    verts, tris = shell
    centre = verts.mean(axis=0)
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    normal = np.cross(b - a, c - a)
    assert np.all(np.einsum("ij,ij->i", normal, (a + b + c) / 3 - centre) > 0), "inward face"


def wall_with_hole(x0, yr, zr, hole_y, bottom, top):
    """A wall x in [x0, x0+WALL_T], y in yr, z in zr, with a hole between the vertical lines
    y = hole_y[0], hole_y[1] and the straight edges z = bottom(y) (below) and z = top(y) (above).
    Four convex pieces: full-height blocks left and right of the hole, and a piece below and
    above it that reach EPS into the side blocks."""
    yl, yh = hole_y
    ya, yb = yl - EPS, yh + EPS
    x1 = x0 + WALL_T
    shells = [box((x0, yr[0], zr[0]), (x1, yl, zr[1])),
              box((x0, yh, zr[0]), (x1, yr[1], zr[1]))]
    rect = [(ya, zr[0]), (yb, zr[0]), (yb, zr[1]), (ya, zr[1])]
    below = _clip(rect, lambda q: bottom(q[0]) - q[1])    # z <= bottom(y)
    above = _clip(rect, lambda q: q[1] - top(q[0]))       # z >= top(y)
    for piece in (below, above):
        if len(piece) >= 3 and abs(_polygon_area(np.array(piece))) > 1e-9:
            shells.append(extrude(piece, "x", x0, x1))
    return shells


def _clip(poly, f):
    """The part of a convex polygon where the affine function f >= 0 (Sutherland-Hodgman)."""
    out = []
    for i, cur in enumerate(poly):
        prev = poly[i - 1]
        fc, fp = f(cur), f(prev)
        if (fc >= 0) != (fp >= 0):
            t = fp / (fp - fc)
            out.append((prev[0] + t * (cur[0] - prev[0]), prev[1] + t * (cur[1] - prev[1])))
        if fc >= 0:
            out.append(cur)
    return out


def ground(bounds, extra=2.0):
    lo, hi = bounds
    return [box((lo[0] - extra, lo[1] - extra, -0.1), (hi[0] + extra, hi[1] + extra, 0.0))]


def shells_to_triangles(shells):
    """(N,3,3) float32 triangle array of a list of shells."""
    return np.concatenate([v[t] for v, t in shells]).astype(np.float32)


def stl_bytes(tris32):
    tris32 = np.asarray(tris32, dtype=np.float32)
    t64 = tris32.astype(np.float64)
    n = np.cross(t64[:, 1] - t64[:, 0], t64[:, 2] - t64[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    rec = np.zeros(len(tris32), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                ("attr", "<u2")]))
    rec["n"] = n.astype(np.float32)
    rec["v"] = tris32
    return STL_HEADER.ljust(80, b" ") + struct.pack("<I", len(tris32)) + rec.tobytes()


def read_stl(path):
    """Triangles (N,3,3) float64 of a binary STL file."""
    with open(path, "rb") as f:
        data = f.read()
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * count:
        raise ValueError(f"{path}: not a binary STL with {count} triangles")
    rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                              ("attr", "<u2")]), count=count, offset=84)
    return rec["v"].astype(np.float64)


def mesh_topology(tris):
    """Vertex ids (N,3), shell id per triangle and whether the triangle soup is closed (vertices
    identified by exact coordinates)."""
    flat = np.ascontiguousarray(tris.reshape(-1, 3))
    _, ids = np.unique(flat, axis=0, return_inverse=True)
    ids = ids.reshape(-1, 3)
    return ids, shell_ids(ids), is_closed(ids)


def is_closed(ids):
    """True if every directed edge of the triangles ``ids`` (N,3 vertex ids) is used exactly
    once and its reverse once: closed and consistently oriented."""
    directed = np.concatenate([ids[:, [0, 1]], ids[:, [1, 2]], ids[:, [2, 0]]])
    keys, counts = np.unique(directed, axis=0, return_counts=True)
    present = {tuple(k) for k in keys.tolist()}
    return bool(np.all(counts == 1)) and all((b, a) in present for a, b in present)


def shell_ids(ids):
    """The shell (connected component: triangles linked by shared vertices) of each triangle of
    ``ids`` (N,3 vertex ids), numbered 0, 1, ...; union-find over the vertex ids."""
    parent = list(range(int(ids.max()) + 1))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for a, b, c in ids.tolist():
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    roots = np.array([find(a) for a in ids[:, 0].tolist()])
    _, shell = np.unique(roots, return_inverse=True)
    return shell


def signed_volumes(tris, shell):
    v = np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])) / 6.0
    return np.bincount(shell, weights=v)


# ----------------------------------------------------------------------------------------
# Formation geometry
# ----------------------------------------------------------------------------------------

def state_to_uavs(state_deg):
    """state [x, y, z, yaw_deg, d, theta_deg] -> (centre, p1, p2, yaw_rad, theta_rad)."""
    x, y, z, yaw_deg, d, theta_deg = [float(v) for v in state_deg]
    yaw, th = math.radians(yaw_deg), math.radians(theta_deg)
    c = np.array([x, y, z])
    h = 0.5 * d * np.array([math.cos(th) * math.cos(yaw), math.cos(th) * math.sin(yaw),
                            math.sin(th)])
    return c, c + h, c - h, yaw, th


def _solve_sinhc(k):
    """A > 0 with sinh(A)/A = k (k > 1)."""
    if not k > 1.0:
        raise ValueError("rope is taut or too short for the UAV distance")
    a_hi = 1.0
    while math.sinh(a_hi) / a_hi < k:
        a_hi *= 2.0
    a = a_hi  # Newton from the right of the root converges monotonically (convex, increasing)
    for _ in range(200):
        g = math.sinh(a) - k * a
        step = g / (math.cosh(a) - k)
        a -= step
        if abs(step) < 1e-15 * max(1.0, a):
            break
    return a


def catenary_params(p1, p2, rope_length):
    """(a, b, c, dh, unit horizontal p1->p2) of f(u) = a cosh((u-b)/a) + c, u from p1."""
    dxy = p2[:2] - p1[:2]
    dh = float(np.hypot(dxy[0], dxy[1]))
    dz = float(p2[2] - p1[2])
    if dh < 1e-9:
        raise ValueError("UAVs vertically aligned: catenary undefined")
    if rope_length ** 2 - dz ** 2 <= dh ** 2:
        raise ValueError("rope shorter than the UAV distance")
    k = math.sqrt(rope_length ** 2 - dz ** 2) / dh
    big_a = _solve_sinhc(k)
    a = dh / (2.0 * big_a)
    b = dh / 2.0 - a * math.atanh(dz / rope_length)
    c = float(p1[2]) - a * math.cosh(-b / a)
    return a, b, c, dh, dxy / dh


def catenary_points(p1, p2, rope_length, n=ROPE_SAMPLES):
    a, b, c, dh, ehat = catenary_params(p1, p2, rope_length)
    u = np.linspace(0.0, dh, n)
    pts = np.empty((n, 3))
    pts[:, :2] = p1[:2] + u[:, None] * ehat
    pts[:, 2] = a * np.cosh((u - b) / a) + c
    return pts


def _hull2d(points):
    """Convex hull (CCW, no repeated end point) of 2-D points (monotone chain)."""
    pts = sorted(set(map(tuple, np.round(points, 12).tolist())))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


class Body:
    """Safety body of a formation state: polygon P (K,2) in the vertical plane, coordinates
    (s, z - c_z) with s along e = (cos yaw, sin yaw, 0) from the centre, extruded +-w along
    n = (-sin yaw, cos yaw, 0)."""

    def __init__(self, state_deg, sc, inflate=0.0, minimal=False):
        c, p1, p2, yaw, _ = state_to_uavs(state_deg)
        self.c = c
        self.e = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        self.n = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        r = sc["uav_radius"] + inflate
        body = sc["body"]
        vm = body["vertical_margin"] + inflate
        ho = body["horizontal_offset"]
        self.w = max(body["thickness"] / 2.0, sc["uav_radius"]) + inflate
        a, b, cc, dh, _ = catenary_params(p1, p2, sc["rope_length"])
        u = np.linspace(0.0, dh, HULL_ROPE_SAMPLES)
        z = a * np.cosh((u - b) / a) + cc
        # chords of the convex rope lie above it by at most max|f''| du^2 / 8
        du = dh / (HULL_ROPE_SAMPLES - 1)
        chord_err = max(math.cosh((0 - b) / a), math.cosh((dh - b) / a)) / a * du * du / 8
        if minimal:   # chords inside the hull: the polygon stays inside the stated body
            chord_err = 0.0
        rope = np.column_stack([dh / 2 - u, z - vm - chord_err - c[2]])
        if minimal:   # inscribed disc polygon: never larger than the stated body
            rad = r
        else:         # circumscribed: never smaller
            rad = r / math.cos(math.pi / DISC_SIDES)
        ang = 2 * math.pi * (np.arange(DISC_SIDES) + 0.5) / DISC_SIDES
        disc = rad * np.column_stack([np.cos(ang), np.sin(ang)])
        # the seed's mounts pushed outward horizontally by horizontal_offset (P_left, P_right)
        mounts = np.array([[dh / 2 + ho, p1[2] - c[2]], [-dh / 2 - ho, p2[2] - c[2]]])
        pts = [rope, disc + [dh / 2, p1[2] - c[2]], disc + [-dh / 2, p2[2] - c[2]], mounts]
        self.poly = _hull2d(np.concatenate(pts))
        edges = np.roll(self.poly, -1, axis=0) - self.poly
        nrm = np.column_stack([edges[:, 1], -edges[:, 0]])
        self.normals = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        self.pmax = np.einsum("ij,ij->i", self.normals, self.poly)   # support along normals

    def to_local(self, pts):
        rel = pts - self.c
        return rel @ self.e, rel @ self.n, rel[..., 2]

    def contains(self, pts):
        s, n, z = self.to_local(pts)
        q = np.stack([s, z], axis=-1)
        inside = np.all(q @ self.normals.T <= self.pmax + 1e-12, axis=-1)
        return inside & (np.abs(n) <= self.w)


def winding_numbers(points, tris):
    """Generalised winding number of each point w.r.t. an outward-oriented triangle soup."""
    a = tris[None, :, 0, :] - points[:, None, :]
    b = tris[None, :, 1, :] - points[:, None, :]
    c = tris[None, :, 2, :] - points[:, None, :]
    la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
    det = np.einsum("pti,pti->pt", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("pti,pti->pt", a, b) * lc
           + np.einsum("pti,pti->pt", a, c) * lb + np.einsum("pti,pti->pt", b, c) * la)
    return np.sum(2.0 * np.arctan2(det, den), axis=1) / (4.0 * math.pi)


def point_triangle_distance(points, tris):
    """(M,N) Euclidean distances of M points to N triangles."""
    p = points[:, None, :]
    a, b, c = tris[None, :, 0], tris[None, :, 1], tris[None, :, 2]
    ab, ac = b - a, c - a
    nrm = np.cross(ab, ac)
    nn = np.einsum("mti,mti->mt", nrm, nrm)[..., None]
    ap = p - a
    dist_plane = np.einsum("mti,mti->mt", ap, nrm) / np.sqrt(nn[..., 0])
    proj = p - (np.einsum("mti,mti->mt", ap, nrm)[..., None] / nn) * nrm
    # barycentric coordinates of the projection
    v0, v1, v2 = ab, ac, proj - a
    d00 = np.einsum("mti,mti->mt", v0, v0)
    d01 = np.einsum("mti,mti->mt", v0, v1)
    d11 = np.einsum("mti,mti->mt", v1, v1)
    d20 = np.einsum("mti,mti->mt", v2, v0)
    d21 = np.einsum("mti,mti->mt", v2, v1)
    den = d00 * d11 - d01 * d01
    bv = (d11 * d20 - d01 * d21) / den
    bw = (d00 * d21 - d01 * d20) / den
    inside = (bv >= 0) & (bw >= 0) & (bv + bw <= 1)

    def seg(p0, p1):
        d = p1 - p0
        t = np.clip(np.einsum("mti,mti->mt", p - p0, d) / np.einsum("mti,mti->mt", d, d),
                    0.0, 1.0)
        return np.linalg.norm(p - (p0 + t[..., None] * d), axis=-1)
    edge = np.minimum(np.minimum(seg(a, b), seg(b, c)), seg(c, a))
    return np.where(inside, np.abs(dist_plane), edge)


class Obstacles:
    """All obstacle triangles of a scenario (world frame) plus per-shell reference data."""

    def __init__(self, tris):
        self.tris = np.asarray(tris, dtype=np.float64)
        _, shell, _ = mesh_topology(self.tris)
        self.shell_vertex = np.array([self.tris[np.argmax(shell == i), 0]
                                      for i in range(shell.max() + 1)])
        self.lo = self.tris.min(axis=1)
        self.hi = self.tris.max(axis=1)

    def signed_clearance(self, points):
        """Distance of each point to the surface, negative inside a shell."""
        d = point_triangle_distance(points, self.tris).min(axis=1)
        inside = winding_numbers(points, self.tris) > 0.5
        return np.where(inside, -d, d)

    def body_collides(self, body):
        """True if the prism of ``body`` intersects a triangle or lies inside a closed shell
        (or contains one)."""
        poly, w = body.poly, body.w
        # broad phase: axis-aligned box of the prism
        corners = np.array([body.c + body.e * s + body.n * t + [0, 0, z]
                            for s in (poly[:, 0].min(), poly[:, 0].max())
                            for t in (-w, w) for z in (poly[:, 1].min(), poly[:, 1].max())])
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        near = np.all((self.hi >= lo) & (self.lo <= hi), axis=1)
        if np.any(near):
            if _prism_hits_triangles(body, self.tris[near]):
                return True
        if np.any(body.contains(self.shell_vertex)):
            return True
        ref = body.c + body.e * poly[:, 0].mean() + np.array([0, 0, poly[:, 1].mean()])
        return bool(winding_numbers(ref[None], self.tris)[0] > 0.5)


def _prism_hits_triangles(body, tris):
    """Exact test of prism P x [-w, w] against triangles: clip each triangle to the slab
    |n| <= w, project into the body plane and run 2-D SAT against P (candidate axes: P's edge
    normals and the normals of all pairs of clipped points, a superset of the clip polygon's
    edge normals)."""
    s, n, z = body.to_local(tris)                         # (M,3) each
    w = body.w
    cand = [np.stack([s, z], -1)]                          # vertices
    valid = [np.abs(n) <= w]
    for i, j in ((0, 1), (1, 2), (2, 0)):
        dn = n[:, j] - n[:, i]
        for plane in (-w, w):
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (plane - n[:, i]) / dn
            ok = (dn != 0) & (t >= 0) & (t <= 1)
            t = np.where(ok, t, 0.0)
            cand.append(np.stack([s[:, i] + t * (s[:, j] - s[:, i]),
                                  z[:, i] + t * (z[:, j] - z[:, i])], -1)[:, None, :])
            valid.append(ok[:, None])
    q = np.concatenate(cand, axis=1)                       # (M,9,2)
    qv = np.concatenate(valid, axis=1)                     # (M,9)
    any_valid = qv.any(axis=1)
    if not np.any(any_valid):
        return False
    q, qv = q[any_valid], qv[any_valid]
    big = 1e30
    # axes: P's outward normals
    proj = q @ body.normals.T                              # (M,9,K)
    qmin = np.where(qv[..., None], proj, big).min(axis=1)  # (M,K)
    sep = np.any(qmin > body.pmax[None, :], axis=1)
    # axes: normals of pairs of clip points
    ii, jj = np.triu_indices(q.shape[1], 1)
    dvec = q[:, jj] - q[:, ii]                             # (M,36,2)
    ax = np.stack([dvec[..., 1], -dvec[..., 0]], -1)
    axv = qv[:, ii] & qv[:, jj] & (np.linalg.norm(ax, axis=-1) > 1e-12)
    pp = np.einsum("mai,ki->mak", ax, body.poly)           # (M,36,K)
    pq = np.einsum("mai,mbi->mab", ax, q)                  # (M,36,9)
    pq_min = np.where(qv[:, None, :], pq, big).min(axis=2)
    pq_max = np.where(qv[:, None, :], pq, -big).max(axis=2)
    sep2 = axv & ((pq_min > pp.max(axis=2)) | (pq_max < pp.min(axis=2)))
    sep |= sep2.any(axis=1)
    return bool(np.any(~sep))


# ----------------------------------------------------------------------------------------
# Checks
# ----------------------------------------------------------------------------------------

def rope_point_margin(sc):
    return max(sc["body"]["vertical_margin"], sc["body"]["thickness"] / 2.0)


def point_check(sc, obst, state):
    """Point check of one state: (ok, uav clearance - radius, rope clearance - margin, worst
    signed clearance of UAV centres and rope points with zero margins)."""
    _, p1, p2, _, _ = state_to_uavs(state)
    rope = catenary_points(p1, p2, sc["rope_length"])
    sc_uav = obst.signed_clearance(np.array([p1, p2]))
    sc_rope = obst.signed_clearance(rope)
    uav_slack = sc_uav.min() - sc["uav_radius"]
    rope_slack = sc_rope.min() - rope_point_margin(sc)
    raw = min(sc_uav.min(), sc_rope.min())
    return bool(uav_slack >= 0 and rope_slack >= 0), uav_slack, rope_slack, raw


def state_ok(sc, obst, state, inflate=0.0, minimal=False):
    return not obst.body_collides(Body(state, sc, inflate=inflate, minimal=minimal))


def in_ranges(sc, state):
    """Centre within bounds, d and theta within their ranges (sc: generator or YAML dict)."""
    b = sc["bounds"]
    lo, hi = (b["min"], b["max"]) if isinstance(b, dict) else b
    return (all(lo[i] <= state[i] <= hi[i] for i in range(3))
            and sc["distance"][0] <= state[4] <= sc["distance"][1]
            and sc["theta_deg"][0] <= state[5] <= sc["theta_deg"][1])


def interpolate(a, b, t):
    """Straight interpolation in state space (yaw along the shorter arc)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    out = a + t * (b - a)
    dyaw = (b[3] - a[3] + 180.0) % 360.0 - 180.0
    out[3] = a[3] + t * dyaw
    return out


def densify(waypoints, step_m=0.01, step_deg=1.0):
    states = [np.asarray(waypoints[0], float)]
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        a, b = np.asarray(a, float), np.asarray(b, float)
        dyaw = abs((b[3] - a[3] + 180.0) % 360.0 - 180.0)
        n = max(1, int(math.ceil(max(np.linalg.norm(b[:3] - a[:3]) / step_m,
                                     abs(b[4] - a[4]) / step_m,
                                     dyaw / step_deg, abs(b[5] - a[5]) / step_deg))))
        states.extend(interpolate(a, b, t) for t in np.arange(1, n + 1) / n)
    return states


def load_obstacles(scenario_dir, sc):
    tris = []
    for ob in sc["obstacles"]:
        t = read_stl(os.path.join(scenario_dir, ob["mesh"]))
        roll, pitch, yaw = (math.radians(v) for v in ob.get("rpy_deg", [0, 0, 0]))
        cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                                  math.sin(pitch), math.cos(yaw), math.sin(yaw))
        rot = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                        [-sp, cp * sr, cp * cr]])          # Rz(yaw) Ry(pitch) Rx(roll)
        t = float(ob.get("scale", 1.0)) * t @ rot.T + np.asarray(ob.get("position", [0, 0, 0]))
        tris.append(t)
    return Obstacles(np.concatenate(tris))


def check_endpoints(sc, obst):
    """Start/goal report lines and overall ok flag."""
    lines, ok = [], True
    for key in ("start", "goal"):
        st = sc[key]
        pok, uav_slack, rope_slack, _ = point_check(sc, obst, st)
        bok = state_ok(sc, obst, st)
        rok = in_ranges(sc, st)
        ok &= pok and bok and rok
        lines.append(f"  {key} {fmt_state(st)}: {'FREE' if pok and bok and rok else 'FAIL'} "
                     f"(UAV clearance - radius {uav_slack:+.3f} m, rope clearance - margin "
                     f"{rope_slack:+.3f} m, body {'free' if bok else 'COLLIDES'}, "
                     f"{'within' if rok else 'OUTSIDE'} bounds/ranges)")
    return ok, lines


def fmt_state(st):
    return "[" + ", ".join(f"{v:g}" for v in np.round(np.asarray(st, float), 3)) + "]"


def passage_box(sc, passage):
    """6-D sampling box: the passage's centre box with the full yaw, d and theta ranges."""
    lo = list(passage[0]) + [0.0, sc["distance"][0], sc["theta_deg"][0]]
    hi = list(passage[1]) + [360.0, sc["distance"][1], sc["theta_deg"][1]]
    return np.array(lo, float), np.array(hi, float)


def sample_free(sc, obst, lo, hi, n, rng, minimal=False):
    """The collision-free ones among n uniform samples of the box lo..hi (6-D)."""
    out = []
    for _ in range(n):
        s = lo + rng.random(6) * (hi - lo)
        if state_ok(sc, obst, s, minimal=minimal):
            out.append(s)
    return out


def check_scenario(spec, scenario_dir, samples):
    sc = spec["yaml"]
    obst = load_obstacles(scenario_dir, sc)
    print(f"[{sc['name']}] demands: {spec['demands']}")
    ok = True
    for ob in sc["obstacles"]:
        t = read_stl(os.path.join(scenario_dir, ob["mesh"]))
        _, shell, closed = mesh_topology(t)
        vol = signed_volumes(t, shell)
        good = closed and bool(np.all(vol > 0))
        ok &= good
        print(f"  mesh {ob['mesh']}: {len(t)} triangles, {shell.max() + 1} closed shells, "
              f"{'closed+outward' if good else 'NOT CLOSED/ORIENTED'}, volume {vol.sum():.3f} m^3")
    eok, lines = check_endpoints(sc, obst)
    ok &= eok
    print("\n".join(lines))
    # naive path
    ts = np.linspace(0.0, 1.0, 201)
    naive = [interpolate(sc["start"], sc["goal"], t) for t in ts]
    pt = [point_check(sc, obst, s) for s in naive]
    p_hit = np.array([not p[0] for p in pt])
    raw = np.array([p[3] for p in pt])
    b_hit = np.array([not state_ok(sc, obst, s, minimal=True) for s in naive])
    if spec["naive_collides"]:
        ok &= bool(p_hit.any() and b_hit.any())
    if p_hit.any() or b_hit.any():
        first = ts[np.argmax(b_hit)] if b_hit.any() else float("nan")
        print(f"  naive path COLLIDES: point check on {p_hit.mean():.0%} of it, deepest "
              f"{-raw.min():.3f} m penetration with zero margins (UAV centre/rope point "
              f"{'inside an obstacle' if raw.min() < 0 else 'outside'}); minimal body on "
              f"{b_hit.mean():.0%}, first at t={first:.3f} {fmt_state(naive[np.argmax(b_hit)])}")
    else:
        print("  naive path is collision-free")
    # witness
    dense = densify(spec["witness"])
    bad = [s for s in dense if not (in_ranges(sc, s)
                                    and state_ok(sc, obst, s, inflate=WITNESS_INFLATION))]
    ok &= not bad
    print(f"  witness path ({len(spec['witness'])} waypoints, {len(dense)} states at 1 cm/1 deg):"
          f" {'collision-free' if not bad else 'COLLIDES at ' + fmt_state(bad[0])} with the "
          f"body inflated by {WITNESS_INFLATION} m")
    # what the passage demands: single-DOF sweeps at the crux
    crux = np.asarray(spec["crux"], float)
    names = ("x", "y", "z", "yaw", "d", "theta")
    spans = {"x": 0.3, "y": 0.6, "z": 0.6, "yaw": 180.0, "d": None, "theta": None}
    parts = []
    for i, nm in enumerate(names):
        if nm == "d":
            vals = np.linspace(*sc["distance"], 81)
        elif nm == "theta":
            vals = np.linspace(*sc["theta_deg"], 121)
        else:
            vals = crux[i] + np.linspace(-spans[nm], spans[nm], 121)
        free = []
        for v in vals:
            s = crux.copy()
            s[i] = v
            free.append(state_ok(sc, obst, s))
        free = np.array(free)
        if not free.any():
            parts.append(f"{nm}: none")
            continue
        # interval containing the crux value
        idx = int(np.argmin(np.abs(vals - crux[i])))
        lo_i = hi_i = idx
        while lo_i > 0 and free[lo_i - 1]:
            lo_i -= 1
        while hi_i < len(vals) - 1 and free[hi_i + 1]:
            hi_i += 1
        unit = "" if nm in ("yaw", "theta") else " m"
        edge_lo = "" if lo_i > 0 else "<="
        edge_hi = "" if hi_i < len(vals) - 1 else ">="
        parts.append(f"{nm} in [{edge_lo}{vals[lo_i]:.3g}, {edge_hi}{vals[hi_i]:.3g}]{unit}")
    print(f"  at the crux {fmt_state(crux)} each DOF alone may vary: " + "; ".join(parts))
    # uniform samples over the passage cross-section, and the blocking claims
    if samples > 0:
        rng = np.random.default_rng(12345)
        lo6, hi6 = passage_box(sc, spec["passage"])
        free = sample_free(sc, obst, lo6, hi6, samples, rng)
        line = (f"  passage x,y,z {fmt_state(lo6[:3])}..{fmt_state(hi6[:3])}, {samples} uniform "
                f"samples over all yaw/d/theta: {len(free) / samples:.2%} free")
        if free:
            f = np.array(free)
            yaw = f[:, 3] % 360.0
            th = f[:, 5].copy()
            flip = yaw >= 180.0             # (yaw+180, -theta) is the same formation
            yaw[flip] -= 180.0
            th[flip] *= -1
            line += (f"; those have d {f[:, 4].min():.2f}..{f[:, 4].max():.2f} m, yaw (mod 180) "
                     f"{yaw.min():.0f}..{yaw.max():.0f}, theta {th.min():.0f}..{th.max():.0f}")
        print(line)
        for text, lo, hi in spec["claims"]:
            n_free = len(sample_free(sc, obst, np.asarray(lo, float), np.asarray(hi, float),
                                     samples, rng, minimal=True))
            ok &= n_free == 0
            print(f"  claim: {text}: {n_free} of {samples} samples free "
                  f"({'holds' if n_free == 0 else 'VIOLATED'}; minimal body)")
    print(f"  => {'OK' if ok else 'FAILED'}")
    return ok


# ----------------------------------------------------------------------------------------
# Scenarios
# ----------------------------------------------------------------------------------------

def base_yaml(name, bounds, start, goal, obstacles, time_limit_s=10.0, seed=1):
    return {
        "name": name,
        "rope_length": ROPE_LENGTH,
        "uav_radius": UAV_RADIUS,
        "body": dict(BODY),
        "bounds": (list(bounds[0]), list(bounds[1])),
        "distance": list(DISTANCE),
        "theta_deg": list(THETA_DEG),
        "obstacles": [{"mesh": m, "position": [0.0, 0.0, 0.0], "rpy_deg": [0.0, 0.0, 0.0],
                       "scale": 1.0} for m in obstacles],
        "start": list(start),
        "goal": list(goal),
        "planner": {"algorithm": "rrt", "time_limit_s": time_limit_s, "seed": seed,
                    "simplify": True},
    }


def _profile(yml, state):
    """Body polygon (s, z - c_z) of a state, for placing crux states."""
    return Body(state, yml).poly


# Geometry parameters (tuned with --check; see the printed sweeps).
P = {
    "tunnel": {"floor": 0.55, "ceiling": 1.45, "half_width": 0.55, "length": 2.0},
    "inclined_hole": {"alpha_deg": 45.0, "height": 0.70, "width": 1.3, "z0": 1.3,
                      "thickness": 0.5, "dc": 1.0,
                      "bounds": ((-1.0, -0.5, 1.0), (1.1, 0.5, 1.8))},
    "yaw_slot": {"half_width": 0.14, "z": (0.5, 2.0)},
    "sag_gap": {"height": 0.52, "half_width": 0.8, "zb": 1.0, "dc": 1.05,
                "bounds": ((-1.1, -0.9, 1.0), (1.2, 0.9, 1.8))},
    "corridor_turn": {"half_width": 0.24, "z": 1.2},
}


def scenario_tunnel():
    g = P["tunnel"]
    bounds = ((-1.5, -3.0, 0.0), (3.5, 3.0, 3.0))
    floor_z, ceil_z, hw, length = g["floor"], g["ceiling"], g["half_width"], g["length"]
    shells = wall_with_hole(0.0, (-4.0, 4.0), (0.0, 4.0), (-hw, hw),
                            lambda y: floor_z, lambda y: ceil_z)           # bulkhead
    shells += [box((0.0, -hw - 0.1, floor_z - 0.1), (length, hw + 0.1, floor_z)),
               box((0.0, -hw - 0.1, ceil_z), (length, hw + 0.1, ceil_z + 0.1)),
               box((0.0, -hw - 0.1, floor_z - EPS), (length, -hw, ceil_z + EPS)),
               box((0.0, hw, floor_z - EPS), (length, hw + 0.1, ceil_z + EPS))]
    start = [-1.0, 1.2, 1.9, 90.0, 0.7, 0.0]
    goal = [3.0, -1.2, 0.8, 90.0, 0.7, 0.0]
    inside = (0.3, length - 0.3)
    return {
        "yaml": base_yaml("tunnel", bounds, start, goal, ["ground.stl", "tunnel.stl"]),
        "meshes": {"ground.stl": ground(bounds), "tunnel.stl": shells},
        "demands": (f"position: a {length:g} m tunnel, inner {2 * hw:g} m wide x "
                    f"{ceil_z - floor_z:g} m high, behind a bulkhead spanning the bounds; start "
                    "above-left of the mouth, goal below-right of the exit; inside, the centre "
                    "must stay within z 0.78..1.38 m and |y| <= 0.47 m (at d = 0.7 m across: z "
                    "1.03..1.37, |y| <= 0.12) for 2 m. Yaw is not forced: turning the UAV line "
                    "along the tunnel only narrows the body; across it, d <= 0.94 m"),
        "naive_collides": True,
        "witness": [start, [-0.6, 0.0, 1.2, 90.0, 0.7, 0.0], [2.4, 0.0, 1.2, 90.0, 0.7, 0.0],
                    goal],
        "crux": [1.0, 0.0, 1.2, 90.0, 0.7, 0.0],
        "passage": ((0.9, -0.6, 0.5), (1.1, 0.6, 1.5)),
        "claims": [
            ("inside the tunnel the centre is never above z = 1.38",
             [inside[0], -hw, 1.38, 0, 0.3, -60], [inside[1], hw, ceil_z, 360, 1.1, 60]),
            ("inside the tunnel the centre is never below z = 0.78",
             [inside[0], -hw, floor_z, 0, 0.3, -60], [inside[1], hw, 0.78, 360, 1.1, 60]),
            ("inside the tunnel |y| never exceeds 0.47",
             [inside[0], 0.47, floor_z, 0, 0.3, -60], [inside[1], hw, ceil_z, 360, 1.1, 60]),
        ],
    }


def scenario_inclined_hole():
    g = P["inclined_hole"]
    bounds = g["bounds"]
    alpha_deg = g["alpha_deg"]
    ta = math.tan(math.radians(alpha_deg))
    hh, hw, z0 = g["height"] / 2, g["width"] / 2, g["z0"]
    shells = wall_with_hole(0.0, (-3.5, 3.5), (0.0, 3.5), (-hw, hw),
                            lambda y: z0 - hh + y * ta, lambda y: z0 + hh + y * ta)
    start = [-0.9, 0.0, 1.3, 90.0, 0.35, 0.0]
    goal = [1.0, 0.0, 1.3, 90.0, 0.35, 0.0]
    yml = base_yaml("inclined_hole", bounds, start, goal, ["ground.stl", "inclined_hole.stl"],
                    time_limit_s=30.0)
    yml["body"]["thickness"] = g["thickness"]
    # crux: the body centred in the hole, in the sheared frame (y, z - y tan(alpha))
    dc = g["dc"]
    prof = _profile(yml, [0.0, 0.0, 0.0, 90.0, dc, alpha_deg])
    yc = -(prof[:, 0].min() + prof[:, 0].max()) / 2
    q = prof[:, 1] - (prof[:, 0] + yc) * ta
    zc = z0 - (q.min() + q.max()) / 2
    crux = [0.05, round(yc, 3), round(zc, 3), 90.0, dc, alpha_deg]
    slab_lo, slab_hi = [0.0, bounds[0][1], bounds[0][2]], [WALL_T, bounds[1][1], bounds[1][2]]
    return {
        "yaml": yml,
        "meshes": {"ground.stl": ground(bounds), "inclined_hole.stl": shells},
        "demands": (f"d and theta: a {g['width']:g} m wide parallelogram hole, "
                    f"{g['height']:g} m high, top/bottom edges slanted {alpha_deg:g} deg, in a "
                    "wall; start/goal hang the rope deep (d = 0.35 m, theta = 0). No pose with "
                    "|theta| < 30 deg or d < 0.4 m fits in the wall (strictly d >= ~0.47 m at "
                    "theta = 45 deg) and the clearance grows with d (at d = 1.0 m: theta 38..52 "
                    "deg, z +-0.09 m, yaw 90 +-33 deg). The body is 0.5 m thick (rope-swing "
                    "allowance), so the hole cannot be threaded lengthwise"),
        "naive_collides": True,
        "witness": [start, [-0.5, yc, zc, 90.0, 0.35, 0.0], [-0.5] + crux[1:], [0.6] + crux[1:],
                    [0.6, yc, zc, 90.0, 0.35, 0.0], goal],
        "crux": crux,
        "passage": (slab_lo, slab_hi),
        "claims": [
            ("in the wall theta is never within +-30 deg of level",
             slab_lo + [0, 0.3, -30], slab_hi + [360, 1.1, 30]),
            ("in the wall theta is never within +-30 deg of level, even at d >= 0.9 m",
             slab_lo + [0, 0.9, -30], slab_hi + [360, 1.1, 30]),
            ("in the wall d is never below 0.4 m",
             slab_lo + [0, 0.3, -60], slab_hi + [360, 0.4, 60]),
            ("in the wall the UAV line never points along the passage (yaw 0 +- 30 deg)",
             slab_lo + [-30, 0.3, -60], slab_hi + [30, 1.1, 60]),
        ],
    }


def scenario_yaw_slot():
    g = P["yaw_slot"]
    bounds = ((-1.5, -1.5, 0.3), (1.6, 1.5, 2.3))
    hw, (zlo, zhi) = g["half_width"], g["z"]
    shells = wall_with_hole(0.0, (-3.5, 3.5), (0.0, 3.5), (-hw, hw),
                            lambda y: zlo, lambda y: zhi)
    start = [-1.0, 0.0, 1.25, 90.0, 0.7, 0.0]
    goal = [1.1, 0.0, 1.25, 90.0, 0.7, 0.0]
    slab_lo, slab_hi = [0.0, bounds[0][1], bounds[0][2]], [WALL_T, bounds[1][1], bounds[1][2]]
    return {
        "yaml": base_yaml("yaw_slot", bounds, start, goal, ["ground.stl", "yaw_slot.stl"]),
        "meshes": {"ground.stl": ground(bounds), "yaw_slot.stl": shells},
        "demands": (f"yaw: a vertical slot {2 * hw:g} m wide x {zhi - zlo:g} m high in a wall; "
                    "start/goal have the UAV line across the slot (yaw 90); no d/theta makes the "
                    "across pose narrow enough (>= 0.31 m), so the formation must turn to within "
                    "~36 deg of lengthwise (yaw 0) before the wall, pass, and turn back"),
        "naive_collides": True,
        "witness": [start, [-1.0, 0.0, 1.25, 0.0, 0.7, 0.0], [1.1, 0.0, 1.25, 0.0, 0.7, 0.0],
                    goal],
        "crux": [0.05, 0.0, 1.25, 0.0, 0.7, 0.0],
        "passage": (slab_lo, slab_hi),
        "claims": [
            ("in the slot yaw (mod 180) is never within 40..140 deg",
             slab_lo + [40, 0.3, -60], slab_hi + [140, 1.1, 60]),
        ],
    }


def scenario_sag_gap():
    g = P["sag_gap"]
    bounds = g["bounds"]
    hw, zb, zt = g["half_width"], g["zb"], g["zb"] + g["height"]
    shells = wall_with_hole(0.0, (-3.5, 3.5), (0.0, 3.5), (-hw, hw),
                            lambda y: zb, lambda y: zt)
    yml0 = base_yaml("sag_gap", bounds, [0] * 6, [0] * 6, [])
    prof = _profile(yml0, [0.0, 0.0, 0.0, 90.0, g["dc"], 0.0])
    zc = round((zb + zt) / 2 - (prof[:, 1].min() + prof[:, 1].max()) / 2, 3)
    start = [-1.0, 0.0, zc, 90.0, 0.6, 0.0]
    goal = [1.1, 0.0, zc, 90.0, 0.6, 0.0]
    crux = [0.05, 0.0, zc, 90.0, g["dc"], 0.0]
    slab_lo, slab_hi = [0.0, bounds[0][1], bounds[0][2]], [WALL_T, bounds[1][1], bounds[1][2]]
    return {
        "yaml": base_yaml("sag_gap", bounds, start, goal, ["ground.stl", "sag_gap.stl"],
                          time_limit_s=20.0),
        "meshes": {"ground.stl": ground(bounds), "sag_gap.stl": shells},
        "demands": (f"d: a wide, low window ({2 * hw:g} m x {g['height']:g} m) in a wall; "
                    "start/goal carry the rope deep (d = 0.6 m, 0.49 m sag). No pose with "
                    "d < 0.75 m fits in the window (strictly d >= ~0.78 m, theta = 0); at d = "
                    "1.05 m the centre has z +-0.07 m and theta +-8 deg; yaw is free"),
        "naive_collides": True,
        "witness": [start, [-0.5, 0.0, zc, 90.0, 0.6, 0.0], [-0.5] + crux[1:], [0.6] + crux[1:],
                    [0.6, 0.0, zc, 90.0, 0.6, 0.0], goal],
        "crux": crux,
        "passage": (slab_lo, slab_hi),
        "claims": [
            ("in the window d is never below 0.75 m",
             slab_lo + [0, 0.3, -60], slab_hi + [360, 0.75, 60]),
        ],
    }


# Ladder-around-the-corner waypoints (x, y, yaw_deg) at d = 0.7 m, z = 1.2 m (found by a grid
# search over the body check inflated by 2.5 cm).
_LADDER = [(-0.6, 0.0, 0.0), (-0.5, 0.03, 20.0), (-0.38, 0.05, 25.0), (-0.28, 0.09, 30.0),
           (-0.24, 0.11, 35.0), (-0.18, 0.15, 40.0), (-0.16, 0.17, 45.0), (-0.14, 0.19, 50.0),
           (-0.12, 0.21, 55.0), (-0.12, 0.23, 65.0), (-0.12, 0.3, 90.0), (0.0, 0.8, 90.0)]


def scenario_corridor_turn():
    g = P["corridor_turn"]
    hw, far, top, zc = g["half_width"], 3.0, 3.5, g["z"]
    bounds = ((-2.0, -0.5, 0.0), (0.5, 2.0, 2.5))
    # free space: leg 1 along x (|y| <= hw, x <= hw), leg 2 along y (|x| <= hw, y >= -hw),
    # walls taller than the bounds plus the body
    shells = [box((-far, hw, 0.0), (-hw, far, top)),             # inner corner block
              box((-far, -far, 0.0), (far, -hw, top)),           # south wall block
              box((hw, -hw - EPS, 0.0), (far, far, top))]        # east wall block
    start = [-1.5, 0.0, zc, 0.0, 0.7, 0.0]
    goal = [0.0, 1.5, zc, 90.0, 0.7, 0.0]
    ladder = [[x, y, zc, yaw, 0.7, 0.0] for x, y, yaw in _LADDER]
    return {
        "yaml": base_yaml("corridor_turn", bounds, start, goal,
                          ["ground.stl", "corridor_turn.stl"], time_limit_s=20.0),
        "meshes": {"ground.stl": ground(bounds), "corridor_turn.stl": shells},
        "demands": (f"position with yaw: an L-shaped corridor {2 * hw:g} m wide between walls "
                    "taller than the bounds; start and goal point the UAV line along their legs "
                    "(yaw 0 and 90); at d = 0.7 m it can never lie across a leg (that needs "
                    "d cos(theta) <= ~0.32 m) and must swing 90 deg while the centre sweeps "
                    "around the inner corner (ladder around a corner); a level diagonal pose "
                    "fits only with d <= ~0.85 m"),
        "naive_collides": True,
        "witness": [start] + ladder + [goal],
        "crux": ladder[6],
        "passage": ((-hw, -hw, 0.6), (hw, hw, 2.0)),
        "claims": [
            ("in leg 1 the UAV line is never across the corridor (yaw 60..120) with d >= 0.7 m",
             [-1.5, -hw, 0.6, 60, 0.7, -60], [-0.6, hw, 2.0, 120, 1.1, 60]),
            ("at the corner the formation never stands diagonal (yaw 35..55) with d >= 0.95 m "
             "and |theta| <= 20 deg",
             [-0.6, -hw, 0.6, 35, 0.95, -20], [hw, 0.6, 2.0, 55, 1.1, 20]),
        ],
    }


SCENARIOS = [scenario_tunnel, scenario_inclined_hole, scenario_yaw_slot, scenario_sag_gap,
             scenario_corridor_turn]


# ----------------------------------------------------------------------------------------
# Output
# ----------------------------------------------------------------------------------------

def _num(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return repr(round(float(v), 6) + 0.0)


def _list(vs):
    return "[" + ", ".join(_num(v) for v in vs) + "]"


def yaml_text(sc, demands):
    b = sc["body"]
    p = sc["planner"]
    out = [
        "# Generated by scripts/make_scenarios.py -- edit the generator, not this file.",
        *textwrap.wrap(f"Demands: {demands}", 92, initial_indent="# ", subsequent_indent="#   "),
        "# Units: metres, degrees for *_deg and for yaw/theta in start/goal.",
        "# State: [x, y, z, yaw_deg, d, theta_deg] (formation centre, UAV-UAV yaw, distance,",
        "# elevation angle).",
        f"name: {sc['name']}",
        f"rope_length: {_num(sc['rope_length'])}",
        f"uav_radius: {_num(sc['uav_radius'])}",
        f"body: {{horizontal_offset: {_num(b['horizontal_offset'])}, thickness: "
        f"{_num(b['thickness'])}, vertical_margin: {_num(b['vertical_margin'])}}}",
        f"bounds: {{min: {_list(sc['bounds'][0])}, max: {_list(sc['bounds'][1])}}}",
        f"distance: {_list(sc['distance'])}",
        f"theta_deg: {_list(sc['theta_deg'])}",
        "obstacles:",
    ]
    for ob in sc["obstacles"]:
        out += [f"  - mesh: {ob['mesh']}",
                f"    position: {_list(ob['position'])}",
                f"    rpy_deg: {_list(ob['rpy_deg'])}",
                f"    scale: {_num(ob['scale'])}"]
    out += [f"start: {_list(sc['start'])}",
            f"goal: {_list(sc['goal'])}",
            f"planner: {{algorithm: {p['algorithm']}, time_limit_s: {_num(p['time_limit_s'])}, "
            f"seed: {_num(p['seed'])}, simplify: {_num(p['simplify'])}}}"]
    return "\n".join(out) + "\n"


def build_all():
    specs = [make() for make in SCENARIOS]
    for spec in specs:
        for fname, shells in spec["meshes"].items():
            tris = shells_to_triangles(shells)
            _, shell, closed = mesh_topology(tris.astype(np.float64))
            assert closed and shell.max() + 1 == len(shells), \
                f"{spec['yaml']['name']}/{fname}: shells share vertices or are open"
    return specs


def write_all(specs, out_dir):
    for spec in specs:
        d = os.path.join(out_dir, spec["yaml"]["name"])
        os.makedirs(d, exist_ok=True)
        for fname, shells in spec["meshes"].items():
            with open(os.path.join(d, fname), "wb") as f:
                f.write(stl_bytes(shells_to_triangles(shells)))
        with open(os.path.join(d, "scenario.yaml"), "w", encoding="utf-8", newline="\n") as f:
            f.write(yaml_text(spec["yaml"], spec["demands"]))


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(here, "..", "scenarios"),
                    help="output directory (default: scenarios/ of the repository)")
    ap.add_argument("--only", nargs="*", help="scenario names to generate")
    ap.add_argument("--check", action="store_true", help="run the independent geometry check")
    ap.add_argument("--list", action="store_true",
                    help="only print one line per scenario: what it demands (nothing written)")
    ap.add_argument("--samples", type=int, default=1000,
                    help="uniform passage samples per scenario for --check (0: skip)")
    args = ap.parse_args(argv)
    specs = build_all()
    if args.only:
        unknown = set(args.only) - {s["yaml"]["name"] for s in specs}
        if unknown:
            ap.error(f"unknown scenario(s): {', '.join(sorted(unknown))}")
        specs = [s for s in specs if s["yaml"]["name"] in args.only]
    if args.list:
        for spec in specs:
            print(f"{spec['yaml']['name']}: {spec['demands']}")
        return 0
    write_all(specs, args.out)
    if args.check:
        ok = True
        for spec in specs:
            ok &= check_scenario(spec, os.path.join(args.out, spec["yaml"]["name"]),
                                 args.samples)
        print("all scenarios OK" if ok else "SOME SCENARIOS FAILED")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
