"""Interactive HTML reports: one self-contained, offline file per plan or campaign.

``write_report(input, out)`` reads the JSON of ``armplan plan --json`` (point or arm world) or a
campaign store (``runs.sqlite`` of ``armplan bench``) and writes one HTML file with plotly's
JavaScript inlined, so it opens without any network request. See docs/report.md.

Layer: above :mod:`armplan.export` and the trajectory code, below :mod:`armplan.cli`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputError
from .adapter import PlanView, plan_view

__all__ = ["PlanView", "plan_view", "write_plan_report", "write_campaign_report", "write_report", "input_kind"]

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
    return _write(out, html)


def write_campaign_report(store: str | Path, out: str | Path) -> Path:
    """HTML report of a campaign store (``runs.sqlite``)."""
    from .campaign import campaign_report

    return _write(out, campaign_report(store))


def write_report(path: str | Path, out: str | Path, world: Any = None) -> tuple[str, Path]:
    """Detect the input's kind, write the report; returns ``(kind, out)``."""
    kind = input_kind(path)
    if kind == "campaign":
        return kind, write_campaign_report(path, out)
    from .._validate import loads_json  # strict JSON (no NaN), one-line errors

    data = loads_json(InputError, Path(path).read_text(encoding="utf-8"), str(path))
    return kind, write_plan_report(data, out, world)


def _write(out: str | Path, html: str) -> Path:
    p = Path(out)
    try:
        p.write_text(html, encoding="utf-8")
    except OSError as e:
        raise InputError(f"-o {out}: cannot write ({e.strerror})") from None
    return p
