#!/usr/bin/env bash
# Formatting and lint, as .ci/run runs them before the tests: clang-format (every C/C++ file),
# ruff (Python), the layer rule of docs/architecture.md, and clang-tidy (.clang-tidy) on core/
# and capi/. Installs what is missing (scripts/setup.sh --no-build). Exits non-zero on any finding.
#   TETHERPLAN_TIDY=0 skips clang-tidy (the slow part: ~5 min on 2 cores).
set -euo pipefail
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
"$root/scripts/setup.sh" --no-build
cd "$root"
status=0

echo "== clang-format"
if ! git ls-files '*.h' '*.cpp' '*.c' | xargs clang-format --dry-run -Werror; then
  echo "lint: clang-format would change the files above (run clang-format -i on them)" >&2
  status=1
fi

echo "== ruff"
"$root/.venv/bin/python" -m ruff check --quiet python tests/python scripts bench examples || status=1

echo "== layers"
"$root/.venv/bin/python" scripts/check_layers.py || status=1

if [ "${TETHERPLAN_TIDY:-1}" != 0 ]; then
  echo "== clang-tidy (core/, capi/)"
  # A configure-only tree for the compile commands (no build needed: no generated headers).
  cmake -S "$root" -B "$root/build-lint" -DCMAKE_BUILD_TYPE=Release -DTETHERPLAN_BUILD_TESTS=OFF \
    -DTETHERPLAN_BUILD_BENCHMARKS=OFF > "$root/build-lint.log" 2>&1 ||
    { cat "$root/build-lint.log" >&2; exit 1; }
  mapfile -t sources < <(git ls-files 'core/*.cpp' 'capi/*.cpp')
  run-clang-tidy -quiet -p "$root/build-lint" -j "${TETHERPLAN_JOBS:-2}" "${sources[@]}" \
    > "$root/build-lint/clang-tidy.log" 2>&1 || {
    grep -E "(warning|error):" "$root/build-lint/clang-tidy.log" | sort -u >&2
    echo "lint: clang-tidy found the problems above (full log: build-lint/clang-tidy.log)" >&2
    status=1
  }
fi
[ $status -eq 0 ] && echo "lint: clean"
exit $status
