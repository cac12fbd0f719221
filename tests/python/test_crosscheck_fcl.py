"""The core's state check agrees with python-fcl on every shipped scenario.

Per scenario, 24 000 random states (fixed seed) inside the bounds and the d / theta limits
(so the core never answers with a bounds or limit rule), drawn from a pool that is a third
uniform over the bounds, a third near the start -> goal line and a third near the obstacle
surfaces; the pool is stratified so that both verdicts occur in good numbers (at most half of
the states of one verdict while the pool has enough of the other: corridor_turn's bounds are
mostly solid). The core decides them in one batched ``scene.check``; the reference
decides each state on its own with python-fcl (its own bundled FCL build, geometry built here
in the world frame every time):

* the obstacles: one ``fcl.BVHModel`` of all of ``scene.obstacle_meshes()``;
* the body: ``fcl.Convex`` of ``tp.body_mesh(state, L, **scene.body_options)`` (faces encoded
  ``[3, i, j, k, ...]``), identity transform;
* collision: ``fcl.collide(body, obstacles) > 0``;
* FCL only tests surfaces, so a body wholly inside a closed obstacle would pass: the body's
  centre ``state[:3]`` (strictly inside the convex body, between the UAVs) is tested for lying
  inside a closed shell by our own ray parity (``dense_check.DenseChecker.inside``).

The rule must be equal state by state ('valid', 'collision', 'inside_obstacle'). Besides, the
core-valid states (the first 3 000) must pass dense_check's point rules, which do not use the
V body: both UAV spheres and 100 rope points clear of every obstacle. The only
disagreements tolerated are grazing contacts, shown to be so: the reference verdict flips when
the body is shrunk / grown by 1e-6 m about its centre, and fcl.distance of the shrunk body is
below 1e-6 m. They are listed, and at most MAX_GRAZING per scenario.
"""

import numpy as np
import pytest

import tetherplan as tp
from tetherplan.scene import STATE_RULES

import dense_check

fcl = pytest.importorskip("fcl")
import fcl_scene  # noqa: E402  (imports fcl: after the skip)

SCENARIOS = dense_check.scenario_paths()
SAMPLES = 24_000
SEED = 20240611
MAX_GRAZING = 3
VALID_SUBSET = 3000
GRAZE_M = 1e-6
VALID = STATE_RULES.index("valid")
COLLISION = STATE_RULES.index("collision")
INSIDE = STATE_RULES.index("inside_obstacle")


def test_scenarios_are_shipped():
    assert {"tunnel", "inclined_hole"} <= set(SCENARIOS), (
        f"expected tunnel and inclined_hole (and 3+ others) in {dense_check.scenarios_dir()}, "
        f"found {sorted(SCENARIOS)}")
    assert len(SCENARIOS) >= 5


def sample_states(scene, n, rng):
    """n states inside the bounds and limits: uniform / near start->goal / near surfaces."""
    info = scene.info
    lo, hi = np.array(info.bounds_min[:]), np.array(info.bounds_max[:])
    lim = info.limits
    n_line = n // 3
    n_surface = n // 3
    n_uniform = n - n_line - n_surface
    centres = [rng.uniform(lo, hi, size=(n_uniform, 3))]
    t = rng.uniform(0, 1, size=(n_line, 1))
    line = scene.start[:3] + t * (scene.goal[:3] - scene.start[:3])
    centres.append(line + rng.normal(scale=0.25, size=(n_line, 3)))
    # points on the obstacle surfaces (area-weighted) that lie within the bounds, plus noise
    tris = np.concatenate([v[tr] for v, tr in scene.obstacle_meshes()])
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                axis=1)
    surface = []
    while sum(len(s) for s in surface) < n_surface:
        k = rng.choice(len(tris), size=4 * n_surface, p=area / area.sum())
        u, v = rng.uniform(size=(2, len(k), 1))
        flip = (u + v) > 1
        u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
        p = tris[k, 0] + u * (tris[k, 1] - tris[k, 0]) + v * (tris[k, 2] - tris[k, 0])
        p = p + rng.normal(scale=0.15, size=p.shape)
        surface.append(p[np.all((p >= lo) & (p <= hi), axis=1)])
    centres.append(np.concatenate(surface)[:n_surface])
    c = np.clip(np.concatenate(centres), lo, hi)
    yaw = rng.uniform(-np.pi, np.pi, size=n)
    d = rng.uniform(lim.distance_min, lim.distance_max, size=n)
    theta = rng.uniform(lim.theta_min, lim.theta_max, size=n)
    return np.column_stack([c, yaw, d, theta])


class Reference:
    """python-fcl verdicts for one scene."""

    def __init__(self, scene):
        self.scene = scene
        self.length = scene.rope_length
        self.options = scene.body_options
        self.obstacles, self.obstacle_vertices = fcl_scene.obstacles(scene)
        self.checker = dense_check.DenseChecker.from_scene(scene)
        self.inside = self.checker.inside

    def body(self, state, grow_m=0.0):
        vertices, triangles = tp.body_mesh(state, self.length, **self.options)
        if grow_m:
            centre = np.asarray(state[:3])
            rel = vertices - centre
            vertices = centre + rel * (1 + grow_m / np.linalg.norm(rel, axis=1).max())
        return fcl_scene.convex_object(vertices, triangles)

    def collides_triangles(self, state):
        """Exact triangle-triangle test (body as an fcl.BVHModel: no GJK), plus containment of
        an obstacle vertex in the convex body, which a surface-only test would miss."""
        vertices, triangles = tp.body_mesh(state, self.length, **self.options)
        body = fcl_scene.mesh_object(vertices, triangles)
        if fcl.collide(body, self.obstacles, fcl.CollisionRequest(), fcl.CollisionResult()) > 0:
            return True
        a, b, c = (vertices[triangles[:, i]] for i in range(3))
        normals = np.cross(b - a, c - a)
        offsets = np.einsum("ij,ij->i", normals, a)
        inside = np.all(self.obstacle_vertices @ normals.T <= offsets, axis=1)
        return bool(inside.any())

    def collides(self, state, grow_m=0.0):
        return fcl.collide(self.body(state, grow_m), self.obstacles, fcl.CollisionRequest(),
                           fcl.CollisionResult()) > 0

    def distance(self, state, grow_m=0.0):
        return fcl.distance(self.body(state, grow_m), self.obstacles, fcl.DistanceRequest(),
                            fcl.DistanceResult())

    def rules(self, states):
        hit = np.array([self.collides(s) for s in states])
        inside = self.inside(states[:, :3])
        return np.where(hit, COLLISION, np.where(inside, INSIDE, VALID))

    def is_grazing(self, state):
        """The surface verdict flips within +-GRAZE_M of the body's size."""
        return (not self.collides(state, -GRAZE_M) and self.collides(state, +GRAZE_M)
                and self.distance(state, -GRAZE_M) < 2 * GRAZE_M)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_core_check_equals_python_fcl(name):
    scene = tp.Scene.load(SCENARIOS[name])
    rng = np.random.default_rng([SEED, sum(map(ord, name))])
    pool = sample_states(scene, 4 * SAMPLES, rng)
    pool_rules = scene.check(pool)
    for _ in range(4):  # mostly solid bounds (corridor_turn): draw more for the free stratum
        if np.sum(pool_rules == VALID) >= SAMPLES // 2:
            break
        more = sample_states(scene, 4 * SAMPLES, rng)
        pool = np.concatenate([pool, more])
        pool_rules = np.concatenate([pool_rules, scene.check(more)])
    free = np.nonzero(pool_rules == VALID)[0]
    hit = np.nonzero(pool_rules != VALID)[0]
    n_free = min(len(free), max(SAMPLES // 2, SAMPLES - len(hit)))
    chosen = np.concatenate([free[:n_free], hit[:SAMPLES - n_free]])
    states = pool[np.sort(chosen)]
    assert len(states) == SAMPLES
    core = scene.check(states)
    # By construction no state breaks bounds or limits (the rope is never taut: d_max < L).
    assert set(np.unique(core)) <= {VALID, COLLISION, INSIDE}, np.unique(core)
    reference = Reference(scene)
    ref = reference.rules(states)
    differ = np.nonzero(core != ref)[0]
    grazing, real = [], []
    for k in differ:
        (grazing if reference.is_grazing(states[k]) else real).append(k)
    counts = {rule: int(np.sum(ref == i)) for i, rule in
              ((VALID, "valid"), (COLLISION, "collision"), (INSIDE, "inside_obstacle"))}
    print(f"\n[{name}] {SAMPLES} states: python-fcl {counts['valid']} valid / "
          f"{counts['collision']} colliding / {counts['inside_obstacle']} inside; core "
          f"{int(np.sum(core == VALID))} valid; disagreements {len(differ)} "
          f"({len(grazing)} grazing)")
    for k in grazing:
        print(f"  grazing: core {STATE_RULES[core[k]]}, python-fcl {STATE_RULES[ref[k]]}, "
              f"fcl.distance {reference.distance(states[k]):.3g} m, state {states[k].tolist()}")
    details = [f"state {states[k].tolist()}: core {STATE_RULES[core[k]]}, python-fcl "
               f"{STATE_RULES[ref[k]]}, fcl.distance {reference.distance(states[k]):.3g} m"
               for k in real[:10]]
    assert not real, f"{len(real)} disagreements that are not grazing:\n" + "\n".join(details)
    assert len(grazing) <= MAX_GRAZING
    # both verdicts in good numbers
    assert counts["valid"] >= SAMPLES // 10 and counts["collision"] >= SAMPLES // 10, counts
    # and what the core calls valid is safe without the V body: UAV spheres and 100 rope
    # points clear of every triangle (dense_check's point rules), on VALID_SUBSET states
    free = states[core == VALID][:VALID_SUBSET]
    rules, detail, uav_clear, rope_clear = reference.checker.state_rules(free)
    unsafe = np.nonzero(rules != "")[0]
    print(f"  {len(free)} core-valid states by the point rules: {len(unsafe)} unsafe; min UAV "
          f"clearance - radius {np.nanmin(uav_clear):+.4f} m, min rope clearance "
          f"{np.nanmin(rope_clear):+.4f} m")
    assert not len(unsafe), [(free[k].tolist(), rules[k], detail[k]) for k in unsafe[:5]]


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_core_check_equals_python_fcl_near_contact(name):
    """The same comparison on states 0.1 mm either side of the contact boundary: 1000 random
    (valid, colliding) pairs per scenario, bisected with the core to the boundary (segments
    interpolated as the planner does: centre/d/theta linear, yaw on the shorter arc), then the
    states at +-1e-4 m of UAV motion from it. These states are also decided without GJK (the
    body as a triangle BVH: exact triangle-triangle tests, plus obstacle vertices contained in
    the body) and must agree as well."""
    scene = tp.Scene.load(SCENARIOS[name])
    rng = np.random.default_rng([SEED, 7, sum(map(ord, name))])
    pool = sample_states(scene, 40_000, rng)
    rules = scene.check(pool)
    free, hit = pool[rules == VALID], pool[rules != VALID]
    pairs = 1000
    a = free[rng.integers(len(free), size=pairs)]
    b = hit[rng.integers(len(hit), size=pairs)]
    dyaw = dense_check.wrap_angle(b[:, 3] - a[:, 3])

    def at(t):
        s = a + t[:, None] * (b - a)
        s[:, 3] = dense_check.wrap_angle(a[:, 3] + t * dyaw)
        return s

    t_lo, t_hi = np.zeros(pairs), np.ones(pairs)   # core: valid at t_lo, not at t_hi
    for _ in range(40):
        mid = 0.5 * (t_lo + t_hi)
        ok = scene.check(at(mid)) == VALID
        t_lo, t_hi = np.where(ok, mid, t_lo), np.where(ok, t_hi, mid)
    motion = (np.linalg.norm(b[:, :3] - a[:, :3], axis=1) + 0.5 * np.abs(b[:, 4] - a[:, 4])
              + 0.5 * np.maximum(a[:, 4], b[:, 4]) * (np.abs(dyaw) + np.abs(b[:, 5] - a[:, 5])))
    dt = 1e-4 / motion
    states = np.concatenate([at(np.clip(t_lo - dt, 0, 1)), at(np.clip(t_hi + dt, 0, 1))])
    core = scene.check(states)
    reference = Reference(scene)
    ref = reference.rules(states)
    differ = np.nonzero(core != ref)[0]
    grazing = [k for k in differ if reference.is_grazing(states[k])]
    real = sorted(set(differ) - set(grazing))
    # a second opinion without GJK: exact triangle-triangle tests
    exact = np.array([reference.collides_triangles(s) for s in states])
    exact_rule = np.where(exact, COLLISION,
                          np.where(reference.inside(states[:, :3]), INSIDE, VALID))
    differ_exact = [k for k in np.nonzero(core != exact_rule)[0]
                    if not reference.is_grazing(states[k])]
    print(f"\n[{name}] near contact: {len(states)} states, core {int(np.sum(core == VALID))} "
          f"valid / {int(np.sum(core != VALID))} not; disagreements with python-fcl "
          f"{len(differ)} ({len(grazing)} grazing), with exact triangle tests "
          f"{int(np.sum(core != exact_rule))}")
    assert not differ_exact, [(states[k].tolist(), STATE_RULES[core[k]],
                               STATE_RULES[exact_rule[k]]) for k in differ_exact[:5]]
    details = [f"state {states[k].tolist()}: core {STATE_RULES[core[k]]}, python-fcl "
               f"{STATE_RULES[ref[k]]}, fcl.distance {reference.distance(states[k]):.3g} m"
               for k in real[:10]]
    assert not real, f"{len(real)} disagreements that are not grazing:\n" + "\n".join(details)
    assert len(grazing) <= MAX_GRAZING


def test_body_wholly_inside_an_obstacle_is_inside_obstacle():
    """A small formation centred in a solid block that holds it whole is 'inside_obstacle'
    (FCL alone answers 'valid'); one case per such shell of the shipped scenarios."""
    found = []
    for name in sorted(SCENARIOS):
        scene = tp.Scene.load(SCENARIOS[name])
        reference = Reference(scene)
        info = scene.info
        lo, hi = np.array(info.bounds_min[:]), np.array(info.bounds_max[:])
        checker = dense_check.DenseChecker.from_scene(scene)
        for shell in checker.shells:
            centre = np.clip(0.5 * (shell.lo + shell.hi), lo, hi)
            state = np.array([*centre, 0.0, info.limits.distance_min, 0.0])
            if reference.collides(state) or not checker.inside(centre[None])[0]:
                continue  # the body reaches the shell's surface: not the case under test
            assert scene.rule(state) == "inside_obstacle", (name, shell.obstacle, state)
            found.append(name)
    print(f"\n{len(found)} shells hold a whole body: {found}")
    assert found, "no shipped obstacle can hold a body; the inside rule went untested here"
