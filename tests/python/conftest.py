"""Shared pytest set-up: import tetherplan from <repo>/python.

The library must load: if it cannot be found every test FAILS (with the loader's message,
which lists the places tried and how to build) instead of being skipped.
"""

import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

try:
    import tetherplan  # noqa: F401
    from tetherplan import lowlevel as _lowlevel

    _IMPORT_ERROR = None
except ImportError as error:  # reported by every test below
    _lowlevel = None
    _IMPORT_ERROR = error


def pytest_configure(config):
    config.addinivalue_line("markers", "pip_install: pip installs the repository into a fresh "
                            "venv (test_pip_install.py; deselect with -m 'not pip_install')")


def pytest_report_header(config):
    if _IMPORT_ERROR is not None:
        return f"tetherplan: NOT LOADED ({_IMPORT_ERROR})"
    return f"tetherplan: {tetherplan.version()} from {_lowlevel.LIBRARY_PATH}"


@pytest.fixture(autouse=True)
def _require_tetherplan():
    if _IMPORT_ERROR is not None:
        pytest.fail(f"tetherplan could not be imported:\n{_IMPORT_ERROR}", pytrace=False)
