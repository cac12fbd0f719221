#!/usr/bin/env python3
"""Plans a bundled scenario (default settings of its scenario file) with the installed tetherplan
package and prints the waypoints of both UAVs: the Python twin of examples/c/plan_tunnel.c.

    python plan_tunnel.py SCENARIO.yaml      # after `pip install <repo>`

Exit status: 0 solved, 2 not solved, 1 error.
"""

import sys

import tetherplan as tp


def main(argv) -> int:
    if len(argv) != 2:
        print("usage: plan_tunnel.py SCENARIO.yaml", file=sys.stderr)
        return 1
    print(f"tetherplan {tp.version()} (bindings {tp.__version__})")
    try:
        path = tp.Scene.load(argv[1]).plan()
    except tp.TetherplanError as error:
        print(f"plan_tunnel.py: {error.message}", file=sys.stderr)
        return 1
    if path.status != "solved":
        print(f"not solved: {path.status}")
        return 2
    stats = path.stats
    print(f"solved: {len(path.uav1)} waypoints, UAV path lengths {stats.uav1_length:.2f} / "
          f"{stats.uav2_length:.2f} m")
    for k, (p1, p2) in enumerate(zip(path.uav1, path.uav2, strict=True)):
        print(f"{k:3d}  uav1 [{p1[0]:7.3f} {p1[1]:7.3f} {p1[2]:7.3f}]  "
              f"uav2 [{p2[0]:7.3f} {p2[1]:7.3f} {p2[2]:7.3f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
