"""The README's Python examples, run as written (the Rust test `docs.rs` runs its shell ones)."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[3] / "README.md"


def python_blocks():
    return re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)


def test_every_python_example_of_the_readme_runs(tmp_path, monkeypatch):
    blocks = python_blocks()
    assert blocks, "the README has Python examples"
    monkeypatch.chdir(tmp_path)
    for i, code in enumerate(blocks):
        exec(compile(code, f"README.md python block {i + 1}", "exec"), {})
