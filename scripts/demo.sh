#!/usr/bin/env bash
# Sets everything up (see setup.sh), then runs the main job on the bundled tunnel scenario:
# plan -> view -> synchronized trajectories -> closed-loop flight -> CSVs and figures in out/.
set -euo pipefail
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
"$root/scripts/setup.sh" --target tetherplan   # the demo runs the library only (not the tests)
cd "$root"
export TETHERPLAN_LIB="$root/build/libtetherplan.so"
scenario="$root/scenarios/tunnel/scenario.yaml"
out="$root/out/tunnel"
"$root/.venv/bin/python" "$root/scripts/plot_geometry.py" --out "$root/out/geometry.png"
"$root/scripts/tetherplan" plan "$scenario" --out "$out/path.json"
"$root/scripts/tetherplan" view "$scenario" "$out/path.json" --png "$out/view.png"
"$root/scripts/tetherplan" fly "$scenario" --out "$out/flight"
echo "demo: results in $out (path.json, view.png, flight/: sim.csv, trajectory.csv, figures)"
