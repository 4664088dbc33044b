"""The Python example of README.md runs as written and prints the first 10 modes."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def python_blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.DOTALL | re.MULTILINE)


def test_readme_has_one_python_example():
    assert len(python_blocks(README.read_text(encoding="utf-8"))) == 1


def test_readme_example_runs_and_prints_10_lines(capsys):
    (code,) = python_blocks(README.read_text(encoding="utf-8"))
    exec(compile(code, str(README), "exec"), {"__name__": "readme_example"})
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 10
    assert [int(line.split()[0]) for line in lines] == list(range(1, 11))
    assert all(" Hz  D = " in line for line in lines)
    assert float(lines[0].split()[1]) == 0.0
