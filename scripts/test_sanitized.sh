#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMakePresets.json:
# debug-asan-ubsan, build-asan/): every C++ and C test (ctest), then the Python tests against the
# sanitized library (libasan preloaded into the interpreter; leak checks off there, since
# CPython itself keeps allocations to exit). Set-up as scripts/setup.sh (dependencies and .venv).
# --tsan instead builds the threading tests with ThreadSanitizer (preset tsan, build-tsan/: the
# test programs holding a test whose name matches the preset's filter) and runs them.
#   scripts/test_sanitized.sh [--ctest-only] [pytest args...]
#   scripts/test_sanitized.sh --tsan
set -euo pipefail
ctest_only=0
if [ "${1:-}" = "--ctest-only" ]; then ctest_only=1; shift; fi
tsan=0
if [ "${1:-}" = "--tsan" ]; then tsan=1; shift; fi
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
"$root/scripts/setup.sh" --no-build
cd "$root"
jobs=${TETHERPLAN_JOBS:-2}

if [ $tsan -eq 1 ]; then
  # The filter lives once, in CMakePresets.json; the programs are those with a matching test.
  filter=$(python3 -c 'import json; print(next(p["filter"]["include"]["name"] for p in
    json.load(open("CMakePresets.json"))["testPresets"] if p["name"] == "tsan"))')
  mapfile -t programs < <(grep -lE "^TEST(_F)?\([A-Za-z0-9_]*(${filter})|^TEST(_F)?\([A-Za-z0-9_]+, *[A-Za-z0-9_]*(${filter})" \
    -r tests/core tests/capi | xargs -n1 basename | sed 's/\.[a-z]*$//' | sort)
  if [ ! -f build-tsan/CMakeCache.txt ]; then
    cmake --preset tsan > build-tsan.configure.log 2>&1 ||
      { cat build-tsan.configure.log >&2; exit 1; }
  fi
  echo "tsan: building ${programs[*]} (log: build-tsan/build.log)"
  cmake --build build-tsan -j"$jobs" --target "${programs[@]}" > build-tsan/build.log 2>&1 ||
    { tail -n 60 build-tsan/build.log >&2; echo "tsan: build failed" >&2; exit 1; }
  echo "== threading tests under ThreadSanitizer (ctest, filter '$filter')"
  exec ctest --preset tsan --no-tests=error -j"$jobs"
fi
if [ ! -f build-asan/CMakeCache.txt ]; then
  cmake --preset debug-asan-ubsan > build-asan.configure.log 2>&1 ||
    { cat build-asan.configure.log >&2; exit 1; }
fi
echo "sanitized: building (log: build-asan/build.log)"
cmake --build build-asan -j"$jobs" > build-asan/build.log 2>&1 ||
  { tail -n 60 build-asan/build.log >&2; echo "sanitized: build failed" >&2; exit 1; }

echo "== C++ and C tests under ASan + UBSan (ctest)"
ctest --preset debug-asan-ubsan --no-tests=error -j"$jobs"
[ $ctest_only -eq 1 ] && exit 0

echo "== Python tests against the sanitized library"
libasan=$(gcc -print-file-name=libasan.so)
libubsan=$(gcc -print-file-name=libubsan.so)
set +e
LD_PRELOAD="$libasan:$libubsan" ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  TETHERPLAN_LIB="$root/build-asan/libtetherplan.so" \
  "$root/.venv/bin/python" -m pytest tests/python -q -p no:cacheprovider "$@"
status=$?
set -e
if [ $status -eq 5 ]; then echo "test_sanitized.sh: pytest collected no tests" >&2; exit 1; fi
exit $status
