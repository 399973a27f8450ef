"""The README's Python example runs as written (examples must never go stale)."""
from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(capsys, tmp_path, monkeypatch):
    """The example runs as written and ends in a FANUC program whose content is the planned motion."""
    import numpy as np

    from armplan.export import parse_ls

    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no python example"
    monkeypatch.chdir(tmp_path)
    env = {"__name__": "__readme__"}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), env)
    out = capsys.readouterr().out
    assert out.strip()
    motion, plan = env["motion"], env["plan"]
    text = (tmp_path / "WCELL.LS").read_text()
    assert text.startswith("/PROG  WCELL\n/ATTR\n") and text.endswith("/END\n")
    prog = parse_ls(text)
    n = len(motion.waypoints)
    mn = text.split("/MN\n", 1)[1].split("/POS", 1)[0].splitlines()
    assert len(mn) == len(prog.remarks) + 2 + n and f"LINE_COUNT\t= {len(mn)};" in text
    # first and last point: the plan's start and goal configurations (degrees, 3 decimals in the file)
    for i, q in ((0, plan.joint_path[0]), (n - 1, plan.joint_path[-1])):
        np.testing.assert_allclose(prog.points[i], q, atol=np.radians(5e-4))
        block = text.split(f"P[{i + 1}]{{", 1)[1].split("};", 1)[0]
        assert f"J1= {np.degrees(q[0]) + 0.0:10.3f} deg" in block.replace("-0.000", " 0.000")
    assert prog.terms[0] == prog.terms[-1] == "FINE"
    assert prog.terms == ["FINE" if c == 0 else f"CNT{c}" for c in motion.cnt]
    assert "armplan arm-workcell" in prog.remarks and "seed 0 ccavoa" in prog.remarks


def test_readme_quick_start_is_two_commands_and_ci_runs_them():
    text = README.read_text()
    qs = text.split("## Quick start", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    cmds = [line for line in qs.strip().splitlines() if line.strip()]
    assert len(cmds) == 2
    ci = (README.parent / ".ci" / "run").read_text()
    for part in cmds[0].split(" && ")[1:] + cmds[1].split(" && "):
        assert part.replace("pip install", "pip install -q") in ci or part in ci, part
