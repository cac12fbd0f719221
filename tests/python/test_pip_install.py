"""`pip install <repo>` into a fresh virtual environment (issue #11): the `tetherplan` command and
`import tetherplan` work from outside the repository with the library bundled in the package.

No network and little time: the new environment sees the project environment's packages
(numpy, matplotlib, scikit-build-core) through a .pth file, pip runs with --no-index and
--no-build-isolation, and the CMake build goes to <repo>/build-pip with ccache, whose keys
match build/'s (same depth below the tree, same flags), so a tree built by scripts/setup.sh
compiles nothing again. Skipped, saying why, without scikit-build-core in this environment
(python/requirements.txt has it) or with TETHERPLAN_SKIP_PIP_TEST=1 (e.g. no C++ toolchain);
`pytest -m "not pip_install"` leaves it out too.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import venv

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TUNNEL = ROOT / "scenarios" / "tunnel" / "scenario.yaml"


def _prerequisites():
    if os.environ.get("TETHERPLAN_SKIP_PIP_TEST") == "1":
        pytest.skip("TETHERPLAN_SKIP_PIP_TEST=1")
    if "san" in os.environ.get("LD_PRELOAD", ""):
        pytest.skip("a sanitizer runtime is preloaded (scripts/test_sanitized.sh): the pip "
                    "build is scripts/test.sh's")
    try:
        import scikit_build_core  # noqa: F401
    except ImportError:
        pytest.skip(f"scikit-build-core is not installed in {sys.prefix}: pip install cannot "
                    "build offline (install python/requirements.txt)")
    if shutil.which("cmake") is None:
        pytest.skip("cmake is not on PATH")


def _cmake_defines() -> list:
    """-C options that make the pip build compile exactly as build/ does (ccache hits)."""
    defines = []
    if shutil.which("ccache"):
        defines += ["CMAKE_C_COMPILER_LAUNCHER=ccache", "CMAKE_CXX_COMPILER_LAUNCHER=ccache"]
    cache = ROOT / "build" / "CMakeCache.txt"
    if cache.exists():
        werror = re.search(r"^TETHERPLAN_WERROR:BOOL=(\w+)$", cache.read_text(), re.M)
        if werror:
            defines.append(f"TETHERPLAN_WERROR={werror.group(1)}")
    return [f"--config-settings=cmake.define.{define}" for define in defines]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> pathlib.Path:
    """A fresh venv with tetherplan pip-installed from the repository; returns its bin/."""
    _prerequisites()
    env_dir = tmp_path_factory.mktemp("venv")
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    site = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    ours = [p for p in sys.path if p.endswith("site-packages") and os.path.isdir(p)]
    pathlib.Path(site, "_tetherplan_dev_env.pth").write_text("\n".join(ours) + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("TETHERPLAN_LIB", "PYTHONPATH")}
    env.update(CMAKE_GENERATOR="Unix Makefiles", CCACHE_BASEDIR=str(ROOT),
               CMAKE_BUILD_PARALLEL_LEVEL=os.environ.get("TETHERPLAN_JOBS", "2"))
    result = subprocess.run(
        [python, "-m", "pip", "install", "--disable-pip-version-check", "--no-index",
         "--no-build-isolation", f"--config-settings=build-dir={ROOT / 'build-pip'}",
         *_cmake_defines(), str(ROOT)],
        capture_output=True, text=True, env=env, cwd=env_dir, timeout=1800)
    assert result.returncode == 0, f"pip install failed:\n{result.stdout}\n{result.stderr}"
    return env_dir / "bin"


def _run_outside(bin_dir, tmp_path, *args) -> subprocess.CompletedProcess:
    """Runs from a directory outside the repository with neither TETHERPLAN_LIB nor PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("TETHERPLAN_LIB", "PYTHONPATH")}
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=300)


@pytest.mark.pip_install
def test_pip_install_gives_a_tetherplan_command_with_its_bundled_library(installed, tmp_path):
    version = _run_outside(installed, tmp_path, "tetherplan", "--version")
    assert version.returncode == 0, version.stderr
    package_dir = installed.parent / "lib"
    assert re.fullmatch(r"tetherplan: bindings (\S+), library \1 \((.+)\)\n", version.stdout)
    library = pathlib.Path(re.search(r"\((.+)\)", version.stdout).group(1))
    assert library.name == "libtetherplan.so" and library.is_relative_to(package_dir)

    out = tmp_path / "p.json"
    plan = _run_outside(installed, tmp_path, "tetherplan", "plan", TUNNEL, "--out", out)
    assert plan.returncode == 0, plan.stderr
    assert plan.stdout.startswith("tunnel: solved") and out.exists()


@pytest.mark.pip_install
def test_the_python_example_runs_on_the_installed_package(installed, tmp_path):
    example = ROOT / "examples" / "python" / "plan_tunnel.py"
    result = _run_outside(installed, tmp_path, installed / "python", example, TUNNEL)
    assert result.returncode == 0, result.stderr
    assert "solved: " in result.stdout and "uav1 [" in result.stdout


def test_a_missing_library_of_an_installed_package_is_not_told_to_run_cmake(tmp_path,
                                                                             monkeypatch):
    from tetherplan import lowlevel

    monkeypatch.setattr(lowlevel, "_REPO_DIR", tmp_path)  # site-packages/.., not a source tree
    message = lowlevel._not_found_message([(tmp_path / "libtetherplan.so", "no such file")])
    assert "cmake -S" not in message and "reinstall" in message
    monkeypatch.setattr(lowlevel, "_REPO_DIR", ROOT)
    assert f"cmake -S {ROOT}" in lowlevel._not_found_message([])
