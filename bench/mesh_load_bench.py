"""Load budget of a big mesh (issue 9): file -> scene ready to check, wall time and peak RSS.

Writes a binary STL of a finely tessellated closed box -- the tunnel scenario's bulkhead, a wall
0.2 m thick across the bounds -- with about ``--triangles`` triangles (default 2,000,000), a
scenario naming it, and loads that scenario with ``tetherplan.Scene.load`` in a fresh Python
process under ``/usr/bin/time -v``, ``--runs`` times. Prints the median wall and CPU time of the
load (measured inside the process, so the interpreter's start is not counted; the load is
single-threaded, so on a busy machine its CPU time is what an idle one would take), the peak
RSS, and the peak RSS of the same process loading a one-box scene (the interpreter and the
library), so the difference is what the mesh costs. Also checks that the scene answers a query
and, with ``--report``, prints the obstacle report (triangles loaded, dropped, welded).

    TETHERPLAN_LIB=build/libtetherplan.so .venv/bin/python bench/mesh_load_bench.py
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent

SCENARIO = """name: mesh_load_bench
rope_length: 1.2
uav_radius: 0.08
bounds: {{min: [-1.5, -3.0, 0.0], max: [3.5, 3.0, 3.0]}}
distance: [0.3, 1.1]
obstacles:
  - {{mesh: {mesh}, position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1.0}}
start: [-1.0, 1.2, 1.9, 90, 0.7, 0]
goal: [3.0, -1.2, 0.8, 90, 0.7, 0]
"""

# Runs in the child: loads, times the load alone, checks one state.
CHILD = """
import sys, time
import tetherplan as tp
t0, c0 = time.perf_counter(), time.process_time()
scene = tp.Scene.load(sys.argv[1])
t1, c1 = time.perf_counter(), time.process_time()
assert scene.rule(scene.start) == "valid", scene.rule(scene.start)
print(f"load_s {t1 - t0:.4f} cpu_s {c1 - c0:.4f}")
if len(sys.argv) > 2:
    print("report", scene.obstacle_reports())
"""


def box_grid(lo, hi, n):
    """A closed, outward box [lo, hi] with each face an n x n grid of quads: 12 n^2 triangles,
    shape (12 n^2, 3, 3)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    s = np.linspace(0.0, 1.0, n + 1)
    u, v = np.meshgrid(s[:-1], s[:-1], indexing="ij")
    du = 1.0 / n
    quads = np.stack([np.stack([u, v], -1), np.stack([u + du, v], -1),
                      np.stack([u + du, v + du], -1), np.stack([u, v + du], -1)], 2)
    quads = quads.reshape(-1, 4, 2)  # corners counter-clockwise in (a, b)
    faces = []
    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3  # (a, b, axis) is right-handed
        for side, value in ((1, hi[axis]), (-1, lo[axis])):
            p = np.empty(quads.shape[:2] + (3,))
            p[..., axis] = value
            p[..., a] = lo[a] + quads[..., 0] * (hi[a] - lo[a])
            p[..., b] = lo[b] + quads[..., 1] * (hi[b] - lo[b])
            tris = np.concatenate([p[:, [0, 1, 2]], p[:, [0, 2, 3]]])
            if side < 0:
                tris = tris[:, ::-1]  # the far side faces the other way
            faces.append(tris)
    return np.concatenate(faces)


def write_binary_stl(path, triangles):
    record = np.zeros(len(triangles), dtype=[("normal", "<f4", 3), ("v", "<f4", (3, 3)),
                                             ("attr", "<u2")])
    record["v"] = triangles
    with open(path, "wb") as f:
        f.write(b"tetherplan mesh_load_bench".ljust(80, b" "))
        f.write(np.uint32(len(triangles)).tobytes())
        record.tofile(f)


def run_child(scenario, report):
    env = dict(os.environ)
    env.setdefault("TETHERPLAN_LIB", str(REPO / "build" / "libtetherplan.so"))
    env["PYTHONPATH"] = str(REPO / "python") + os.pathsep + env.get("PYTHONPATH", "")
    command = ["/usr/bin/time", "-v", sys.executable, "-c", CHILD, str(scenario)]
    if report:
        command.append("report")
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"load failed:\n{done.stdout}\n{done.stderr}")
    load_s, cpu_s = map(float, re.search(r"load_s (\S+) cpu_s (\S+)", done.stdout).groups())
    rss_kib = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr).group(1))
    reported = re.search(r"report (.*)", done.stdout)
    return load_s, cpu_s, rss_kib / 1024, reported.group(1) if reported else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--triangles", type=int, default=2_000_000)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--report", action="store_true", help="print the obstacle report")
    args = parser.parse_args()
    n = int(np.ceil(np.sqrt(args.triangles / 12)))
    with tempfile.TemporaryDirectory(prefix="tetherplan_mesh_bench_") as tmp:
        tmp = Path(tmp)
        wall = box_grid([0.9, -3.0, 0.0], [1.1, 3.0, 3.0], n)
        write_binary_stl(tmp / "wall.stl", wall)
        write_binary_stl(tmp / "small.stl", box_grid([0.9, -3.0, 0.0], [1.1, 3.0, 3.0], 1))
        (tmp / "big.yaml").write_text(SCENARIO.format(mesh="wall.stl"))
        (tmp / "small.yaml").write_text(SCENARIO.format(mesh="small.stl"))
        size_mb = (tmp / "wall.stl").stat().st_size / 1e6
        print(f"wall: {len(wall):,} triangles, binary STL {size_mb:.0f} MB")
        _, _, base_mb, _ = run_child(tmp / "small.yaml", False)
        times, cpus, peaks = [], [], []
        for run in range(args.runs):
            load_s, cpu_s, peak_mb, reported = run_child(tmp / "big.yaml",
                                                         args.report and run == 0)
            times.append(load_s)
            cpus.append(cpu_s)
            peaks.append(peak_mb)
            print(f"run {run + 1}: load {load_s:.2f} s wall, {cpu_s:.2f} s CPU, peak RSS "
                  f"{peak_mb:.0f} MiB" + (f", report {reported}" if reported else ""))
        print(f"median load {statistics.median(times):.2f} s wall, {statistics.median(cpus):.2f} s "
              f"CPU (target <= 5 s; the CPU time is the wall time of an idle machine), peak RSS "
              f"{max(peaks):.0f} MiB (target <= 1024 MiB; {base_mb:.0f} MiB with a 12-triangle "
              f"mesh)")


if __name__ == "__main__":
    main()
