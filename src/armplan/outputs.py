"""What an arm plan hands to a controller: the joint path, the timed trajectory, torques.

Pipeline after a valid flange path (paper sec. 4.5): the problem's IK gives the joint path
(FANUC convention, rad); QP smoothing (OSQP) polishes it inside a trust region, kept only when the
smoothed joint motion passes the exact whole-arm check; the quintic C4 spline is timed from the
joint limits; RNEA gives the torques with the payload.

Why a fallback: a C4 spline through joint waypoints leaves the straight joint-space chords that
were checked for collision. The sampled trajectory is therefore checked again, as a chain of joint
motions between samples 10 ms apart; if it touches anything the spline is refitted through a
denser joint path, and as a last resort the trajectory stops at each waypoint (rest-to-rest
quintics, which move along exactly the checked chords). ``trajectory.mode`` says which was used.
The check includes the joint limits, so a spline overshoot past a limit is refused the same way.
If the actuator report shows a torque limit broken, the trajectory is slowed down (up to 3x,
``trajectory.slowdown``); a violation that slowing cannot cure (gravity) stays in the report.
"""
from __future__ import annotations

from typing import Any

import numpy as np

DT = 0.01  #: s, trajectory sample period (the issue asks for <= 10 ms)


def _densify(q: np.ndarray, factor: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, factor + 1)[:-1]
    parts = [a + t[:, None] * (b - a) for a, b in zip(q[:-1], q[1:])]
    return np.concatenate(parts + [q[-1:]])


def _rest_to_rest(q: np.ndarray, model: Any, slowdown: float = 1.0):
    from .trajectory import quintic_trajectory

    # a quintic per chord with v = a = 0 at both ends moves every joint on the same normalised
    # profile, i.e. exactly along the straight chord; timing from the limits per chord
    segs = [quintic_trajectory(q[i:i + 2], model=model, slowdown=slowdown) for i in range(len(q) - 1)]
    times = np.concatenate([[0.0], np.cumsum([s.duration for s in segs])])
    return segs, times


def build_trajectory(problem: Any, joint_path: np.ndarray, payload_kg: float = 165.0,
                     smoothing: bool = True) -> dict[str, Any]:
    """Timed, checked joint trajectory of a valid joint path; see the module docstring.

    Returns a JSON-ready dict ``{"t", "q", "qd", "qdd", "tau", "jerk", "mode", "smoothing",
    "duration_s", "waypoints"}`` (s, rad, rad/s, rad/s^2, N m; FANUC convention).
    """
    from .trajectory import quintic_trajectory, smooth_waypoints
    from .robot.dynamics import DEFAULT_FRICTION, rnea_fanuc

    model = problem.robot
    q = np.asarray(joint_path, dtype=float)
    check = problem.validate_joint_path
    smooth_info = "off"
    if smoothing and len(q) > 2:
        sm = smooth_waypoints(q, model=model, collision_check=lambda Q: bool(check(Q)))
        smooth_info = str(getattr(sm.status, "value", sm.status))
        if sm:
            q = np.asarray(sm.path, dtype=float)
    from .trajectory.quintic import TrajectorySamples

    def uniform(duration: float) -> np.ndarray:
        # a uniform grid with step <= DT that ends exactly at the end (the actuator report integrates on it)
        return np.linspace(0.0, duration, int(np.ceil(duration / DT - 1e-9)) + 1)

    from .trajectory import actuator_report, default_actuator_limits

    limits = default_actuator_limits(model)

    def timed(slowdown: float) -> tuple[str, TrajectorySamples]:
        for factor in (1, 2, 4):
            traj = quintic_trajectory(_densify(q, factor) if factor > 1 else q, model=model, slowdown=slowdown)
            t = uniform(traj.duration)
            qq, qd, qdd = traj.sample(t)
            if check(qq):  # limits and whole-arm collision along the sampled motion
                return ("spline" if factor == 1 else f"spline-densified-x{factor}",
                        TrajectorySamples(t, qq, qd, qdd, traj.jerk(t)))
        segs, times = _rest_to_rest(q, model, slowdown)
        t = uniform(float(times[-1]))
        k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(segs) - 1)
        qq, qd, qdd, jerk = (np.empty((len(t), q.shape[1])) for _ in range(4))
        for i, seg in enumerate(segs):
            m = k == i
            if m.any():
                tl = np.minimum(t[m] - times[i], seg.duration)
                qq[m], qd[m], qdd[m] = seg.sample(tl)
                jerk[m] = seg.jerk(tl)
        if not check(qq):  # cannot happen: the chords were checked; never hand it out
            raise RuntimeError("rest-to-rest trajectory failed the whole-arm check")
        return "rest-to-rest", TrajectorySamples(t, qq, qd, qdd, jerk)

    # the timing meets the velocity and acceleration limits; torque limits are met by slowing down
    # (inertial torques fall with the square of the time scale; gravity does not)
    for slowdown in (1.0, 1.25, 1.5, 2.0, 3.0):
        mode, samples = timed(slowdown)
        tau = rnea_fanuc(model.chain, samples.q, samples.qd, samples.qdd, payload=payload_kg or None,
                         friction=DEFAULT_FRICTION)
        report = actuator_report(samples.t, samples.qd, samples.qdd, tau, limits)
        if not report.violations:
            break
    out = samples.with_tau(tau).to_dict()
    out["actuators"] = report.to_dict()
    out.update({"mode": mode, "smoothing": smooth_info, "duration_s": float(samples.t[-1]), "slowdown": slowdown,
                "waypoints": q.tolist(), "payload_kg": payload_kg, "dt_s": DT,
                "units": {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3",
                          "tau": "N m"}, "convention": "FANUC (J3 from the horizontal)"})
    return out


def arm_outputs(problem: Any, result: Any, trajectory: bool = True, payload_kg: float = 165.0) -> dict[str, Any]:
    """The arm keys of ``armplan plan --json``: ``joint_path``, ``clearance_mm``, ``robot``,
    ``margin_mm``, ``trajectory`` and, where the world has one, ``reference_path`` figures."""
    w = problem.world
    out: dict[str, Any] = {"robot": problem.robot.name, "margin_mm": problem.margin * 1e3}
    if result.success:
        ex = result.extras
        out["joint_path"] = np.asarray(ex["joint_path"]).tolist()
        c = ex.get("clearance_m")
        out["clearance_mm"] = None if c is None else c * 1e3
        for k in ("dynamic_penalty", "hard_actuator_violation", "orientation"):
            if k in ex:
                out[k] = ex[k]
        if trajectory:
            out["trajectory"] = build_trajectory(problem, np.asarray(ex["joint_path"]), payload_kg=payload_kg)
    else:
        out["joint_path"] = None
        out["clearance_mm"] = None
    if w.reference_path is not None and hasattr(problem, "evaluate_reference"):
        ref = problem.evaluate_reference()
        out["reference_path"] = {k: (v * 1e3 if k.endswith("_m") and v is not None else v)
                                 for k, v in ref.items()}
        out["reference_path"] = {(k[:-2] + "_mm" if k.endswith("_m") else k): v
                                 for k, v in out["reference_path"].items()}
        out["reference_path"]["source"] = w.reference_source
        # the flange polyline alone (a point robot), the way the paper checked its waypoints
        out["reference_path"]["flange_clearance_mm"] = _polyline_clearance(w, w.reference_path) * 1e3
    if result.success:
        out["flange_clearance_mm"] = _polyline_clearance(w, result.path) * 1e3
    return out


def _polyline_clearance(world: Any, path: np.ndarray) -> float:
    from .geometry import segment_clearance

    p = np.asarray(path, dtype=float)
    return float(segment_clearance(p[:-1], p[1:], world.obstacles).min())
