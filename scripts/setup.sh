#!/usr/bin/env bash
# Shared set-up for demo.sh and test.sh: installs what is missing (Debian packages, the
# project-local .venv), then configures and builds. Re-running it only rebuilds what changed.
#   --no-build    stop after the dependencies (scripts/lint.sh uses this)
#   --target T    build only target T and what it needs (scripts/demo.sh: the library)
#   --with-browser  also install Debian's chromium for the browser tests (scripts/test.sh);
#                 if it cannot be installed, a warning: tests/python/test_browser.py skips
# The build prints a line per compiled file ([NN%] Building ...); the full log is build/build.log.
# Under CI (CI=true) warnings are errors. ccache, when installed, caches the compilations.
set -euo pipefail
build=1
browser=0
targets=()
what=everything
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) build=0 ;;
    --with-browser) browser=1 ;;
    --target) targets+=(--target "$2"); what="$2"; shift ;;
    *) echo "setup: unknown argument $1" >&2; exit 1 ;;
  esac
  shift
done

root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
cd "$root"

debian_packages=(build-essential cmake pkg-config python3 python3-venv
  libeigen3-dev libompl-dev libfcl-dev libassimp-dev libnlopt-cxx-dev libyaml-cpp-dev
  libgtest-dev libbenchmark-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev clang-format clang-tidy ccache clang libclang-rt-dev)

missing=()
for pkg in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
# A python3 from elsewhere (pyenv, a distribution build) brings its own venv module.
if [ ${#missing[@]} -gt 0 ] && command -v python3 >/dev/null && python3 -c 'import venv, ensurepip' 2>/dev/null; then
  filtered=()
  for pkg in "${missing[@]}"; do
    case "$pkg" in python3|python3-venv) ;; *) filtered+=("$pkg") ;; esac
  done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi
# apt-get as root or through sudo; status 2 when neither is available.
apt_install() {
  if [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq &&
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@"
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    sudo apt-get update -qq &&
      sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@"
  else
    return 2
  fi
}
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  set +e
  apt_install "${missing[@]}"
  status=$?
  set -e
  if [ $status -eq 2 ]; then
    echo "setup: missing packages and no root or sudo. Install them with:" >&2
    echo "  sudo apt-get install ${missing[*]}" >&2
  fi
  [ $status -eq 0 ] || exit 1
fi
# The browser of the browser tests only: without it they skip, so a failure is a warning.
if [ $browser -eq 1 ] && ! dpkg-query -W -f='${Status}' chromium 2>/dev/null |
    grep -q "install ok installed"; then
  echo "setup: installing Debian package chromium (browser tests)"
  apt_install chromium ||
    echo "setup: warning: could not install chromium; the browser tests will be skipped" >&2
fi

# Python: a project-local .venv, reinstalled only when the requirements change.
requirements="$root/python/requirements.txt"
stamp="$root/.venv/.requirements.sha256"
if [ ! -x "$root/.venv/bin/python" ]; then
  echo "setup: creating .venv"
  python3 -m venv "$root/.venv"
fi
want=$(sha256sum "$requirements" | cut -d' ' -f1)
# pip mostly downloads and unpacks while the build below mostly compiles: pip runs in the
# background, beside the build (a fresh demo.sh waits for the longer of the two, not the sum).
pip_pid=
pip_log="$root/.venv/pip-install.log"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing Python packages into .venv (log: .venv/pip-install.log)"
  "$root/.venv/bin/python" -m pip install -q --disable-pip-version-check -r "$requirements" \
    > "$pip_log" 2>&1 &
  pip_pid=$!
  # Interrupted (a background job ignores SIGINT) or failed elsewhere: no pip left running.
  trap '[ -z "$pip_pid" ] || kill "$pip_pid" 2>/dev/null || true' EXIT
fi
python_ready() {  # waits for pip, if it runs; then the package's byte-code
  if [ -n "$pip_pid" ]; then
    if ! wait "$pip_pid"; then
      cat "$pip_log" >&2
      echo "setup: installing the Python packages failed" >&2
      exit 1
    fi
    pip_pid=
    echo "$want" > "$stamp"
    echo "setup: Python packages installed"
  fi
  # Byte-code of the package now, so that the CLI starts without compiling it (a tenth of a
  # second), also where PYTHONDONTWRITEBYTECODE keeps Python from caching it; stale files only.
  "$root/.venv/bin/python" -m compileall -q "$root/python/tetherplan" || true  # errors: at import
}

pip_finish_quietly() {  # a failed set-up still lets pip end (a killed one can leave a half package)
  [ -z "$pip_pid" ] || wait "$pip_pid" || true
  pip_pid=
}

[ $build -eq 1 ] || { python_ready; exit 0; }

# Build (Release by default). Two jobs: the machines have two cores.
jobs=${TETHERPLAN_JOBS:-2}
# Paths relative to the work tree in ccache's keys: other trees and build dirs at the same depth
# (build-pip/ of tests/python/test_pip_install.py) reuse the compilations.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
if [ ! -f "$root/build/CMakeCache.txt" ]; then
  werror=OFF
  [ "${CI:-}" = true ] && werror=ON
  launcher=()
  command -v ccache >/dev/null &&
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  echo "setup: configuring build/ (log: build.configure.log)"
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DTETHERPLAN_WERROR=$werror \
    "${launcher[@]+"${launcher[@]}"}" > "$root/build.configure.log" 2>&1 ||
    { cat "$root/build.configure.log" >&2; pip_finish_quietly; exit 1; }
fi
echo "setup: building $what with $jobs jobs (log: build/build.log)"
set +e
cmake --build "$root/build" -j"$jobs" "${targets[@]+"${targets[@]}"}" 2>&1 |
  tee "$root/build/build.log" | grep --line-buffered -E '^\[ *[0-9]+%\] (Building|Linking)'
status=${PIPESTATUS[0]}
set -e
if [ "$status" -ne 0 ]; then
  pip_finish_quietly
  tail -n 60 "$root/build/build.log" >&2
  echo "setup: build failed" >&2
  exit 1
fi
python_ready
