"""In-process CLI runs and the one-line error rule, shared by the robustness tests."""
from __future__ import annotations

from armplan.cli import main


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """Run ``armplan ARGV`` in this process: (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_error_line(err: str) -> str:
    """The single ``armplan: error:`` line of ``err``; fails on anything else (several lines, a traceback)."""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("armplan: error: ") and "Traceback" not in err, err
    return lines[0]


def without_compile_notice(err: str) -> str:
    """``err`` without the one compile notice (:data:`armplan._jit.NOTICE`), which a first run in a process
    with a cold numba cache prints: tests that want silence must not depend on the cache's state."""
    from armplan import _jit

    return "".join(line for line in err.splitlines(True) if line.rstrip("\n") != _jit.NOTICE)
