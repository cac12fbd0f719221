"""docs/outputs.md cannot drift: the files, JSON keys and CSV columns it lists are exactly those
that ``tetherplan plan`` and ``tetherplan fly`` write for the tunnel.

The document's tables whose first column is ``file``, ``key`` or ``column`` are read from the
section of each file (``## path.json``, ``## sim.csv``, ...); a JSON key of a nested object is
listed as ``object.member``; ``{i}`` in a column name stands for a node index 0, 1, ...
"""

import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

import tetherplan as tp

REPO = pathlib.Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "outputs.md"
TUNNEL = REPO / "scenarios" / "tunnel" / "scenario.yaml"
CSV_FILES = ("trajectory.csv", "sim.csv", "rope.csv", "trajectory_pieces.csv")


def doc_tables() -> dict:
    """{section title: [(first column name, [first cell of each row])]} of docs/outputs.md."""
    sections, title, table = {}, None, None
    for line in DOC.read_text().splitlines():
        if line.startswith("## "):
            title, table = line[3:].strip(), None
            sections[title] = []
        elif line.startswith("|") and title is not None:
            cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
            if table is None:
                table = (cells[0], [])
                sections[title].append(table)
            elif not set(cells[0]) <= set("-: "):
                table[1].append(cells)
        else:
            table = None
    return sections


def names(section: str, first_column: str) -> list:
    """The backticked names in the first cells of the section's `first_column` tables."""
    rows = [row for header, table in doc_tables()[section] if header == first_column
            for row in table]
    assert rows, f"docs/outputs.md: no '{first_column}' table under '## {section}'"
    found = []
    for row in rows:
        match = re.fullmatch(r"`([^`]+)`", row[0])
        assert match, f"docs/outputs.md, '## {section}': {row[0]!r} is not a `name`"
        found.append(match.group(1))
    return found


def flat_keys(value, prefix="") -> list:
    """Every key of a JSON object, members of nested objects as object.member."""
    keys = []
    for key, member in value.items():
        keys.append(prefix + key)
        if isinstance(member, dict):
            keys.extend(flat_keys(member, prefix + key + "."))
    return keys


def run(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(REPO / "python"))
    done = subprocess.run([sys.executable, "-m", "tetherplan.cli", *map(str, args)], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The tunnel planned (plan --out) and flown (fly --out), in a fresh directory."""
    root = tmp_path_factory.mktemp("outputs")
    run("plan", TUNNEL, "--out", root / "plan" / "path.json", cwd=root)
    run("fly", TUNNEL, "--out", root / "fly", cwd=root)
    return root


def test_the_files_fly_and_plan_write_are_those_listed(written):
    rows = [row for header, table in doc_tables()["Files"] if header == "file" for row in table]
    fly_files = {row[0].strip("`") for row in rows if row[1].startswith("`fly")}
    assert sorted(p.name for p in (written / "fly").iterdir()) == sorted(fly_files)
    plan_rows = [row for row in rows if row[1].startswith("`plan")]
    assert [row[0] for row in plan_rows] == ["`FILE`"] and "--out FILE" in plan_rows[0][1]
    assert sorted(p.name for p in (written / "plan").iterdir()) == ["path.json"]


def test_every_path_json_key_is_documented_and_no_other(written, tmp_path):
    documented = names("path.json", "key")
    assert len(set(documented)) == len(documented), "a key is listed twice"
    planned = json.loads((written / "plan" / "path.json").read_text())
    flown = json.loads((written / "fly" / "path.json").read_text())
    assert flat_keys(flown) == flat_keys(planned)
    # The keys only an invalid endpoint has, and those of a path from given waypoints.
    scene = tp.Scene.load(TUNNEL)
    start = scene.start.copy()
    start[0] = 100.0  # out of bounds
    scene.plan(start=start).save(tmp_path / "invalid.json")
    invalid = json.loads((tmp_path / "invalid.json").read_text())
    assert invalid["status"] == "invalid_start"
    tp.Path.from_formation(scene, planned["formation"]).save(tmp_path / "given.json")
    given = json.loads((tmp_path / "given.json").read_text())
    assert flat_keys(given) == flat_keys(planned)
    written_keys = set(flat_keys(planned)) | set(flat_keys(invalid))
    assert sorted(documented) == sorted(written_keys)
    # In the documented order (the conditional keys sit where the invalid file has them).
    assert documented == flat_keys(invalid)
    assert invalid["provenance"]["origin"] == "planned"
    assert given["provenance"]["origin"] == "given_waypoints"
    assert given["provenance"]["planner"] is None and given["provenance"]["seed"] is None


def test_path_json_states_the_documented_units(written):
    units = json.loads((written / "plan" / "path.json").read_text())["units"]
    text = DOC.read_text()
    assert (units["length"], units["angle"], units["time"]) == ("m", "rad", "s")
    assert units["formation_columns"] == ["x", "y", "z", "yaw", "d", "theta"]
    assert units["uav_columns"] == ["x", "y", "z"]
    for key in ("formation_columns", "uav_columns"):
        assert json.dumps(units[key]) in text, f"units.{key}: the document shows another value"


@pytest.mark.parametrize("csv", CSV_FILES)
def test_every_csv_column_is_documented_in_order(written, csv):
    header = (written / "fly" / csv).read_text().split("\n", 1)[0].split(",")
    documented = names(csv, "column")
    if any("{i}" in name for name in documented):
        fixed = [name for name in documented if "{i}" not in name]
        per_node = [name for name in documented if "{i}" in name]
        nodes, rest = divmod(len(header) - len(fixed), len(per_node))
        assert rest == 0 and nodes >= 2, header
        documented = fixed + [name.replace("{i}", str(i)) for i in range(nodes)
                              for name in per_node]
    assert header == documented


def test_the_readme_links_the_document():
    assert "docs/outputs.md" in (REPO / "README.md").read_text()
