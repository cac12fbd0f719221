"""Mesh-size independence (issue 14 item 2): the tunnel as shipped (108 triangles) against the
same geometry re-tessellated into about ``--triangles`` triangles (default 1,000,000).

Every triangle of ``scenarios/tunnel``'s two STL files is cut into k x k triangles on a
barycentric grid (points on a shared edge are computed alike from both sides, so the surface
stays welded and closed), written with a copy of the scenario to a temporary directory. For each
library given (``--lib``, e.g. the build before and after a change) and each of the two
scenarios, a fresh process loads the scene and reports the load's CPU and wall time, its peak
RSS (``/usr/bin/time -v``), the CPU time of a validity check over ``--states`` random states
(one ``Scene.check`` call), and the CPU time of planning rrt for seeds 1..``--seeds`` (one
thread; median, and whether the paths are the same as on the 108-triangle tunnel with that
library). Libraries and scenarios alternate, so a load on the machine hits them alike.

    .venv/bin/python bench/mesh_size_bench.py --lib /tmp/before/libtetherplan.so \\
        --lib build/libtetherplan.so
"""

import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from mesh_load_bench import write_binary_stl  # this directory is on sys.path when run

REPO = Path(__file__).resolve().parent.parent

# Runs in the child: loads, checks, plans; prints one JSON line.
CHILD = """
import hashlib, json, statistics, sys, time
import numpy as np
import tetherplan as tp
path, states, seeds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
t0, c0 = time.perf_counter(), time.process_time()
scene = tp.Scene.load(path)
t1, c1 = time.perf_counter(), time.process_time()
rng = np.random.default_rng(7)
lo, hi = np.array([-1.5, -3.0, 0.0]), np.array([3.5, 3.0, 3.0])
x = np.column_stack([rng.uniform(lo, hi, (states, 3)), rng.uniform(-np.pi, np.pi, states),
                     rng.uniform(0.3, 1.1, states), rng.uniform(-1.0, 1.0, states)])
c2 = time.process_time()
rules = scene.check(x)
check_us = (time.process_time() - c2) / states * 1e6
plan_ms, paths, checks = [], [], []
for seed in range(1, seeds + 1):
    c3 = time.process_time()
    result = scene.plan(seed=seed, threads=1)
    plan_ms.append((time.process_time() - c3) * 1e3)
    assert result.solved, (seed, result.status)
    paths.append(hashlib.sha1(np.ascontiguousarray(result.formation).tobytes()).hexdigest())
    checks.append(result.stats.validity_checks)
triangles = sum(r["triangles"] for r in scene.obstacle_reports())
print(json.dumps({"load_cpu_s": c1 - c0, "load_wall_s": t1 - t0, "check_us": check_us,
                  "valid": int((rules == 0).sum()),
                  "rules": hashlib.sha1(rules.tobytes()).hexdigest(),
                  "plan_median_ms": statistics.median(plan_ms), "paths": paths,
                  "checks": statistics.median(checks), "triangles": triangles}))
"""


def read_binary_stl(path):
    data = Path(path).read_bytes()
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * count:
        sys.exit(f"{path}: not a binary STL")
    record = np.frombuffer(data, dtype=[("normal", "<f4", 3), ("v", "<f4", (3, 3)),
                                        ("attr", "<u2")], count=count, offset=84)
    return record["v"].astype(np.float64)


def subdivide(triangles, k):
    """Each triangle (A, B, C) cut into k^2 on the grid P(i, j) = (A (k-i-j) + B i + C j) / k,
    same orientation. A point on an edge has one zero weight, so it is the sum of the same two
    products whichever triangle computes it: shared edges get bit-identical points."""
    corners = []  # (i, j) of each sub-triangle's corners, counter-clockwise like (A, B, C)
    for i in range(k):
        for j in range(k - i):
            corners.append([(i, j), (i + 1, j), (i, j + 1)])
            if i + j <= k - 2:
                corners.append([(i + 1, j), (i + 1, j + 1), (i, j + 1)])
    ij = np.array(corners, dtype=np.float64)  # (k^2, 3, 2)
    wb, wc = ij[..., 0], ij[..., 1]
    wa = k - wb - wc
    a, b, c = (triangles[:, n][:, None, None, :] for n in range(3))
    points = (a * wa[None, ..., None] + b * wb[None, ..., None]) + c * wc[None, ..., None]
    return (points / k).reshape(-1, 3, 3).astype(np.float32)


def run_child(lib, scenario, states, seeds):
    env = dict(os.environ, TETHERPLAN_LIB=str(lib))
    env["PYTHONPATH"] = str(REPO / "python") + os.pathsep + env.get("PYTHONPATH", "")
    command = ["/usr/bin/time", "-v", sys.executable, "-c", CHILD, str(scenario), str(states),
               str(seeds)]
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"child failed:\n{done.stdout}\n{done.stderr}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    rss_kib = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr).group(1))
    result["peak_rss_mib"] = rss_kib / 1024
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--lib", action="append", type=Path,
                        help="libtetherplan.so to measure (repeat; default build/)")
    parser.add_argument("--triangles", type=int, default=1_000_000)
    parser.add_argument("--states", type=int, default=20000)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--runs", type=int, default=1, help="rounds over libraries x scenes")
    args = parser.parse_args()
    libs = args.lib or [REPO / "build" / "libtetherplan.so"]
    source = REPO / "scenarios" / "tunnel"
    meshes = {name: read_binary_stl(source / name) for name in ("ground.stl", "tunnel.stl")}
    shipped = sum(len(m) for m in meshes.values())
    k = max(1, round(np.sqrt(args.triangles / shipped)))
    with tempfile.TemporaryDirectory(prefix="tetherplan_mesh_size_") as tmp:
        fine = Path(tmp)
        for name, triangles in meshes.items():
            write_binary_stl(fine / name, subdivide(triangles, k))
        shutil.copy(source / "scenario.yaml", fine / "scenario.yaml")
        scenes = {f"{shipped}": source / "scenario.yaml",
                  f"{shipped * k * k}": fine / "scenario.yaml"}
        print(f"tunnel: {shipped} triangles, re-tessellated k = {k}: {shipped * k * k:,}")
        results = {}
        for _ in range(args.runs):
            for lib in libs:
                for label, scenario in scenes.items():
                    r = run_child(lib, scenario, args.states, args.seeds)
                    results.setdefault((str(lib), label), []).append(r)
                    same = ""
                    if label != f"{shipped}" and (str(lib), f"{shipped}") in results:
                        base = results[(str(lib), f"{shipped}")][-1]
                        equal = sum(a == b for a, b in zip(r["paths"], base["paths"], strict=True))
                        same = (f", paths as on {shipped}: {equal}"
                                f"/{len(r['paths'])}, check verdicts "
                                f"{'same' if r['rules'] == base['rules'] else 'DIFFER'}")
                    print(f"{lib} {label:>8} triangles: load {r['load_cpu_s']:.3f} s CPU "
                          f"({r['load_wall_s']:.3f} s wall), peak RSS {r['peak_rss_mib']:.0f} MiB, "
                          f"check {r['check_us']:.2f} us, rrt median {r['plan_median_ms']:.1f} ms "
                          f"CPU ({r['checks']:.0f} checks){same}", flush=True)


if __name__ == "__main__":
    main()
