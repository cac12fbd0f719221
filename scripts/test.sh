#!/usr/bin/env bash
# Sets everything up (see setup.sh; with chromium for the browser tests, which skip if it
# cannot be installed), then runs every test: ctest for C++ and C, pytest for
# Python. Exits non-zero if anything fails or nothing ran.
set -euo pipefail
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
"$root/scripts/setup.sh" --with-browser
cd "$root"

echo "== C++ and C tests (ctest)"
ctest --test-dir build --output-on-failure --no-tests=error -j"${TETHERPLAN_JOBS:-2}"

echo "== Python tests (pytest)"
set +e
TETHERPLAN_LIB="$root/build/libtetherplan.so" "$root/.venv/bin/python" -m pytest tests/python -q "$@"
status=$?
set -e
if [ $status -eq 5 ]; then echo "test.sh: pytest collected no tests" >&2; exit 1; fi
exit $status
