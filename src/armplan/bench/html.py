"""The HTML report of a campaign store: runs read here, statistics from :mod:`.stats`, the page
drawn by :mod:`armplan.report.campaign` (report sits below bench in the layers)."""
from __future__ import annotations

import math
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

#: where an arm run's trajectory duration (s) may be stored: a column or a key of ``extras``
DURATION_KEYS = ("duration_s", "trajectory_duration_s", "trajectory_s")


def run_duration(row: dict[str, Any]) -> float | None:
    """The trajectory duration of a stored run (s), or None when the store has none."""
    for src in (row, row.get("extras") or {}):
        for k in DURATION_KEYS:
            v = src.get(k) if isinstance(src, dict) else None
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                return float(v)
    return None


def load_runs(store: str | Path) -> list[dict[str, Any]]:
    """Every run of a campaign store, opened read-only, JSON columns decoded."""
    from .store import decode_row

    p = Path(store)
    if not p.is_file():
        raise InputError(f"{store}: file not found")
    try:
        con = sqlite3.connect(f"file:{p.resolve()}?mode=ro", uri=True)
        con.row_factory = sqlite3.Row
        try:
            names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            if "runs" not in names:
                raise InputError(f"{store}: a SQLite file without a 'runs' table (not an armplan bench store)")
            rows = [decode_row(dict(r)) for r in con.execute("SELECT * FROM runs ORDER BY world, label, seed")]
        finally:
            con.close()
    except sqlite3.DatabaseError as e:
        raise InputError(f"{store}: cannot read the campaign store ({e})") from None
    if not rows:
        raise InputError(f"{store}: the campaign store has no runs")
    return rows


def write_html_report(store: str | Path, out: str | Path) -> Path:
    """Write the offline HTML report of the campaign store ``store`` to ``out``; returns ``out``."""
    from ..report import write_html
    from ..report.campaign import campaign_report
    from .stats import pairwise_tests, summarize

    rows = load_runs(store)
    order: list[str] = []
    for r in sorted(rows, key=lambda r: (r.get("finished_at") or 0.0)):
        if r["label"] not in order:
            order.append(r["label"])
    for r in rows:
        r["duration_s"] = run_duration(r)
    summary = summarize(rows, order)
    for s in summary:
        d = [r["duration_s"] for r in rows if r["world"] == s["world"] and r["label"] == s["planner"]
             and r["success"] and r["duration_s"] is not None]
        s["duration_median_s"] = float(np.median(d)) if d else None
    tests = pairwise_tests(rows, "length", order) + pairwise_tests(rows, "time_s", order)
    timed = [r for r in rows if r["duration_s"] is not None]
    if timed:
        tests += pairwise_tests(timed, "duration_s", order)
    return write_html(out, campaign_report(rows, summary, tests, order, Path(store).name))
