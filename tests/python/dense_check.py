"""An independent dense check of a formation path, written from scratch in numpy.

It does NOT use the V body. A path ``(N, 6)`` of formation states ``[x, y, z, yaw, d, theta]``
is interpolated segment by segment (centre, d and theta linearly, yaw along the shorter arc)
so that neither UAV moves more than ``step_m`` (default 1 cm) between two checked states.
Every checked state must

* keep its centre inside the scene's bounds and d / theta inside their limits (d below the
  rope length),
* keep both UAV centres at least ``uav_radius`` from every obstacle triangle and outside every
  closed obstacle shell,
* keep every sampled rope point (``tp.rope_points``, 100 points: the catenary under test) at
  distance >= 0 from the triangles, i.e. outside every closed obstacle (ray crossings, below).

Distances are exact point-to-triangle distances (vectorised, Ericson's closest-point regions)
for the point/triangle pairs that survive a coarse spatial filter: a triangle is only looked
at for points inside its bounding box grown by ``reach_m``. Farther points are reported with
clearance ``reach_m`` (a lower bound). Inside tests cast rays along three generic directions
and count signed crossings with every closed shell (connected component of a mesh whose every
directed edge is used once and reversed once): a point is inside when that winding number is
non-zero for at least two of the three rays, so that a ray grazing an edge cannot flip a
verdict. Unlike plain parity over a whole file this is right where shells of one file overlap
(winding 2) and in cavities (an inward-facing inner shell cancels the outer one).

Only numpy, ``tetherplan.rope_points`` and the scenario generator's mesh topology
(``scripts/make_scenarios.py``: which triangles form a shell, whether it is closed) are used;
the UAV positions are computed here from the state
(``p1,2 = c ± (d/2)(cos θ cos ψ, cos θ sin ψ, sin θ)``).

    checker = DenseChecker.from_scene(scene)
    report = checker.check(path.formation)
    assert report.ok, report.summary()
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import os
import pathlib
import sys
from typing import List, Optional, Sequence, Tuple

import numpy as np

import tetherplan as tp

ROPE_SAMPLES = 100
STEP_M = 0.01
REACH_M = 0.3
TOLERANCE = 1e-9
# Generic ray directions (no obstacle face or edge of an axis-aligned scene is parallel).
_RAY_DIRECTIONS = np.array([[0.8017837, 0.2672612, 0.5345225],
                            [-0.3015113, 0.9045340, -0.3015113],
                            [0.2182179, -0.4364358, -0.8728716]])


REPO = pathlib.Path(__file__).resolve().parents[2]


def _load_make_scenarios():
    """scripts/make_scenarios.py as a module (once per process): the numpy mesh topology of the
    generator's own checks serves these too."""
    name = "make_scenarios"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


make_scenarios = _load_make_scenarios()

# ---- geometry ----------------------------------------------------------------------------------

def uav_positions(states: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """(p1, p2), each (N, 3), of formation states (N, 6)."""
    s = np.atleast_2d(np.asarray(states, dtype=np.float64))
    yaw, d, th = s[:, 3], s[:, 4], s[:, 5]
    h = 0.5 * d[:, None] * np.column_stack([np.cos(th) * np.cos(yaw), np.cos(th) * np.sin(yaw),
                                            np.sin(th)])
    return s[:, :3] + h, s[:, :3] - h


def wrap_angle(a):
    """Angle(s) in (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=np.float64), 2 * np.pi)


def interpolate_segment(a: np.ndarray, b: np.ndarray, step_m: float) -> np.ndarray:
    """States from a (excluded) to b (included), centre/d/theta linear, yaw on the shorter arc,
    with at most ``step_m`` of motion of either UAV between consecutive states."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    dyaw = float(wrap_angle(b[3] - a[3]))
    half_d = 0.5 * max(abs(a[4]), abs(b[4]))
    # |dp_i| <= |dc| + |dd|/2 + (d/2)(cos(theta)|dyaw| + |dtheta|) per unit of the parameter
    bound = (np.linalg.norm(b[:3] - a[:3]) + 0.5 * abs(b[4] - a[4])
             + half_d * (abs(dyaw) + abs(b[5] - a[5])))
    n = max(1, int(math.ceil(bound / step_m)))
    t = np.arange(1, n + 1, dtype=np.float64)[:, None] / n
    out = a + t * (b - a)
    out[:, 3] = wrap_angle(a[3] + t[:, 0] * dyaw)
    out[-1] = b
    out[-1, 3] = a[3] + dyaw  # same angle as b, without a wrap jump in the displacement test
    return out


def densify(path: np.ndarray, step_m: float = STEP_M) -> Tuple[np.ndarray, np.ndarray]:
    """(states (M, 6), segment index of each state) of a path (N, 6); the first state is
    path[0] (segment -1)."""
    path = np.asarray(path, dtype=np.float64)
    states = [path[:1]]
    segment = [np.array([-1])]
    for i in range(len(path) - 1):
        part = interpolate_segment(path[i], path[i + 1], step_m)
        states.append(part)
        segment.append(np.full(len(part), i))
    return np.concatenate(states), np.concatenate(segment)


def closest_distances(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Euclidean distance of points[k] (K, 3) to triangles tris[k] (K, 3, 3), pairwise."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    p = points
    ab, ac, ap = b - a, c - a, p - a

    def dot(u, v):
        return np.einsum("ij,ij->i", u, v)

    d1, d2 = dot(ab, ap), dot(ac, ap)
    bp = p - b
    d3, d4 = dot(ab, bp), dot(ac, bp)
    cp = p - c
    d5, d6 = dot(ab, cp), dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    closest = np.empty_like(p)
    done = np.zeros(len(p), dtype=bool)

    def assign(mask, value):
        nonlocal done
        m = mask & ~done
        closest[m] = value[m] if value.ndim == 2 else value
        done |= m

    with np.errstate(divide="ignore", invalid="ignore"):
        assign((d1 <= 0) & (d2 <= 0), a)                                      # vertex a
        assign((d3 >= 0) & (d4 <= d3), b)                                     # vertex b
        assign((d6 >= 0) & (d5 <= d6), c)                                     # vertex c
        v = d1 / (d1 - d3)
        assign((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + v[:, None] * ab)        # edge ab
        w = d2 / (d2 - d6)
        assign((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + w[:, None] * ac)        # edge ac
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        assign((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0),
               b + w[:, None] * (c - b))                                      # edge bc
        denom = 1.0 / (va + vb + vc)
        v, w = vb * denom, vc * denom
        assign(np.ones(len(p), dtype=bool), a + v[:, None] * ab + w[:, None] * ac)  # face
    return np.linalg.norm(p - closest, axis=1)


def ray_crossings(points: np.ndarray, tris: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Signed crossing of the ray points[k] + t·direction (t > 0) with triangle tris[k],
    pairwise (Möller–Trumbore): +1 where the ray leaves through the triangle's front (its
    normal (b − a) × (c − a) along the ray), −1 where it enters through it, 0 if it
    misses."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    pvec = np.cross(direction[None, :], e2)
    det = np.einsum("ij,ij->i", e1, pvec)
    ok = np.abs(det) > 1e-15
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    tvec = points - a
    u = np.einsum("ij,ij->i", tvec, pvec) * inv
    qvec = np.cross(tvec, e1)
    v = (qvec @ direction) * inv
    t = np.einsum("ij,ij->i", e2, qvec) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.where(hit, np.sign(det), 0.0)


@dataclasses.dataclass
class Shell:
    """One closed, consistently oriented connected component of an obstacle mesh."""

    obstacle: int
    tris: np.ndarray  # (T, 3, 3)
    lo: np.ndarray
    hi: np.ndarray


def split_shells(vertices: np.ndarray, triangles: np.ndarray,
                 obstacle: int) -> Tuple[List[Shell], int]:
    """The closed, consistently oriented connected components of a mesh (vertices identified
    by exact coordinates: every directed edge used once and its reverse once), and the number
    of components that are not (skipped by the inside test)."""
    coords = np.asarray(vertices, dtype=np.float64)[np.asarray(triangles)]   # (T, 3, 3)
    ids, shell_of, _ = make_scenarios.mesh_topology(coords)
    shells, open_count = [], 0
    for shell in range(shell_of.max() + 1):
        mask = shell_of == shell
        if not make_scenarios.is_closed(ids[mask]):
            open_count += 1
            continue
        t = coords[mask]
        shells.append(Shell(obstacle, t, t.reshape(-1, 3).min(0), t.reshape(-1, 3).max(0)))
    return shells, open_count


# ---- the check ---------------------------------------------------------------------------------

@dataclasses.dataclass
class Violation:
    index: int              #: index of the dense state
    segment: int            #: path segment (i: from waypoint i to i+1; -1: the first waypoint)
    state: np.ndarray
    rule: str               #: out_of_bounds, distance, theta, taut_rope, uav_clearance,
                            #: uav_inside, rope_inside
    detail: str

    def __str__(self) -> str:
        state = ", ".join(f"{v:.4f}" for v in self.state)
        return (f"{self.rule} at dense state {self.index} (segment {self.segment}) "
                f"[{state}]: {self.detail}")


@dataclasses.dataclass
class DenseReport:
    ok: bool
    states_checked: int
    max_uav_step_m: float          #: largest UAV displacement between checked states
    min_uav_clearance_m: float     #: min over states of (UAV centre distance - uav_radius)
    min_rope_clearance_m: float    #: min distance of a rope point to a triangle (< 0: inside)
    first_violation: Optional[Violation]
    violations: int                #: number of dense states that break a rule

    def __bool__(self) -> bool:
        return self.ok

    def summary(self) -> str:
        head = ("OK" if self.ok else
                f"FAILED ({self.violations} bad states; first: {self.first_violation})")
        return (f"dense check {head}: {self.states_checked} states, max UAV step "
                f"{self.max_uav_step_m * 1e3:.2f} mm, UAV clearance - radius "
                f"{self.min_uav_clearance_m:+.4f} m, rope clearance "
                f"{self.min_rope_clearance_m:+.4f} m")


class DenseChecker:
    """Obstacles (triangle soup + closed shells), bounds, limits and sizes of one scene."""

    def __init__(self, meshes: Sequence[Tuple[np.ndarray, np.ndarray]], bounds_min, bounds_max,
                 distance: Tuple[float, float], theta: Tuple[float, float], rope_length: float,
                 uav_radius: float, reach_m: float = REACH_M):
        tris = [np.asarray(v, np.float64)[np.asarray(t)] for v, t in meshes if len(t)]
        self.tris = np.concatenate(tris) if tris else np.zeros((0, 3, 3))
        self.lo = self.tris.min(axis=1) if len(self.tris) else np.zeros((0, 3))
        self.hi = self.tris.max(axis=1) if len(self.tris) else np.zeros((0, 3))
        self.shells: List[Shell] = []
        self.open_components = 0
        for i, (v, t) in enumerate(meshes):
            if len(t):
                shells, open_count = split_shells(v, t, i)
                self.shells += shells
                self.open_components += open_count
        self.bounds_min = np.asarray(bounds_min, np.float64)
        self.bounds_max = np.asarray(bounds_max, np.float64)
        self.distance = tuple(map(float, distance))
        self.theta = tuple(map(float, theta))
        self.rope_length = float(rope_length)
        self.uav_radius = float(uav_radius)
        self.reach = max(float(reach_m), 2 * self.uav_radius)

    @classmethod
    def from_scene(cls, scene, **kwargs) -> "DenseChecker":
        info = scene.info
        return cls(scene.obstacle_meshes(), info.bounds_min[:], info.bounds_max[:],
                   (info.limits.distance_min, info.limits.distance_max),
                   (info.limits.theta_min, info.limits.theta_max), info.rope_length,
                   info.body.uav_radius, **kwargs)

    # -- point queries --------------------------------------------------------------------------

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Unsigned distance of each point to the nearest triangle, capped at ``reach``."""
        points = np.asarray(points, np.float64)
        out = np.full(len(points), self.reach)
        if not len(self.tris) or not len(points):
            return out
        r = self.reach
        lo, hi = self.lo - r, self.hi + r
        chunk = 2048
        for s in range(0, len(points), chunk):
            p = points[s:s + chunk]
            # coarse: triangles whose grown box meets the chunk's box; fine: per point
            keep = np.nonzero(np.all((lo <= p.max(axis=0)) & (hi >= p.min(axis=0)), axis=1))[0]
            if not len(keep):
                continue
            near = np.ones((len(p), len(keep)), dtype=bool)
            for axis in range(3):
                x = p[:, axis, None]
                near &= (x >= lo[keep, axis]) & (x <= hi[keep, axis])
            pi, ti = np.nonzero(near)
            if not len(pi):
                continue
            d = closest_distances(p[pi], self.tris[keep[ti]])
            sub = out[s:s + chunk]
            np.minimum.at(sub, pi, d)
        return out

    def winding(self, points: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """Signed crossing count of the rays from each point along ``direction`` with every
        closed shell (its winding number: 1 inside one outward shell, 2 where two overlap, 0
        outside and in a cavity bounded by an inward-facing shell)."""
        points = np.asarray(points, np.float64)
        total = np.zeros(len(points))
        for shell in self.shells:
            # a point outside a closed shell's box has winding 0 with respect to it
            cand = np.nonzero(np.all((points >= shell.lo) & (points <= shell.hi), axis=1))[0]
            if not len(cand):
                continue
            nt = len(shell.tris)
            pi = np.repeat(np.arange(len(cand)), nt)
            ti = np.tile(np.arange(nt), len(cand))
            crossings = ray_crossings(points[cand][pi], shell.tris[ti], direction)
            total[cand] += np.bincount(pi, weights=crossings, minlength=len(cand))
        return np.rint(total).astype(int)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether each point lies inside a closed obstacle: non-zero winding number along at
        least two of three generic rays (a ray that grazes an edge is outvoted)."""
        points = np.asarray(points, np.float64)
        votes = sum((self.winding(points, d) != 0).astype(int) for d in _RAY_DIRECTIONS)
        return votes >= 2

    # -- the path check -------------------------------------------------------------------------

    def state_rules(self, states, rope_samples: int = ROPE_SAMPLES, chunk_states: int = 256):
        """Per-state verdicts: (rule (N,) object array, '' when the state passes; detail text
        (N,); per-state UAV clearance minus radius (N,); per-state min rope clearance (N,),
        negative inside; NaN where a limit rule already failed)."""
        states = np.atleast_2d(np.asarray(states, dtype=np.float64))
        p1, p2 = uav_positions(states)
        tol = TOLERANCE
        bad_rule = np.full(len(states), "", dtype=object)
        detail = np.full(len(states), "", dtype=object)
        uav_clear = np.full(len(states), np.nan)
        rope_clear = np.full(len(states), np.nan)

        def flag(mask, rule, text):
            for k in np.nonzero(mask & (bad_rule == ""))[0]:
                bad_rule[k] = rule
                detail[k] = text(k)

        finite = np.all(np.isfinite(states), axis=1)
        flag(~finite, "non_finite", lambda k: "a component is not finite")
        c = states[:, :3]
        oob = np.any((c < self.bounds_min - tol) | (c > self.bounds_max + tol), axis=1)
        flag(oob, "out_of_bounds", lambda k: f"centre {c[k]} outside "
                                             f"{self.bounds_min}..{self.bounds_max}")
        d, th = states[:, 4], states[:, 5]
        flag((d < self.distance[0] - tol) | (d > self.distance[1] + tol), "distance",
             lambda k: f"d = {d[k]:.6f} outside {self.distance}")
        flag((th < self.theta[0] - tol) | (th > self.theta[1] + tol), "theta",
             lambda k: f"theta = {th[k]:.6f} outside {self.theta}")
        flag(~(d < self.rope_length), "taut_rope", lambda k: f"d = {d[k]} >= rope length")

        geometric = np.nonzero(bad_rule == "")[0]
        for s in range(0, len(geometric), chunk_states):
            idx = geometric[s:s + chunk_states]
            # UAV spheres: centre distance >= radius, centre not inside
            uavs = np.concatenate([p1[idx], p2[idx]])
            du = self.distances(uavs)
            iu = self.inside(uavs)
            du = (np.where(iu, -du, du) - self.uav_radius).reshape(2, -1)
            uav_clear[idx] = du.min(axis=0)
            mask = np.zeros(len(states), dtype=bool)
            mask[idx[iu.reshape(2, -1).any(axis=0)]] = True
            flag(mask, "uav_inside", lambda k: "a UAV centre lies inside a closed obstacle")
            mask[:] = False
            mask[idx[uav_clear[idx] < -tol]] = True
            flag(mask, "uav_clearance",
                 lambda k: f"a UAV centre is {uav_clear[k] + self.uav_radius:.5f} m from an "
                           f"obstacle (radius {self.uav_radius})")
            # rope: every sampled point outside the obstacles
            rope = np.concatenate([tp.rope_points(p1[k], p2[k], self.rope_length, rope_samples)
                                   for k in idx])
            dr = self.distances(rope)
            ir = self.inside(rope)
            dr = np.where(ir, -dr, dr).reshape(len(idx), rope_samples)
            rope_clear[idx] = dr.min(axis=1)
            mask[:] = False
            mask[idx[ir.reshape(len(idx), rope_samples).any(axis=1)]] = True
            flag(mask, "rope_inside", lambda k: "a rope point lies inside a closed obstacle")
        return bad_rule, detail, uav_clear, rope_clear

    def check(self, path, step_m: float = STEP_M, rope_samples: int = ROPE_SAMPLES,
              chunk_states: int = 256) -> DenseReport:
        """Densifies the path (<= step_m of UAV motion between states) and checks every
        state."""
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != 6 or len(path) < 1:
            raise ValueError(f"path must have shape (N, 6), got {path.shape}")
        states, segment = densify(path, step_m)
        p1, p2 = uav_positions(states)
        steps = np.maximum(np.linalg.norm(np.diff(p1, axis=0), axis=1),
                           np.linalg.norm(np.diff(p2, axis=0), axis=1))
        max_step = float(steps.max()) if len(steps) else 0.0
        bad_rule, detail, uav_clear, rope_clear = self.state_rules(states, rope_samples,
                                                                   chunk_states)
        bad = np.nonzero(bad_rule != "")[0]
        first = None
        if len(bad):
            k = int(bad[0])
            first = Violation(k, int(segment[k]), states[k].copy(), str(bad_rule[k]),
                              str(detail[k]))
        ok = not len(bad) and max_step <= step_m * (1 + 1e-9)
        with np.errstate(all="ignore"):
            min_uav = float(np.nanmin(uav_clear)) if np.any(np.isfinite(uav_clear)) else math.inf
            min_rope = (float(np.nanmin(rope_clear)) if np.any(np.isfinite(rope_clear))
                        else math.inf)
        return DenseReport(ok=ok, states_checked=len(states), max_uav_step_m=max_step,
                           min_uav_clearance_m=min_uav, min_rope_clearance_m=min_rope,
                           first_violation=first, violations=len(bad))


def dense_check(scene, path, **kwargs) -> DenseReport:
    """DenseChecker.from_scene(scene).check(path, **kwargs)."""
    return DenseChecker.from_scene(scene).check(path, **kwargs)


# ---- the shipped scenarios (shared by the tests) ------------------------------------------------

SCENARIOS_ENV = "TETHERPLAN_SCENARIOS"


def scenarios_dir() -> pathlib.Path:
    """<repo>/scenarios, or $TETHERPLAN_SCENARIOS when set (to run against another set)."""
    return pathlib.Path(os.environ.get(SCENARIOS_ENV) or REPO / "scenarios")


def scenario_paths() -> dict:
    """{name: path of scenario.yaml} of every shipped scenario, sorted by name."""
    root = scenarios_dir()
    if not root.is_dir():
        return {}
    return {p.parent.name: p for p in sorted(root.glob("*/scenario.yaml"))}
