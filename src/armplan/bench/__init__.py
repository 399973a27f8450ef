"""Benchmark campaigns: run planners over worlds and seeds, store runs in SQLite, summarise.

>>> from armplan.bench import run_campaign
>>> camp = run_campaign(["2d-sparse"], ["rrt", "ccavoa"], runs=10, jobs=2)   # doctest: +SKIP
>>> camp.summary()[0]["success_rate"]                                       # doctest: +SKIP
"""
from __future__ import annotations

from .campaign import Campaign, PlannerSpec, Task, run_campaign, run_task
from .cli import add_bench_parser, run_bench
from .report import FORMATS, render
from .stats import pairwise_tests, summarize, wilson_interval
from .store import Store

__all__ = ["Campaign", "FORMATS", "PlannerSpec", "Store", "Task", "add_bench_parser", "pairwise_tests",
           "render", "run_bench", "run_campaign", "run_task", "summarize", "wilson_interval"]
