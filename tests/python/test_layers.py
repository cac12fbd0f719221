"""The core's layers (docs/architecture.md): no file includes a layer above its own."""

import importlib.util
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("check_layers", REPO / "scripts" / "check_layers.py")
check_layers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(check_layers)


def test_the_repository_respects_its_layers():
    assert check_layers.violations(REPO) == []


def test_an_upward_include_is_reported(tmp_path):
    (tmp_path / "core" / "geometry").mkdir(parents=True)
    (tmp_path / "core" / "world").mkdir()
    (tmp_path / "core" / "geometry" / "body.h").write_text('#include "core/world/scene.h"\n')
    (tmp_path / "core" / "world" / "scene.h").write_text(
        '#include "core/geometry/body.h"\n#include "capi/tetherplan.h"\n')
    (tmp_path / "core" / "stray.h").write_text("")
    found = check_layers.violations(tmp_path)
    assert any("core/geometry/body.h" in f and "'world' is above 'geometry'" in f for f in found)
    assert any("core/world/scene.h" in f and "never includes the C ABI" in f for f in found)
    assert any("core/stray.h" in f and "not inside a layer folder" in f for f in found)
    # The downward include of scene.h is fine.
    assert not any("scene.h: includes core/geometry/body.h" in f for f in found)
