"""Joint-space trajectories: quintic time parameterisation (the paper's), time-optimal jerk-limited timing
with torque limits (``topp``), QP smoothing, actuator limits, the batched dual-loop dynamic evaluation
(paper secs. 4.4, 4.5.2-4.5.3), and :func:`execute`, the one step from a plan to the checked, timed
motion every export writes. See ``docs/trajectory.md``."""
from __future__ import annotations

from .actuators import (ActuatorLimits, ActuatorReport, PROHIBITIVE_PENALTY, actuator_report,
                        default_actuator_limits)
from .execution import (BLENDS, DEFAULT_TIMING, TIMINGS, Execution, MotionMetrics, Timed, execute,
                      execute_joint_path, quintic_timing)
from .dual_loop import DualLoopResult, dynamic_penalty_batch, evaluate_dynamics_batch
from .limits import JointLimits, default_limits, model_limits
from .quintic import JointTrajectory, TrajectorySamples, fit_quintic, quintic_trajectory
from .path import BlendedPath, blend_path
from .smoothing import SmoothingResult, SmoothingStatus, smooth_waypoints
from .topp import TimeOptimalTrajectory, time_optimal_timing, time_optimal_trajectory

__all__ = [
    "Execution", "MotionMetrics", "Timed", "TIMINGS", "DEFAULT_TIMING", "BLENDS", "execute", "execute_joint_path",
    "quintic_timing",
    "JointTrajectory", "TrajectorySamples", "quintic_trajectory", "fit_quintic",
    "SmoothingResult", "SmoothingStatus", "smooth_waypoints",
    "ActuatorLimits", "ActuatorReport", "actuator_report", "default_actuator_limits", "PROHIBITIVE_PENALTY",
    "DualLoopResult", "dynamic_penalty_batch", "evaluate_dynamics_batch",
    "JointLimits", "default_limits", "model_limits",
    "TimeOptimalTrajectory", "time_optimal_trajectory", "time_optimal_timing", "BlendedPath", "blend_path",
]
