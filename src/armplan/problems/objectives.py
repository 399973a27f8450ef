"""What an arm plan optimises: the ``objective`` key of the arm and joint problems.

* ``length`` -- the paper's: the Cartesian length of the flange waypoint polyline (m); for a
  :class:`~armplan.problems.joint.JointProblem` the Euclidean joint-space length (rad).
* ``time`` -- the cycle time of the motion the robot runs: the duration of the joint path driven
  stop-to-stop (every joint line a rest-to-rest motion, which keeps the robot on exactly the joint
  lines that were checked) with each joint's velocity and acceleration limit, the segment taking as long
  as its slowest joint (a FANUC ``J`` move with ``FINE``). Per joint the time-optimal rest-to-rest
  profile over a distance ``d`` is the trapezoid ``d / v + v / a`` (``d >= v^2 / a``), else the triangle
  ``2 sqrt(d / a)``. It is exact for that timing law and a lower bound of any timing that also limits jerk;
  it is cheap (closed form per segment, :func:`armplan.trajectory.bounds.rest_to_rest_time`), so it is the
  surrogate inside the fitness. The exact,
  jerk-limited duration of the final trajectory is computed once at the end (``finalize``).
* ``joint`` -- weighted joint travel ``sum_k sum_j |dq_kj| / v_j`` (s): each joint's travel in seconds
  at its own top speed, summed over joints (the wear and energy proxy of a programmer's "short in joint
  space").

Limits are the model's (:func:`armplan.trajectory.limits.model_limits`; accelerations are FANUC's
nominal estimates, see docs/trajectory.md). Units: rad, s.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..params import Param
from ..trajectory.bounds import rest_to_rest_time
from ..trajectory.limits import model_limits

OBJECTIVES = ("length", "time", "joint")

#: the arm problems' keys declared here (types, ranges, docs for listings and ``--set`` routing)
OBJECTIVE = Param("objective", "length", "str", "what the fitness's length term measures: length (the paper's "
                  "flange polyline, m), time (stop-to-stop cycle time, s), joint (weighted joint travel, s)",
                  choices=OBJECTIVES)
SHORTCUT = Param("shortcut", False, "bool", "after the planner, shortcut the joint path in joint space "
                 "(every candidate motion proven free by the rigorous whole-arm check)")
SHORTCUT_ITERATIONS = Param("shortcut_iterations", 120, "int", "candidate shortcuts tried by the shortcut pass",
                            range=(0, 100_000))
PARAMS = (OBJECTIVE, SHORTCUT, SHORTCUT_ITERATIONS)


def check_objective(objective: Any) -> str:
    """The objective name, or an :class:`InputError` naming the field."""
    return str(OBJECTIVE.validate(objective))


class JointTiming:
    """The joint-path measures of the objectives for one robot model (limits read once)."""

    def __init__(self, model: Any) -> None:
        lim = model_limits(model)
        self.vel = np.asarray(lim.vel, dtype=float)
        self.acc = np.asarray(lim.acc, dtype=float)

    def segment_times(self, q: np.ndarray) -> np.ndarray:
        """``(..., M, 6)`` joint paths (FANUC) -> ``(..., M-1)`` stop-to-stop segment durations (s)."""
        q = np.asarray(q, dtype=float)
        # the joint line itself, not another turn of a joint: the motion that was checked
        return rest_to_rest_time(q[..., :-1, :], q[..., 1:, :], self.vel, self.acc)

    def duration(self, q: np.ndarray) -> np.ndarray:
        """Stop-to-stop duration (s) of joint paths ``(..., M, 6)``."""
        return self.segment_times(q).sum(axis=-1)

    def travel(self, q: np.ndarray) -> np.ndarray:
        """Weighted joint travel ``sum |dq_j| / v_j`` (s) of joint paths ``(..., M, 6)``."""
        dq = np.abs(np.diff(np.asarray(q, dtype=float), axis=-2))
        return (dq / self.vel).sum(axis=(-1, -2))

    def measure(self, objective: str, q: np.ndarray) -> np.ndarray:
        """The ``time`` or ``joint`` measure of joint paths ``(..., M, 6)``."""
        if objective == "time":
            return self.duration(q)
        if objective == "joint":
            return self.travel(q)
        raise InputError(f"objective: '{objective}' is not a joint-path measure")
