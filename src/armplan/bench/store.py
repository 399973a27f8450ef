"""SQLite storage of benchmark runs: one tidy row per run, written as each run finishes.

The unique key is (world, planner, params_hash, seed, budget_s) with ``budget_s = 0`` meaning "no
wall-time budget" (SQLite treats NULLs as distinct in UNIQUE constraints, so NULL would let a
resume double runs). Every row is committed on its own, so a campaign killed at any moment loses at
most the runs still in flight, and ``INSERT OR IGNORE`` means a run can never be stored twice.
"""
from __future__ import annotations

import hashlib
import json
import math
import sqlite3
import time
from pathlib import Path
from typing import Any, Iterable

SCHEMA_VERSION = 1

_COLUMNS: list[tuple[str, str]] = [
    ("world", "TEXT NOT NULL"),
    ("planner", "TEXT NOT NULL"),      # registered planner name
    ("label", "TEXT NOT NULL"),        # name shown in tables (= planner unless given)
    ("params_hash", "TEXT NOT NULL"),
    ("seed", "INTEGER NOT NULL"),
    ("budget_s", "REAL NOT NULL"),     # 0 = no wall-time budget
    ("params", "TEXT NOT NULL"),       # JSON, the planner's full parameter set
    ("success", "INTEGER NOT NULL"),
    ("status", "TEXT NOT NULL"),
    ("message", "TEXT"),
    ("length", "REAL"),                # NULL on failure
    ("nodes", "INTEGER"),
    ("raw_nodes", "INTEGER"),
    ("iterations", "INTEGER"),
    ("evaluations", "INTEGER"),
    ("time_s", "REAL"),
    ("optimum", "REAL"),               # exact or best-known optimum of the world, NULL if none
    ("gap_pct", "REAL"),               # 100 (length / optimum - 1), NULL on failure or no optimum
    ("path", "TEXT"),                  # JSON list of points (after redundant-node removal)
    ("history", "TEXT"),               # JSON list, best fitness per iteration
    ("extras", "TEXT"),                # JSON, small scalar extras of the result
    ("host", "TEXT"),
    ("finished_at", "REAL"),
]
COLUMNS = [c for c, _ in _COLUMNS]
KEY = ("world", "planner", "params_hash", "seed", "budget_s")


def params_hash(params: dict[str, Any]) -> str:
    """A short stable hash of a parameter dict (canonical JSON)."""
    s = json.dumps(params, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(s.encode()).hexdigest()[:16]


def budget_key(budget_s: float | None) -> float:
    return 0.0 if budget_s is None else float(budget_s)


def _json_safe(x: Any) -> Any:
    # JSON has no inf/nan: store them as null so every reader can load the rows
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    return x


def dumps(x: Any) -> str:
    return json.dumps(_json_safe(x), separators=(",", ":"), default=str)


class Store:
    """A SQLite file (or ``":memory:"``) holding the ``runs`` table."""

    def __init__(self, path: str | Path = ":memory:") -> None:
        self.path = str(path)
        if self.path != ":memory:":
            Path(self.path).parent.mkdir(parents=True, exist_ok=True)
        self.con = sqlite3.connect(self.path, timeout=60.0)
        self.con.row_factory = sqlite3.Row
        cols = ",\n  ".join(f"{c} {t}" for c, t in _COLUMNS)
        with self.con:
            self.con.execute(f"CREATE TABLE IF NOT EXISTS runs (\n  {cols},\n  UNIQUE ({', '.join(KEY)}))")
            self.con.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
            self.con.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))

    def close(self) -> None:
        self.con.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def existing_keys(self) -> set[tuple]:
        """Keys of every stored run."""
        cur = self.con.execute(f"SELECT {', '.join(KEY)} FROM runs")
        return {tuple(r) for r in cur.fetchall()}

    def insert(self, row: dict[str, Any]) -> bool:
        """Store one run (committed immediately). Returns False if that key was already stored."""
        vals = [row.get(c) for c in COLUMNS]
        with self.con:
            cur = self.con.execute(
                f"INSERT OR IGNORE INTO runs ({', '.join(COLUMNS)}) VALUES ({', '.join('?' * len(COLUMNS))})", vals)
        return cur.rowcount == 1

    def rows(self, keys: Iterable[tuple] | None = None) -> list[dict[str, Any]]:
        """Stored runs as dicts (JSON columns decoded), optionally only those with the given keys."""
        cur = self.con.execute("SELECT * FROM runs ORDER BY world, label, seed")
        out = []
        want = None if keys is None else set(keys)
        for r in cur.fetchall():
            d = dict(r)
            if want is not None and tuple(d[k] for k in KEY) not in want:
                continue
            out.append(decode_row(d))
        return out

    def count(self) -> int:
        return int(self.con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])


def decode_row(d: dict[str, Any]) -> dict[str, Any]:
    """A stored row with its JSON columns decoded and flags as Python types."""
    d = dict(d)
    for c in ("params", "path", "history", "extras"):
        if isinstance(d.get(c), str):
            d[c] = json.loads(d[c])
    d["success"] = bool(d["success"])
    return d


def now() -> float:
    return time.time()
