"""A fair reference planning pipeline: the job tetherplan's ``rrt`` does, as a researcher
would script it in Python with OMPL's wheel and python-fcl.

Run as a script in its own process (the wheel bundles its own libompl 2.x, libtetherplan links
the system's 1.5: the tests never import the wheel into their own process)::

    python ompl_reference.py SCENARIO.yaml --seed 3 --time-limit 60 [--no-simplify]

It prints one JSON object on stdout: ``status`` ('solved', 'approximate', 'timeout'),
``formation`` ([[x, y, z, yaw, d, theta], ...]), ``planning_time_s``,
``simplification_time_s`` (simplification and dense re-check, as tetherplan counts it),
``cpu_time_s`` (process CPU of search + simplification + re-check, the scene load excluded),
``validity_checks``, ``search_checks``, ``raw_waypoints``, ``simplification_reverted``,
``uav1_length_m``, ``uav2_length_m``, ``seed``. The parent side is :func:`run_reference`, which
imports neither ompl nor fcl. tetherplan only loads the scenario and builds the body mesh
(``tetherplan.body_mesh``) and the rope's lowest point (``tetherplan.rope_lowest_point``);
nothing of its planner, motion checker or state check is used.

The same as tetherplan's ``rrt`` (core/planning: formation_planner, planner_factory,
formation_space, motion_check; Scene::CheckWithMargin):

* planner: OMPL's RRT, range 0.2 (kRangeM), goal bias 0.05 (OMPL's default, both sides),
  stopping at the first exact solution; exact nearest neighbours (GNAT here, FlatNearest
  there: both return the nearest state);
* space and metric: R³ × SO(2) × R × R, the subspaces weighted 1, d_max/2, w_d, d_max/2, so that
  OMPL's compound distance is FormationMetric's |Δc| + (d_max/2)(|Δψ| + |Δθ|) + w_d|Δd| with
  w_d = 0.5 + |sag(d_min) − sag(d_max)| / (d_max − d_min) (DistanceWeight); the same uniform
  sampling of bounds, yaw, d and θ, the same interpolation (linear, yaw on the shorter arc);
* state rule: bounds, limits, slack rope, the V body against every obstacle (one BVH), the body's
  centre inside a closed obstacle (ray parity) — touching counts as a collision;
* motions: sampled at n = SegmentCount(a, b, L, resolution) (ported: the UAV bound plus the rope's
  lowest-point path), every sample but an exempt end (a motion ending exactly at the start or
  goal) must keep half the resolution as clearance, tested as the core does: one collide of the
  body grown by it (every support line of the profile pushed out, the half-thickness grown);
* simplification: reduceVertices, then up to 16 rounds of shortcutting (the wheel's
  ``partialShortcutPath``, OMPL 1.5's ``shortcutPath`` renamed), reduceVertices and
  collapseCloseVertices until a round changes nothing, within the scenario's simplify_time_s
  checked between steps;
* dense re-check: the first waypoint, then each segment at SegmentCount(…, resolution/2) plainly
  checked samples, in order; a simplified path that fails falls back to the raw one, and a raw one
  that fails is not returned (status 'timeout'); UAV path lengths summed over those samples.

What cannot be the same: the random streams (OMPL's global seed here, tetherplan's per-stream
MixSeed there), so seed s is a different tree on each side and only distributions compare; the
OMPL versions (the wheel's 2.x vs the system's 1.5); the narrowphase (python-fcl's libccd here;
the scenario's ``checker``, e.g. the exact SAT, there); and how many collision queries decide a
motion: here every sample is one collide (b first), there one query of a more grown body
certifies many samples (MotionChecker) — the same verdicts with fewer queries, part of what is
measured.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
RANGE = 0.2             # RRT extension step in the metric: tetherplan's kRangeM
GOAL_BIAS = 0.05        # OMPL's default, which tetherplan keeps
SIMPLIFY_ROUNDS = 16    # tetherplan's kSimplifyRounds
MAX_SEGMENTS = 1e6      # SegmentCount's cap


def run_reference(scenario, seed: int, time_limit: float, simplify: bool = True,
                  python: str = sys.executable, timeout: float = None,
                  extra_args=()) -> dict:
    """Runs this file as a script in a new process and returns its JSON answer (plus
    ``wall_time_s`` of the whole subprocess). Raises RuntimeError with the child's stderr if it
    fails, subprocess.TimeoutExpired past ``timeout`` (default 3 × time_limit + 60 s)."""
    command = [python, str(pathlib.Path(__file__).resolve()), str(scenario), "--seed", str(seed),
               "--time-limit", str(time_limit), *map(str, extra_args)]
    if not simplify:
        command.append("--no-simplify")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(REPO / "python"), str(HERE)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    t0 = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env,
                          timeout=timeout if timeout is not None else 3 * time_limit + 60)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"ompl_reference.py exited with {done.returncode}:\n{done.stderr}")
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if not lines:
        raise RuntimeError(f"ompl_reference.py printed no JSON:\n{done.stdout}\n{done.stderr}")
    answer = json.loads(lines[-1])
    answer["wall_time_s"] = wall
    return answer


# ---- geometry shared by the child and the tests (numpy and tetherplan only) ---------------------

def wrap_angle(angle: float) -> float:
    """An angle in (−π, π] (tetherplan's WrapAngle)."""
    wrapped = math.remainder(angle, 2 * math.pi)
    return wrapped + 2 * math.pi if wrapped <= -math.pi else wrapped


def lowest_point_in_plane(d: float, theta: float, length: float):
    """(u, w) of the rope's lowest point relative to the centre, for UAVs d apart at elevation
    theta in the formation plane; the lower mount when the rope cannot hang (LowestPointInPlane)."""
    import tetherplan as tp
    dh, dz = d * math.cos(theta), d * math.sin(theta)
    try:
        p = tp.rope_lowest_point((0.5 * dh, 0.0, 0.5 * dz), (-0.5 * dh, 0.0, -0.5 * dz), length)
    except tp.TetherplanError:
        return (0.5 * dh, 0.5 * dz) if dz < 0 else (-0.5 * dh, -0.5 * dz)
    return (float(p[0]), float(p[2]))


def distance_weight(d_min: float, d_max: float, length: float) -> float:
    """The weight of d in the metric: 0.5 for the UAVs plus the rope's mean sag rate."""
    span = d_max - d_min
    if not span > 0:
        return 0.5
    sag = lambda d: -lowest_point_in_plane(d, 0.0, length)[1]  # noqa: E731
    return 0.5 + abs(sag(d_min) - sag(d_max)) / span


def segment_count(a, b, length: float, resolution: float) -> int:
    """How many samples a motion a → b is checked at (a port of SegmentCount): the UAVs' motion
    bound plus the path of the rope's lowest point over sub-steps, over the resolution (m)."""
    if not all(map(math.isfinite, a)) or not all(map(math.isfinite, b)):
        return 1
    dd, dtheta = abs(b[4] - a[4]), abs(b[5] - a[5])
    half_d = 0.5 * max(abs(a[4]), abs(b[4]))
    bound = (math.dist(a[:3], b[:3]) + 0.5 * dd
             + half_d * (abs(wrap_angle(b[3] - a[3])) + dtheta))
    if dd > 0 or dtheta > 0:
        steps = int(min(max(math.ceil(dd / 0.02 + dtheta / 0.05), 1.0), 64.0))
        previous = lowest_point_in_plane(a[4], a[5], length)
        for k in range(1, steps + 1):
            t = k / steps
            now = lowest_point_in_plane(a[4] + t * (b[4] - a[4]), a[5] + t * (b[5] - a[5]), length)
            bound += math.dist(now, previous)
            previous = now
    if not math.isfinite(bound):
        return 1
    return int(min(max(math.ceil(bound / resolution), 1.0), MAX_SEGMENTS))


def interpolate(a, b, t: float) -> list:
    """The state at t ∈ [0, 1] of the motion a → b (centre, d, θ linear; yaw on the shorter arc)."""
    s = [a[i] + t * (b[i] - a[i]) for i in range(6)]
    s[3] = wrap_angle(a[3] + t * wrap_angle(b[3] - a[3]))
    return s


def motion_samples(a, b, length: float, resolution: float) -> list:
    """Samples k = 1..n of the motion (the last exactly b)."""
    n = segment_count(a, b, length, resolution)
    return [interpolate(a, b, k / n) for k in range(1, n)] + [list(b)]


_BISECTORS = {}  # directions → (K, 2) unit-normal sums n_k + n_{k+1} at θ = 0, over 1 + cos φ


def grow_body(vertices, state, grow: float, directions: int):
    """The V body's vertices (tetherplan.body_mesh: K on the +across face, then K on the other,
    vertex k where support lines k and k + 1 of the profile meet, the normals evenly spaced from
    angle θ) with every support line pushed out by ``grow`` (m) and the half-thickness grown by
    it: what Scene::CheckWithMargin tests. Vertex k moves by grow·(n_k + n_{k+1})/(1 + cos φ)."""
    import numpy as np
    if grow == 0:
        return vertices
    table = _BISECTORS.get(directions)
    if table is None:
        step = 2 * math.pi / directions
        angles = np.arange(directions + 1) * step
        normals = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        table = _BISECTORS[directions] = (normals[:-1] + normals[1:]) / (1 + math.cos(step))
    theta, yaw = state[5], state[3]
    c, s = math.cos(theta), math.sin(theta)
    u = grow * (c * table[:, 0] - s * table[:, 1])  # the bisectors turned by θ, in (u, w)
    w = grow * (s * table[:, 0] + c * table[:, 1])
    cy, sy = math.cos(yaw), math.sin(yaw)
    shift = np.empty((directions, 3))
    shift[:, 0], shift[:, 1], shift[:, 2] = u * cy, u * sy, w
    across = np.array([-grow * sy, grow * cy, 0.0])
    return vertices + np.concatenate([shift + across, shift - across])


# ---- the child process --------------------------------------------------------------------------

class ReferenceScene:
    """The scenario's state rule with python-fcl: the V body (``tetherplan.body_mesh``, grown by
    ``grow_body`` for a clearance) against one BVH of every obstacle, then the centre inside a
    closed obstacle. Counts its collision queries."""

    def __init__(self, scene):
        import fcl

        import dense_check
        import fcl_scene

        self._fcl, self._fcl_scene = fcl, fcl_scene
        info = scene.info
        self.length = scene.rope_length
        self.body_options = scene.body_options
        self.directions = int(self.body_options["directions"])
        self.lo = list(info.bounds_min[:])
        self.hi = list(info.bounds_max[:])
        limits = info.limits
        self.d_range = (limits.distance_min, limits.distance_max)
        self.theta_range = (limits.theta_min, limits.theta_max)
        meshes = scene.obstacle_meshes()
        self.obstacles = fcl_scene.obstacles(scene)[0] if meshes else None
        self.inside = dense_check.DenseChecker.from_scene(scene)
        self.shell_boxes = [(shell.lo.tolist(), shell.hi.tolist()) for shell in self.inside.shells]
        self.request = fcl.CollisionRequest()
        self._identity = fcl.Transform()
        self._faces = None  # fcl.Convex's face encoding [3, i, j, k, ...], as fcl_scene's
        self.queries = 0

    def rules_hold(self, s) -> bool:
        """Every rule but the obstacles (cheap, not a query)."""
        if not all(map(math.isfinite, s)):
            return False
        if any(s[i] < self.lo[i] or s[i] > self.hi[i] for i in range(3)):
            return False
        if not (self.d_range[0] <= s[4] <= self.d_range[1]):
            return False
        if not (self.theta_range[0] <= s[5] <= self.theta_range[1]):
            return False
        return s[4] < self.length

    def _centre_inside(self, c) -> bool:
        import numpy as np
        for lo, hi in self.shell_boxes:  # cheap box test before the ray parity
            if lo[0] <= c[0] <= hi[0] and lo[1] <= c[1] <= hi[1] and lo[2] <= c[2] <= hi[2]:
                return bool(self.inside.inside(np.array([c[:3]]))[0])
        return False

    def valid(self, s, clearance: float = 0.0) -> bool:
        """Whether state s (6 numbers) is valid with ``clearance`` (m) of its body kept free."""
        import numpy as np

        import tetherplan as tp
        self.queries += 1
        if not self.rules_hold(s):
            return False
        if self.obstacles is None:
            return True
        try:
            vertices, triangles = tp.body_mesh(s, self.length, **self.body_options)
        except tp.TetherplanError:
            return False
        vertices = grow_body(vertices, s, clearance, self.directions)
        if self._faces is None:  # the body's triangles are the same for every state
            self._faces = np.column_stack([np.full(len(triangles), 3), triangles]).ravel()
        body = self._fcl.CollisionObject(
            self._fcl.Convex(vertices, len(triangles), self._faces), self._identity)
        if self._fcl.collide(body, self.obstacles, self.request, self._fcl.CollisionResult()) > 0:
            return False
        return not self._centre_inside(s)


def dense_recheck(rs: ReferenceScene, path: list, resolution: float):
    """tetherplan's dense re-check of a path: (ok, uav1 length, uav2 length)."""
    import numpy as np

    import dense_check
    if not path or not rs.valid(path[0]):
        return False, 0.0, 0.0
    points = [path[0]]
    for a, b in zip(path, path[1:], strict=False):
        samples = motion_samples(a, b, rs.length, 0.5 * resolution)
        for s in samples:
            if not rs.valid(s):
                return False, 0.0, 0.0
        points += samples
    p1, p2 = dense_check.uav_positions(np.array(points))
    return (True, float(np.linalg.norm(np.diff(p1, axis=0), axis=1).sum()),
            float(np.linalg.norm(np.diff(p2, axis=0), axis=1).sum()))


def build_space(rs: ReferenceScene, length: float):
    """The OMPL space R³ × SO(2) × R × R whose compound distance is tetherplan's metric."""
    from ompl import base as ob

    def real_space(lows, highs):
        space = ob.RealVectorStateSpace(len(lows))
        bounds = ob.RealVectorBounds(len(lows))
        for i, (lo, hi) in enumerate(zip(lows, highs, strict=True)):
            bounds.setLow(i, lo)
            bounds.setHigh(i, hi)
        space.setBounds(bounds)
        return space

    half_dmax = 0.5 * rs.d_range[1]
    space = ob.CompoundStateSpace()
    space.addSubspace(real_space(rs.lo, rs.hi), 1.0)
    space.addSubspace(ob.SO2StateSpace(), half_dmax)
    space.addSubspace(real_space([rs.d_range[0]], [rs.d_range[1]]),
                      distance_weight(rs.d_range[0], rs.d_range[1], length))
    space.addSubspace(real_space([rs.theta_range[0]], [rs.theta_range[1]]), half_dmax)
    space.lock()
    return space


def to_array(state) -> list:
    c = state[0]
    return [c[0], c[1], c[2], wrap_angle(state[1].value), state[2][0], state[3][0]]


def set_state(state, values) -> None:
    for i in range(3):
        state[0][i] = float(values[i])
    state[1].value = wrap_angle(float(values[3]))
    state[2][0] = float(values[4])
    state[3][0] = float(values[5])


def simplify_path(setup, si, budget_s: float, path) -> None:
    """tetherplan's Simplify: rounds of shortcut, vertex reduction and collapse within budget_s,
    the clock read between steps."""
    from ompl import geometric as og
    simplifier = og.PathSimplifier(si)
    deadline = time.perf_counter() + budget_s
    time_left = lambda: time.perf_counter() < deadline  # noqa: E731
    if not time_left():
        return
    simplifier.reduceVertices(path)
    for _ in range(SIMPLIFY_ROUNDS):
        if not time_left():
            break
        changed = simplifier.partialShortcutPath(path)
        if not time_left():
            break
        changed |= simplifier.reduceVertices(path)
        if not time_left():
            break
        changed |= simplifier.collapseCloseVertices(path)
        if not changed:
            break


def plan(scenario_path, seed: int, time_limit: float, simplify: bool = True) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    import tetherplan as tp

    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(int(seed))
    scene = tp.Scene.load(scenario_path)
    options = scene.plan_options()
    resolution, simplify_budget = options.motion_resolution, options.simplify_time
    rs = ReferenceScene(scene)
    length = rs.length
    clearance = 0.5 * resolution
    space = build_space(rs, length)
    start, goal = space.allocState(), space.allocState()
    set_state(start, scene.start)
    set_state(goal, scene.goal)
    exempt = [to_array(start), to_array(goal)]

    class Motions(ob.MotionValidator):
        """Every sample valid with the clearance (an exempt end only valid), b first."""

        def checkMotion(self, s1, s2):
            a, b = to_array(s1), to_array(s2)
            samples = motion_samples(a, b, length, resolution)
            if not rs.valid(b, 0.0 if b in exempt else clearance):
                return False
            return all(rs.valid(s, clearance) for s in samples[:-1])

    cpu0 = time.process_time()
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda state: rs.valid(to_array(state)))
    motions = Motions(si)
    si.setMotionValidator(motions)
    si.setup()
    setup = og.SimpleSetup(si)
    planner = og.RRT(si)
    planner.setRange(RANGE)
    planner.setGoalBias(GOAL_BIAS)
    setup.setPlanner(planner)
    setup.setStartAndGoalStates(start, goal)

    t0 = time.perf_counter()
    setup.solve(float(time_limit))
    planning_time = time.perf_counter() - t0
    answer = {"scenario": scene.name, "seed": int(seed), "planner": "ompl-python rrt",
              "planning_time_s": planning_time, "simplification_time_s": 0.0,
              "search_checks": rs.queries, "formation": [], "raw_waypoints": 0,
              "simplification_reverted": False, "uav1_length_m": 0.0, "uav2_length_m": 0.0}
    exact = setup.haveExactSolutionPath()
    status = "solved" if exact else "approximate" if setup.haveSolutionPath() else "timeout"
    chosen = None
    if status != "timeout":
        raw = setup.getSolutionPath()
        answer["raw_waypoints"] = raw.getStateCount()

        def with_endpoints(path):
            states = [to_array(path.getState(i)) for i in range(path.getStateCount())]
            if len(states) == 1 and exact:
                states.append(list(scene.goal))
            states[0] = list(scene.start)
            if exact:
                states[-1] = list(scene.goal)
            return states

        t1 = time.perf_counter()
        if simplify and raw.getStateCount() > 2:
            simplified = og.PathGeometric(raw)
            simplify_path(setup, si, simplify_budget, simplified)
            candidate = with_endpoints(simplified)
            ok, l1, l2 = dense_recheck(rs, candidate, resolution)
            if ok:
                chosen = candidate
            else:
                answer["simplification_reverted"] = True
        if chosen is None:
            candidate = with_endpoints(raw)
            ok, l1, l2 = dense_recheck(rs, candidate, resolution)
            if ok:
                chosen = candidate
        answer["simplification_time_s"] = time.perf_counter() - t1
        if chosen is None:
            status = "timeout"  # never return a path that failed the re-check
        else:
            answer.update(formation=chosen, uav1_length_m=l1, uav2_length_m=l2)
    answer["cpu_time_s"] = time.process_time() - cpu0
    answer["status"] = status
    answer["validity_checks"] = rs.queries
    return answer


def metric_probe(scenario_path, seed: int, pairs: int) -> dict:
    """The OMPL space's distance and interpolation on ``pairs`` random state pairs (for the
    tests, which compare them with tetherplan's formulas without importing the wheel)."""
    from ompl import util as ou

    import tetherplan as tp

    ou.RNG.setSeed(int(seed))
    scene = tp.Scene.load(scenario_path)
    rs = ReferenceScene(scene)
    space = build_space(rs, rs.length)
    sampler = space.allocDefaultStateSampler()
    a, b, mid = space.allocState(), space.allocState(), space.allocState()
    out = {"pairs": [], "distances": [], "midpoints": [],
           "distance_weight": space.getSubspaceWeight(2)}
    for _ in range(pairs):
        sampler.sampleUniform(a)
        sampler.sampleUniform(b)
        space.interpolate(a, b, 0.5, mid)
        out["pairs"].append([to_array(a), to_array(b)])
        out["distances"].append(space.distance(a, b))
        out["midpoints"].append(to_array(mid))
    return out


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--no-simplify", action="store_true")
    parser.add_argument("--metric-pairs", type=int, default=0,
                        help="print the space's distances on this many random pairs instead")
    args = parser.parse_args(argv)
    sys.path[:0] = [str(REPO / "python"), str(HERE)]
    if args.metric_pairs > 0:
        answer = metric_probe(args.scenario, args.seed, args.metric_pairs)
    else:
        answer = plan(args.scenario, args.seed, args.time_limit, simplify=not args.no_simplify)
    sys.stdout.write(json.dumps(answer) + "\n")
    sys.stdout.flush()
    sys.stderr.flush()
    # The wheel's nanobind objects outlive the interpreter's teardown and print leak reports;
    # the answer is out, so leave without running the teardown.
    os._exit(0)


if __name__ == "__main__":
    main()
