"""Motion figures of an arm plan as the robot would run it (bench columns, issue 9).

Units: SI inside (s, rad, m); ``to_dict`` gives mm for lengths. The motion is the time-optimal,
jerk-limited timing (:mod:`armplan.trajectory.topp`) of the planner's joint path, its corner blends
checked with the problem's continuous whole-arm check (:func:`~armplan.trajectory.path.chord_check`).

* ``duration_s`` -- trajectory duration; ``bound_s`` -- the world's obstacle-free lower bound
  (:mod:`armplan.trajectory.bounds`) and ``ratio = duration / bound``;
* ``flange_travel_m`` -- length of the flange's path along the motion sampled every 10 ms;
* ``joint_travel`` -- (6,) rad, ``sum |dq|`` per joint along the samples;
* ``peak_jerk`` -- (6,) rad/s^3 per joint, and ``jerk_ratio`` = the largest peak / jerk limit;
* ``clearance_m`` -- smallest whole-arm clearance (bare capsules, margin not subtracted) over the
  samples (``ArmCollision.clearance``), i.e. sampled every 10 ms along the executed motion.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["MotionFigures", "motion_figures", "DT"]

DT = 0.01  #: s, sample period of the figures


@dataclass(frozen=True)
class MotionFigures:
    """See the module docstring."""

    duration_s: float
    bound_s: float | None
    flange_travel_m: float
    joint_travel: np.ndarray = field(repr=False)
    peak_jerk: np.ndarray = field(repr=False)
    jerk_ratio: float = 0.0
    clearance_m: float = float("nan")
    timing_s: float = 0.0

    @property
    def ratio(self) -> float | None:
        """``duration / bound`` (None without a bound)."""
        return None if not self.bound_s else self.duration_s / self.bound_s

    def to_dict(self) -> dict[str, Any]:
        """Flat JSON-ready scalars (bench ``extras``): lengths in mm, joint figures as their maximum."""
        return {"duration_s": self.duration_s, "bound_s": self.bound_s, "duration_ratio": self.ratio,
                "flange_travel_mm": self.flange_travel_m * 1e3,
                "joint_travel_max_rad": float(self.joint_travel.max()),
                "joint_travel_rad": [float(x) for x in self.joint_travel],
                "peak_jerk_rad_s3": [float(x) for x in self.peak_jerk], "peak_jerk_ratio": self.jerk_ratio,
                "clearance_mm": self.clearance_m * 1e3, "timing_s": self.timing_s}


def motion_figures(problem: Any, joint_path: Any, bound_s: float | None = None) -> MotionFigures:
    """Figures of the time-optimal motion along ``joint_path (n, 6)`` (FANUC, rad) on an arm problem."""
    import time

    from .path import chord_check
    from .topp import time_optimal_trajectory

    q = np.asarray(joint_path, dtype=float)
    t0 = time.perf_counter()
    tr = time_optimal_trajectory(q, model=problem.robot, check=chord_check(problem))
    el = time.perf_counter() - t0
    s = tr.sample_uniform(DT)
    fl = problem.flange_positions(s.q)
    peak = np.abs(s.jerk).max(axis=0)
    coll = getattr(problem, "collision", None)
    clr = float(coll.clearance(s.q).min()) if coll is not None else float("nan")
    return MotionFigures(duration_s=tr.duration, bound_s=bound_s,
                         flange_travel_m=float(np.linalg.norm(np.diff(fl, axis=0), axis=1).sum()),
                         joint_travel=np.abs(np.diff(s.q, axis=0)).sum(axis=0), peak_jerk=peak,
                         jerk_ratio=float((peak / problem.robot.jerk).max()), clearance_m=clr, timing_s=el)
