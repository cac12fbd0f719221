#!/usr/bin/env python3
"""Fails when a core/ file includes a layer above its own, or core/ includes capi/.

The layers, lowest first, are the folders of core/ (docs/architecture.md draws them). A file may
include its own layer and the layers below it; capi/ sits above all of core/.
Usage: scripts/check_layers.py [REPO]   (exit 1 and one line per offending include)
"""

import pathlib
import re
import sys

LAYERS = ["util", "geometry", "world", "planning", "execution"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def layer_of(path: str):
    parts = pathlib.PurePosixPath(path).parts
    if len(parts) >= 3 and parts[0] == "core":
        return parts[1]
    return None


def violations(repo: pathlib.Path):
    found = []
    for source in sorted((repo / "core").rglob("*")):
        if source.suffix not in (".h", ".cpp"):
            continue
        relative = source.relative_to(repo).as_posix()
        own = layer_of(relative)
        if own not in LAYERS:
            found.append(f"{relative}: not inside a layer folder ({', '.join(LAYERS)})")
            continue
        for target in INCLUDE.findall(source.read_text(encoding="utf-8")):
            if target.startswith("capi/"):
                found.append(f"{relative}: includes {target}: the core never includes the C ABI")
            other = layer_of(target)
            if other is None:
                continue
            if other not in LAYERS:
                found.append(f"{relative}: includes {target} from an unknown layer")
            elif LAYERS.index(other) > LAYERS.index(own):
                found.append(f"{relative}: includes {target}: layer '{other}' is above '{own}'")
    return found


def main(argv) -> int:
    repo = pathlib.Path(argv[1] if len(argv) > 1 else pathlib.Path(__file__).parents[1])
    found = violations(repo.resolve())
    for line in found:
        print(line)
    if not found:
        print("layers: every include in core/ points at its own layer or below")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
