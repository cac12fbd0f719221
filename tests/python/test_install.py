"""The installed package, as a downstream project uses it (issue #11): `cmake --install` of the
build tree into a temporary prefix, then examples/c built against it with find_package(tetherplan)
and with pkg-config, run on the tunnel; the Python example prints the same waypoints.

The build tree is the one of $TETHERPLAN_LIB (scripts/test.sh: build/), else <repo>/build.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"
WAYPOINT = re.compile(r"^ *\d+  uav1 \[.*\]  uav2 \[.*\]$", re.M)


def build_tree() -> pathlib.Path:
    lib = os.environ.get("TETHERPLAN_LIB")
    build = pathlib.Path(lib).resolve().parent if lib else ROOT / "build"
    cache = build / "CMakeCache.txt"
    if not cache.exists():
        pytest.skip(f"no CMake build tree at {build} (TETHERPLAN_LIB names its library)")
    if re.search(r"^TETHERPLAN_SANITIZE:STRING=.+$", cache.read_text(), re.M):
        pytest.skip(f"{build} is a sanitized build: its library needs the sanitizer runtime")
    return build


def run(args, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300,
                            **kwargs)
    assert result.returncode == 0, f"{args}:\n{result.stdout}\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def prefix(tmp_path_factory) -> pathlib.Path:
    prefix = tmp_path_factory.mktemp("prefix")
    run(["cmake", "--install", build_tree(), "--prefix", prefix])
    return prefix


@pytest.fixture(scope="module")
def c_example(prefix, tmp_path_factory) -> pathlib.Path:
    """examples/c configured and built as a separate project against the prefix."""
    build = tmp_path_factory.mktemp("cmake-build")
    run(["cmake", "-S", ROOT / "examples" / "c", "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}",
         "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", build])
    return build / "plan_tunnel"


def test_install_lays_out_header_library_and_package_files(prefix):
    lib = prefix / "lib"
    assert (prefix / "include" / "tetherplan.h").is_file()
    # The SONAME chain: the namelink for the linker, the SONAME for the loader.
    assert os.readlink(lib / "libtetherplan.so") == "libtetherplan.so.0"
    assert os.readlink(lib / "libtetherplan.so.0").startswith("libtetherplan.so.0.")
    for name in ("tetherplanConfig.cmake", "tetherplanConfigVersion.cmake",
                 "tetherplanTargets.cmake"):
        assert (lib / "cmake" / "tetherplan" / name).is_file()
    # The consumer's usage requirements are the C header's directory only (no Eigen, OMPL, ...).
    targets = (lib / "cmake" / "tetherplan" / "tetherplanTargets.cmake").read_text()
    assert 'INTERFACE_INCLUDE_DIRECTORIES "${_IMPORT_PREFIX}/include"' in targets
    assert "INTERFACE_LINK_LIBRARIES" not in targets


def test_the_c_example_builds_with_find_package_and_with_pkg_config(prefix, c_example, tmp_path):
    by_cmake = run([c_example, TUNNEL], cwd=tmp_path).stdout

    if shutil.which("pkg-config") is None:
        pytest.skip("pkg-config is not installed")
    env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / "lib" / "pkgconfig"))
    flags = run(["pkg-config", "--cflags", "--libs", "tetherplan"], env=env).stdout.split()
    exe = tmp_path / "plan_tunnel_pc"
    run([os.environ.get("CC", "cc"), "-std=c99", "-Wall", "-Wextra", "-Werror", "-o", exe,
         ROOT / "examples" / "c" / "plan_tunnel.c", *flags])
    env = dict(os.environ, LD_LIBRARY_PATH=str(prefix / "lib"))
    by_pkg_config = run([exe, TUNNEL], cwd=tmp_path, env=env).stdout

    assert by_cmake.startswith("tetherplan 0.") and "solved: " in by_cmake
    assert len(WAYPOINT.findall(by_cmake)) >= 2
    assert by_pkg_config == by_cmake


def test_the_python_example_prints_what_the_c_example_prints(prefix, c_example, tmp_path):
    env = dict(os.environ, TETHERPLAN_LIB=str(prefix / "lib" / "libtetherplan.so"),
               PYTHONPATH=str(ROOT / "python"))
    python = run([sys.executable, ROOT / "examples" / "python" / "plan_tunnel.py", TUNNEL],
                 cwd=tmp_path, env=env).stdout
    c = run([c_example, TUNNEL], cwd=tmp_path).stdout
    assert WAYPOINT.findall(python) == WAYPOINT.findall(c) != []
