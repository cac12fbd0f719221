"""The README's examples are run as written."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def code_blocks(language):
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```" + language + r"\n(.*?)```", text, flags=re.S)


def test_python_examples_run(capsys, monkeypatch):
    # The second example continues the first (it uses `tp`), from the repository root.
    monkeypatch.chdir(ROOT)
    first, second = code_blocks("python")
    namespace = {}
    exec(compile(first, "README.md", "exec"), namespace)
    assert "sag" in capsys.readouterr().out
    exec(compile(second, "README.md", "exec"), namespace)
    status, rms = capsys.readouterr().out.split()
    assert status == "solved" and 0 < float(rms) < 0.03


def test_c_example_is_the_tested_file():
    (block,) = code_blocks("c")
    source = (ROOT / "tests/capi/test_readme_example.c").read_text()
    body = source.split("*/\n", 1)[1]
    assert body.strip() == block.strip()
