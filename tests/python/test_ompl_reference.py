"""The fair OMPL-Python reference pipeline (ompl_reference.py) does tetherplan's job:

* one seed on the tunnel solves, from exactly the start to exactly the goal, and its path passes
  the core's dense re-check (``Path.from_formation``) and the numpy ``dense_check``; the UAV
  lengths the reference summed over its own re-check samples equal the core's over its samples
  (so its port of SegmentCount and the interpolation sample the path exactly as the core does);
* the wheel's compound space (run in the reference's process) measures FormationMetric's
  distance, |Δc| + (d_max/2)(|Δψ| + |Δθ|) + w_d|Δd|, with w_d = DistanceWeight (0.93 on the
  tunnel, as formation_space.h states), and interpolates as the core does;
* ``grow_body`` pushes every support line of the body out by the clearance, as
  Scene::CheckWithMargin's grown body.

The wheel is never imported here (its libompl differs from libtetherplan's).
"""

import importlib.util
import math

import numpy as np
import pytest

import tetherplan as tp

import dense_check
import ompl_reference

SCENARIOS = dense_check.scenario_paths()
HAVE_REFERENCE_DEPENDENCIES = all(importlib.util.find_spec(m) for m in ("ompl", "fcl"))
needs_reference = pytest.mark.skipif(not HAVE_REFERENCE_DEPENDENCIES,
                                     reason="the reference needs the ompl wheel and python-fcl")
# tunnel seed 1 solves in about 2 s of search and 2 s of simplification and re-check here.
TIME_LIMIT_S = 120.0


@pytest.fixture(scope="module")
def tunnel():
    return tp.Scene.load(SCENARIOS["tunnel"])


@needs_reference
def test_reference_path_passes_the_cores_dense_recheck(tunnel):
    answer = ompl_reference.run_reference(SCENARIOS["tunnel"], 1, TIME_LIMIT_S)
    print(f"\n[tunnel seed 1] reference: {answer['status']}, CPU {answer['cpu_time_s']:.1f} s, "
          f"{answer['validity_checks']} checks, {len(answer['formation'])} waypoints")
    assert answer["status"] == "solved", answer["status"]
    formation = np.array(answer["formation"])
    np.testing.assert_array_equal(formation[0], tunnel.start)
    np.testing.assert_array_equal(formation[-1], tunnel.goal)
    assert answer["validity_checks"] > answer["search_checks"] > 0
    resolution = tunnel.plan_options().motion_resolution
    core = tp.Path.from_formation(tunnel, formation, resolution)  # raises if the core rejects it
    assert core.stats.uav1_length == pytest.approx(answer["uav1_length_m"], rel=1e-9)
    assert core.stats.uav2_length == pytest.approx(answer["uav2_length_m"], rel=1e-9)
    report = dense_check.DenseChecker.from_scene(tunnel).check(formation)
    assert report.ok, report.summary()


@needs_reference
def test_reference_space_measures_the_formation_metric(tunnel):
    probe = ompl_reference.run_reference(SCENARIOS["tunnel"], 7, 60.0,
                                         extra_args=["--metric-pairs", "300"])
    limits = tunnel.info.limits
    half_dmax = 0.5 * limits.distance_max
    weight = ompl_reference.distance_weight(limits.distance_min, limits.distance_max,
                                            tunnel.rope_length)
    assert weight == pytest.approx(0.93, abs=0.005)  # formation_space.h's figure for this rope
    assert probe["distance_weight"] == pytest.approx(weight, rel=1e-12)
    for (a, b), distance, mid in zip(probe["pairs"], probe["distances"], probe["midpoints"],
                                     strict=True):
        expected = (math.dist(a[:3], b[:3])
                    + half_dmax * (abs(ompl_reference.wrap_angle(b[3] - a[3])) + abs(b[5] - a[5]))
                    + weight * abs(b[4] - a[4]))
        assert distance == pytest.approx(expected, rel=1e-12, abs=1e-12)
        core_mid = ompl_reference.interpolate(a, b, 0.5)
        assert abs(ompl_reference.wrap_angle(mid[3] - core_mid[3])) < 1e-12
        np.testing.assert_allclose(np.delete(mid, 3), np.delete(core_mid, 3), atol=1e-12)


def test_grow_body_pushes_every_support_line_out(tunnel):
    rng = np.random.default_rng(5)
    options = tunnel.body_options
    k_count = options["directions"]
    step = 2 * math.pi / k_count
    for _ in range(50):
        state = [*rng.uniform(-1, 1, 3), rng.uniform(-math.pi, math.pi), rng.uniform(0.3, 1.1),
                 rng.uniform(-1.0, 1.0)]
        grow = rng.uniform(0.001, 0.1)
        vertices, _ = tp.body_mesh(state, tunnel.rope_length, **options)
        grown = ompl_reference.grow_body(vertices, state, grow, k_count)
        yaw, theta = state[3], state[5]
        centre = np.array(state[:3])
        e_u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        across = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        angles = np.arange(k_count) * step + theta

        def supports(v, centre=centre, e_u=e_u, angles=angles):
            rel = v - centre
            u, w = rel @ e_u, rel[:, 2]
            return np.max(np.outer(np.cos(angles), u) + np.outer(np.sin(angles), w), axis=1)

        np.testing.assert_allclose(supports(grown) - supports(vertices), grow, atol=1e-9)
        thickness = np.ptp((grown - centre) @ across) - np.ptp((vertices - centre) @ across)
        assert thickness == pytest.approx(2 * grow, abs=1e-9)
