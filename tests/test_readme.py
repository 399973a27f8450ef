"""The README's Python example runs as written (examples must never go stale)."""
from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no python example"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {"__name__": "__readme__"})
    out = capsys.readouterr().out
    assert out.strip()


def test_readme_quick_start_is_two_commands_and_ci_runs_them():
    text = README.read_text()
    qs = text.split("## Quick start", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    cmds = [line for line in qs.strip().splitlines() if line.strip()]
    assert len(cmds) == 2
    ci = (README.parent / ".ci" / "run").read_text()
    for part in cmds[0].split(" && ")[1:] + cmds[1].split(" && "):
        assert part.replace("pip install", "pip install -q") in ci or part in ci, part
