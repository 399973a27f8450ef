"""Compatibility shim: the problems live in :mod:`armplan.problems` (``base``, ``point``, ``arm``, ``joint``).

Kept because user code and the docs' examples import ``armplan.problem``; new code imports
``armplan.problems``.
"""
from __future__ import annotations

from .problems import (PENALTIES, ArmProblem, JointProblem, PathCosts, PointProblem, Problem, Validation,
                       make_problem)

__all__ = ["PENALTIES", "ArmProblem", "JointProblem", "PathCosts", "PointProblem", "Problem", "Validation",
           "make_problem"]
