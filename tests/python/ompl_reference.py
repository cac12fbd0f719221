"""A reference planning pipeline, as a researcher scripting in Python would write it.

OMPL's own Python bindings (the ``ompl`` wheel: ``from ompl import base as ob, geometric as
og``) plan with RRT in the same space as tetherplan, R³ (centre) × SO(2) (yaw) × R² (d, theta),
bounded by the scenario's bounds and limits. The validity callback builds the V body of each
state with ``tp.body_mesh`` and asks python-fcl whether it touches the obstacles
(``fcl.Convex`` against one ``fcl.BVHModel`` of ``scene.obstacle_meshes()``), then tests the
body's centre for lying inside a closed obstacle (ray parity, ``dense_check``). Motions are
checked by OMPL's discrete motion validator at 1 cm in the space's metric
(``|Δc| + (d_max/2)|Δψ| + |Δ(d, θ)|``, which bounds the UAVs' motion), the path is then
simplified with OMPL's default ``simplifySolution``. Nothing of tetherplan's planner or state
check is used; tetherplan only loads the scenario and builds the body mesh.

The wheel bundles its own libompl (2.x), and libtetherplan links the system's: the tests never
import the wheel into their own process. This file is run as a script in a separate process::

    python ompl_reference.py SCENARIO.yaml --seed 3 --time-limit 60 [--no-simplify]

and prints one JSON object on stdout: ``status`` ('solved', 'approximate', 'timeout'),
``formation`` ([[x, y, z, yaw, d, theta], ...]), ``planning_time_s``,
``simplification_time_s``, ``validity_checks``, ``seed``. The parent side is
:func:`run_reference`, which imports neither ompl nor fcl.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
RESOLUTION_M = 0.01     # motion checking resolution, m of UAV motion
RANGE = 0.3             # RRT extension step: tetherplan's kRangeM (compare pipelines, not tuning)


def run_reference(scenario, seed: int, time_limit: float, simplify: bool = True,
                  python: str = sys.executable, timeout: float = None) -> dict:
    """Runs this file as a script in a new process and returns its JSON answer (plus
    ``wall_time_s`` of the whole subprocess). Raises RuntimeError with the child's stderr if it
    fails."""
    command = [python, str(pathlib.Path(__file__).resolve()), str(scenario), "--seed", str(seed),
               "--time-limit", str(time_limit)]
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


# ---- the child process --------------------------------------------------------------------------

def plan(scenario_path, seed: int, time_limit: float, simplify: bool = True) -> dict:
    import fcl
    import numpy as np
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    import tetherplan as tp

    import dense_check
    import fcl_scene

    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(int(seed))

    scene = tp.Scene.load(scenario_path)
    info = scene.info
    length = scene.rope_length
    body_options = scene.body_options
    limits = info.limits

    # obstacles: one BVH of every mesh, plus closed shells for the inside test
    obstacles, _ = fcl_scene.obstacles(scene)
    checker = dense_check.DenseChecker.from_scene(scene)
    shell_boxes = [(shell.lo.tolist(), shell.hi.tolist()) for shell in checker.shells]
    request = fcl.CollisionRequest()

    # the space
    space = ob.CompoundStateSpace()
    centre = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i in range(3):
        bounds.setLow(i, info.bounds_min[i])
        bounds.setHigh(i, info.bounds_max[i])
    centre.setBounds(bounds)
    shape = ob.RealVectorStateSpace(2)
    shape_bounds = ob.RealVectorBounds(2)
    shape_bounds.setLow(0, limits.distance_min)
    shape_bounds.setHigh(0, limits.distance_max)
    shape_bounds.setLow(1, limits.theta_min)
    shape_bounds.setHigh(1, limits.theta_max)
    shape.setBounds(shape_bounds)
    space.addSubspace(centre, 1.0)
    space.addSubspace(ob.SO2StateSpace(), 0.5 * limits.distance_max)
    space.addSubspace(shape, 1.0)
    space.lock()

    def to_array(state):
        c, s = state[0], state[2]
        return np.array([c[0], c[1], c[2], state[1].value, s[0], s[1]])

    def from_array(values):
        state = space.allocState()
        for i in range(3):
            state[0][i] = float(values[i])
        state[1].value = float(values[3])
        state[2][0] = float(values[4])
        state[2][1] = float(values[5])
        return state

    checks = [0]

    def centre_inside(c):
        for lo, hi in shell_boxes:  # cheap box test before the ray parity
            if lo[0] <= c[0] <= hi[0] and lo[1] <= c[1] <= hi[1] and lo[2] <= c[2] <= hi[2]:
                return bool(checker.inside(np.array([c]))[0])
        return False

    def is_valid(state):
        checks[0] += 1
        s = to_array(state)  # the planner samples within the space's bounds and limits
        body = fcl_scene.convex_object(*tp.body_mesh(s, length, **body_options))
        if fcl.collide(body, obstacles, request, fcl.CollisionResult()) > 0:
            return False
        return not centre_inside(s[:3])

    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(is_valid)
    si = setup.getSpaceInformation()
    si.setStateValidityCheckingResolution(RESOLUTION_M / space.getMaximumExtent())
    planner = og.RRT(si)
    planner.setRange(RANGE)
    setup.setPlanner(planner)
    start, goal = from_array(scene.start), from_array(scene.goal)
    setup.setStartAndGoalStates(start, goal)

    t0 = time.perf_counter()
    setup.solve(float(time_limit))
    planning_time = time.perf_counter() - t0
    checks_planning = checks[0]
    answer = {"scenario": scene.name, "seed": int(seed), "planner": "ompl-python rrt",
              "planning_time_s": planning_time, "simplification_time_s": 0.0,
              "validity_checks": checks_planning, "formation": []}
    if setup.haveExactSolutionPath():
        answer["status"] = "solved"
    elif setup.haveSolutionPath():
        answer["status"] = "approximate"
    else:
        answer["status"] = "timeout"
        return answer
    if simplify and answer["status"] == "solved":
        t1 = time.perf_counter()
        setup.simplifySolution(1.0)
        answer["simplification_time_s"] = time.perf_counter() - t1
    path = setup.getSolutionPath()
    answer["formation"] = [to_array(path.getState(i)).tolist() for i in range(path.getStateCount())]
    answer["validity_checks"] = checks[0]
    return answer


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--no-simplify", action="store_true")
    args = parser.parse_args(argv)
    sys.path[:0] = [str(REPO / "python"), str(HERE)]
    answer = plan(args.scenario, args.seed, args.time_limit, simplify=not args.no_simplify)
    sys.stdout.write(json.dumps(answer) + "\n")
    sys.stdout.flush()
    sys.stderr.flush()
    # The wheel's nanobind objects outlive the interpreter's teardown and print leak reports;
    # the answer is out, so leave without running the teardown.
    os._exit(0)


if __name__ == "__main__":
    main()
