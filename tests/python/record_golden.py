"""Re-record tests/data/golden_paths.json after a change meant to change paths or flights.

    TETHERPLAN_LIB=build/libtetherplan.so .venv/bin/python tests/python/record_golden.py \
        paths|flights|all --why "what changed them"

Records the keys already in the file, with the replay test's own recipe (golden_recipe.py),
and appends the reason to its "about" text; the commit should say it too.
"""

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import golden_recipe  # noqa: E402

RECORDERS = {"paths": golden_recipe.path_record, "flights": golden_recipe.flight_record}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("section", choices=[*RECORDERS, "all"])
    parser.add_argument("--why", required=True, help="the change that re-records them")
    args = parser.parse_args(argv)
    golden = json.loads(golden_recipe.GOLDEN_FILE.read_text())
    sections = list(RECORDERS) if args.section == "all" else [args.section]
    for section in sections:
        keys = sorted(golden[section])
        for i, key in enumerate(keys, 1):
            print(f"[{section} {i}/{len(keys)}] {key}", file=sys.stderr)
            golden[section][key] = RECORDERS[section](key)
    golden["about"] = f"{golden['about']} Re-recorded ({', '.join(sections)}): {args.why}."
    tmp = golden_recipe.GOLDEN_FILE.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(golden, indent=1) + "\n")
    tmp.replace(golden_recipe.GOLDEN_FILE)


if __name__ == "__main__":
    main()
