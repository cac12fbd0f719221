#!/usr/bin/env bash
# Builds the libFuzzer targets (CMakePresets.json: fuzz, clang with ASan + UBSan, build-fuzz/)
# and runs each, seeded from scenarios/ and tests/fuzz/corpus/. A crash, a sanitizer report, an
# exception the C ABI would call internal, or an input that runs longer than --timeout seconds
# (a hang) stops the run with the input saved under build-fuzz/artifacts/ and exits non-zero.
#   scripts/fuzz.sh [--seconds N] [--runs N] [--timeout S] [--target NAME] [-- libFuzzer args...]
# --seconds N: each target runs N seconds (default 60); --runs N: each target runs N inputs
# instead. The corpus each run grows is kept in build-fuzz/corpus/<target>/ for the next.
set -euo pipefail
seconds=60
runs=""
timeout=10
targets=(fuzz_scenario_yaml fuzz_mesh)
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --target) targets=("$2"); shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "fuzz.sh: unknown argument '$1' (see the comment at the top)" >&2; exit 2 ;;
  esac
done
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
"$root/scripts/setup.sh" --no-build
cd "$root"
jobs=${TETHERPLAN_JOBS:-2}
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  launcher=()
  command -v ccache > /dev/null &&
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake --preset fuzz "${launcher[@]+"${launcher[@]}"}" > build-fuzz.configure.log 2>&1 ||
    { cat build-fuzz.configure.log >&2; exit 1; }
fi
echo "fuzz: building ${targets[*]} (log: build-fuzz/build.log)"
cmake --build build-fuzz -j"$jobs" --target "${targets[@]}" > build-fuzz/build.log 2>&1 ||
  { tail -n 60 build-fuzz/build.log >&2; echo "fuzz: build failed" >&2; exit 1; }

# Seeds: the shipped scenarios (their YAML for one target, their meshes for the other), besides
# each target's committed corpus tests/fuzz/corpus/<target>/.
seeds=build-fuzz/seeds
rm -rf "$seeds/fuzz_scenario_yaml" "$seeds/fuzz_mesh"
mkdir -p "$seeds/fuzz_scenario_yaml" "$seeds/fuzz_mesh"
for dir in scenarios/*/; do
  name=$(basename "$dir")
  cp "$dir/scenario.yaml" "$seeds/fuzz_scenario_yaml/$name.yaml"
  for mesh in "$dir"*.stl; do cp "$mesh" "$seeds/fuzz_mesh/${name}_$(basename "$mesh")"; done
done

# Fast unwinding (the default): full stacks (fast_unwind_on_malloc=0) cost 20x the executions.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p build-fuzz/artifacts
# The targets write the inputs the core reads from files under TMPDIR (a directory per
# process, left behind when libFuzzer ends by _Exit).
export TMPDIR=$root/build-fuzz/tmp
mkdir -p "$TMPDIR"
status=0
for target in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$target
  mkdir -p "$corpus"
  limit=(-max_total_time="$seconds")
  [ -n "$runs" ] && limit=(-runs="$runs")
  args=("${limit[@]}" -timeout="$timeout" -rss_limit_mb=2048 -max_len=65536
        -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$target-")
  [ -f "tests/fuzz/$target.dict" ] && args+=(-dict="tests/fuzz/$target.dict")
  committed=()
  [ -d "tests/fuzz/corpus/$target" ] && committed=("tests/fuzz/corpus/$target")
  echo "== $target ${limit[*]} -timeout=$timeout (log: build-fuzz/$target.log)"
  set +e
  "build-fuzz/$target" "${args[@]}" "${extra[@]+"${extra[@]}"}" "$corpus" \
    "$seeds/$target" "${committed[@]+"${committed[@]}"}" > "build-fuzz/$target.log" 2>&1
  code=$?
  set -e
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ *DONE)" \
    "build-fuzz/$target.log" || true
  echo "   corpus: $(find "$corpus" -type f | wc -l) inputs in $corpus"
  if [ $code -ne 0 ]; then
    tail -n 60 "build-fuzz/$target.log" >&2
    echo "fuzz: $target FAILED (exit $code); the input is in build-fuzz/artifacts/" >&2
    status=1
  fi
done
exit $status
