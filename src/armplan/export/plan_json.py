"""The JSON of ``armplan plan --json``: one dict built from the typed objects, keys in ``docs/plan-json.md``.

Lengths in the world file's units (mm for arm worlds), joint values in rad (FANUC convention), times in
s. The arm keys come from the :class:`~armplan.result.PlanResult` and, under ``trajectory``, from
:meth:`Execution.to_dict <armplan.trajectory.Execution.to_dict>`; ``armplan export`` reads that key back
with :meth:`Execution.from_dict <armplan.trajectory.Execution.from_dict>`.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..trajectory.execution import Execution


def plan_dict(world: Any, planner_name: str, result: Any) -> dict[str, Any]:
    """The keys every plan has (point and arm worlds)."""
    s = world.scale
    return {
        "world": world.name, "planner": planner_name, "seed": result.seed, "success": result.success,
        "status": result.status.value, "message": result.message,
        "path": None if result.path is None else (result.path / s).tolist(),
        "length": result.length / s if result.success else None,
        "nodes": result.nodes, "raw_nodes": result.raw_nodes, "time_s": result.time_s,
        "evaluations": result.evaluations, "iterations": result.iterations,
    }


def arm_keys(problem: Any, result: Any, execution: Execution | None) -> dict[str, Any]:
    """The arm keys: ``robot``, ``joint_names``, ``margin_mm``, ``joint_path``, ``clearance_mm``,
    ``flange_clearance_mm``, ``trajectory`` (the execution, when there is one) and, where the world
    has one, ``reference_path`` figures."""
    w = problem.world
    out: dict[str, Any] = {"robot": problem.robot.name, "joint_names": list(problem.robot.joint_names),
                           "margin_mm": problem.margin * 1e3, "joint_path": None, "clearance_mm": None}
    if "self_collision_added" in problem.robot.sources:  # link pairs the loader left unchecked, and why
        out["self_collision_added"] = problem.robot.sources["self_collision_added"]
    if result.success and result.joint_path is not None:
        ex = result.extras
        out["joint_path"] = np.asarray(result.joint_path).tolist()
        c = ex.get("clearance_m")
        out["clearance_mm"] = None if c is None else c * 1e3
        for k in ("dynamic_penalty", "hard_actuator_violation", "orientation"):
            if k in ex:
                out[k] = ex[k]
        out["flange_clearance_mm"] = _polyline_clearance(w, result.path) * 1e3
    if execution is not None:
        out["trajectory"] = execution.to_dict()
    if w.reference_path is not None and hasattr(problem, "evaluate_reference"):
        ref = problem.evaluate_reference()
        rp = {(k[:-2] + "_mm" if k.endswith("_m") else k): (v * 1e3 if k.endswith("_m") and v is not None else v)
              for k, v in ref.items()}
        rp["source"] = w.reference_source
        # the flange polyline alone (a point robot), the way the paper checked its waypoints
        rp["flange_clearance_mm"] = _polyline_clearance(w, w.reference_path) * 1e3
        out["reference_path"] = rp
    return out


def execution_from_plan(data: Any, label: str = "plan") -> Execution:
    """The :class:`Execution` of a parsed ``armplan plan --json`` object (its ``trajectory`` key)."""
    if not isinstance(data, dict):
        raise InputError(f"{label}: must be a JSON object (the output of 'armplan plan --json')")
    if data.get("trajectory") is None:
        why = ("the plan failed" if data.get("success") is False else
               "it is not an arm plan, or was made with --no-trajectory")
        raise InputError(f"{label}.trajectory: missing ({why}); plan an arm world without --no-trajectory")
    return Execution.from_dict(data["trajectory"], f"{label}.trajectory")


def _polyline_clearance(world: Any, path: np.ndarray) -> float:
    from ..geometry import segment_clearance

    p = np.asarray(path, dtype=float)
    return float(segment_clearance(p[:-1], p[1:], world.obstacles).min())
