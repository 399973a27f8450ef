"""Interactive HTML reports: one self-contained, offline file per plan or campaign.

``write_plan_report(data, out)`` writes the report of the JSON of ``armplan plan --json`` (point or
arm world); campaign stores (``runs.sqlite``) are read by :mod:`armplan.bench.html`, which draws
with :mod:`.campaign`. One HTML file with plotly's JavaScript inlined, so it opens without any
network request. See docs/report.md.

Layer: above :mod:`armplan.export` and the trajectory code, below :mod:`armplan.bench` and the CLI.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputError
from .adapter import PlanView, plan_view

__all__ = ["PlanView", "input_kind", "plan_view", "read_plan_json", "write_html", "write_plan_report"]

_SQLITE_MAGIC = b"SQLite format 3\x00"


def input_kind(path: str | Path) -> str:
    """``"campaign"`` for a SQLite store, ``"plan"`` for anything else (parsed as plan JSON)."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{path}: file not found")
    with p.open("rb") as f:
        head = f.read(16)
    return "campaign" if head == _SQLITE_MAGIC else "plan"


def write_plan_report(data: dict[str, Any], out: str | Path, world: Any = None) -> Path:
    """HTML report of one plan (the dict of ``armplan plan --json``); ``world`` overrides the
    world named in ``data`` (a :class:`~armplan.world.World`, a file or a bundled name)."""
    view = plan_view(data, world)
    if view.world.is_arm:
        from .arm import arm_report

        html = arm_report(view)
    else:
        from .point import point_report

        html = point_report(view)
    return write_html(out, html)


def read_plan_json(path: str | Path) -> dict[str, Any]:
    """The dict of a plan JSON file (strict JSON; errors name the file)."""
    from .._validate import loads_json

    if not Path(path).is_file():
        raise InputError(f"{path}: file not found")
    return loads_json(InputError, Path(path).read_text(encoding="utf-8"), str(path))


def write_html(out: str | Path, html: str) -> Path:
    """Write a page; an unwritable ``out`` is an InputError naming it."""
    p = Path(out)
    try:
        p.write_text(html, encoding="utf-8")
    except OSError as e:
        raise InputError(f"-o {out}: cannot write ({e.strerror})") from None
    return p
