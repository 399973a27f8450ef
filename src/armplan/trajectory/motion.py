"""Motion figures of an arm plan as the robot would run it (bench columns, issue 9).

Units: SI inside (s, rad, m); ``to_dict`` gives mm for lengths. The motion is **the executed one**,
:func:`armplan.trajectory.execute_joint_path` (QP smoothing, CNT corners proven free, the default
time-optimal jerk-limited timing with torque limits, the faster of blended and stop-at-every-waypoint,
the sampled motion checked again): the motion every export writes, not a timing of the raw joint path.

* ``duration_s`` -- trajectory duration; ``bound_s`` -- the world's obstacle-free lower bound
  (:mod:`armplan.trajectory.bounds`) and ``ratio = duration / bound``;
* ``flange_travel_m`` -- length of the flange's path along the motion sampled every 10 ms;
* ``joint_travel`` -- (6,) rad, ``sum |dq|`` per joint along the samples;
* ``peak_jerk`` -- (6,) rad/s^3 per joint, and ``jerk_ratio`` = the largest peak / jerk limit;
* ``clearance_m`` -- smallest whole-arm clearance along the executed motion (bare capsules, margin not
  subtracted): the execution's rigorous lower bound over the chain of chords between its samples;
* ``corners``, ``mode``, ``timing`` -- what the execution chose (:class:`~armplan.trajectory.Execution`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["MotionFigures", "motion_figures", "figures_of", "DT"]

DT = 0.01  #: s, sample period of the figures (the execution's)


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
    corners: str = ""
    mode: str = ""
    timing: str = ""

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
                "clearance_mm": self.clearance_m * 1e3, "timing_s": self.timing_s,
                "motion_corners": self.corners, "motion_mode": self.mode, "motion_timing": self.timing}


def figures_of(execution: Any, jerk_limit: Any, bound_s: float | None = None, timing_s: float = 0.0) -> MotionFigures:
    """:class:`MotionFigures` of an :class:`~armplan.trajectory.Execution` (its metrics, nothing recomputed).

    Parameters
    ----------
    execution : the executed motion
    jerk_limit : (6,) rad/s^3, the robot's jerk limits (for ``jerk_ratio``)
    bound_s : the world's duration lower bound (s) or None
    timing_s : s, what the execution cost (reported as is)
    """
    m = execution.metrics
    peak = np.asarray(m.peak_jerk, dtype=float)
    return MotionFigures(duration_s=float(m.duration_s), bound_s=bound_s, flange_travel_m=float(m.flange_travel_m),
                         joint_travel=np.asarray(m.joint_travel, dtype=float), peak_jerk=peak,
                         jerk_ratio=float((peak / np.asarray(jerk_limit, dtype=float)).max()),
                         clearance_m=float(m.clearance_m), timing_s=float(timing_s), corners=str(execution.corners),
                         mode=str(execution.mode), timing=str(execution.timing))


def motion_figures(problem: Any, joint_path: Any, bound_s: float | None = None) -> MotionFigures:
    """Figures of the executed motion of ``joint_path (n, 6)`` (FANUC, rad) on an arm problem.

    ``problem`` is the arm problem (a joint-space problem is replaced by its ``arm``); ``timing_s`` of the
    result is the CPU time (``time.process_time``) :func:`~armplan.trajectory.execute_joint_path` took."""
    import time

    from .execution import execute_joint_path

    arm = getattr(problem, "arm", problem)
    t0 = time.process_time()
    ex = execute_joint_path(arm, np.asarray(joint_path, dtype=float))
    return figures_of(ex, arm.robot.jerk, bound_s, time.process_time() - t0)
