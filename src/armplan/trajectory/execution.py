"""From a plan to a motion a controller can run: ``execute(problem, result) -> Execution``.

Pipeline after a valid joint path (paper sec. 4.5), every step checked with the problem's rigorous
whole-arm check (``problem.validate_joint_path``: joint limits, and every joint-space chord between
consecutive points free):

1. **Smoothing** (QP, OSQP) of the waypoints inside a trust region, kept only when the smoothed
   chords pass the check (``smoothing`` says what happened).
2. **Corners**: each interior waypoint gets the largest ``CNT`` whose blend region is proven free
   (:mod:`armplan.trajectory.blend`), else ``FINE``; the motion **stops** at every ``FINE`` waypoint.
3. **Timing** (``timing``, a name in :data:`TIMINGS` or a callable with the signature of
   :func:`quintic_timing`): today the C4 quintic spline per run between stops (paper sec. 4.5.2),
   timed from the joint velocity and acceleration limits.
4. The timed motion, sampled every ``dt`` (10 ms), is checked again as a chain of joint chords
   between samples. If it touches anything the path is densified (points inserted on the checked
   chords; x2, then x4) and timed again; as a last resort every waypoint becomes a stop (rest-to-rest
   moves along exactly the checked chords). ``mode`` says which was used.
5. **Torques**: RNEA with the payload and friction; if the actuator report shows a torque limit
   broken, the timing is slowed down (up to 3x, ``slowdown``); a violation slowing cannot cure
   (gravity) stays in the report.

Any robot: joint values are the model's public convention (FANUC for the bundled 6R models, URDF for models
loaded from a URDF, any number of joints); the execution carries the model's ``joint_map`` (public ->
URDF chain values) so that exports (ROS) write URDF values from it, also after a JSON round trip. Torques:
the bundled FANUC models with the payload (default 165 kg) and the estimated friction about the FANUC
joints (:func:`~armplan.robot.dynamics.rnea_fanuc`); any other model RNEA on its URDF chain (tool masses
included), payload 0 kg unless given, **no friction** (none is known), torques mapped to the public joints by
virtual work (``tau = joint_map^T tau_urdf``).

The :class:`Execution` is the one motion every export writes: the ``.LS`` program holds its
``waypoints`` with ``FINE`` exactly where ``stops`` is true and ``CNTn`` elsewhere, CSV and ROS hold
its ``samples``; both pass through every waypoint at ``waypoint_times`` and come to rest at the stops.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple

import numpy as np

from .._json import jsonable
from ..errors import InputError, unknown
from ..world import DEFAULT_TOOL, DEFAULT_USER_FRAME, ControllerFrame
from .actuators import ActuatorReport, actuator_report, default_actuator_limits, is_fanuc_convention
from .blend import CNT_LEVELS, corner_cnt, densify
from .bounds import line_time
from .limits import model_limits
from .quintic import JointTrajectory, TrajectorySamples, _field, quintic_trajectory
from .smoothing import smooth_waypoints
from .topp import TimeOptimalTrajectory, time_optimal_lp_timing, time_optimal_timing

__all__ = ["Execution", "MotionMetrics", "Timed", "TIMINGS", "DEFAULT_TIMING", "BLENDS", "DT",
           "execute", "execute_joint_path", "quintic_timing"]

DT = 0.01  #: s, sample period of the checked motion (the issue asks for <= 10 ms)
SLOWDOWNS = (1.0, 1.25, 1.5, 2.0, 3.0)
DENSIFY = (1, 2, 4)
BLENDS = ("checked", "none")
CORNERS = ("blended", "fine", "fine-faster")  #: values of :attr:`Execution.corners`
DEFAULT_PAYLOAD_KG = 165.0  #: kg, the bundled FANUC's rated payload; other robots default to 0 (the tool's own mass
#: is part of the model, robot.tool)
UNITS = {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3", "tau": "N m"}
CONVENTION = "FANUC (J3 from the horizontal)"
URDF_CONVENTION = "URDF (the robot's joint values)"


class Timed(NamedTuple):
    """What a timing method returns: the trajectory and the time it passes each waypoint (s)."""

    trajectory: JointTrajectory
    times: np.ndarray


def quintic_timing(waypoints: np.ndarray, model: Any, slowdown: float, stops: np.ndarray) -> Timed:
    """C4 quintic spline (paper sec. 4.5.2) through each run of ``waypoints (n, dof)`` between two stops.

    ``stops (n,)`` is true at the first and last waypoint and wherever the motion must come to rest
    (velocity and acceleration zero); between stops the spline passes through the waypoints. A run of
    two waypoints is the rest-to-rest quintic, which moves along exactly the straight chord.
    """
    Q = np.asarray(waypoints, float)
    idx = np.flatnonzero(stops)
    knots, coeffs, t0 = [0.0], [], 0.0
    for a, b in zip(idx[:-1], idx[1:]):
        tr = quintic_trajectory(Q[a:b + 1], model=model, slowdown=slowdown)
        coeffs.append(tr.coeffs)
        knots.extend(t0 + tr.knots[1:])
        t0 += tr.duration
    traj = JointTrajectory(knots=np.array(knots), coeffs=np.concatenate(coeffs), waypoints=Q.copy(),
                           vmax=tr.vmax, amax=tr.amax, time_scaling=tr.time_scaling)
    return Timed(traj, traj.knots.copy())


#: timing methods by name; each maps ``(waypoints, model, slowdown, stops)`` to a :class:`Timed`-like
#: ``(trajectory, times)``; a method that also takes ``check`` (the whole-arm check of sampled joint
#: motions) or ``payload`` (kg) gets them as keywords. The trajectory is queried by time (``sample``,
#: ``jerk``, ``duration``) and has ``to_dict``; one that exposes ``stops`` (per waypoint) may stop at
#: more waypoints than asked, and the execution's ``cnt`` follows it.
TIMINGS: dict[str, Callable[..., Any]] = {"quintic": quintic_timing, "time-optimal": time_optimal_timing,
                                          "time-optimal-lp": time_optimal_lp_timing}
DEFAULT_TIMING = "time-optimal"
#: trajectory types :meth:`Execution.from_dict` rebuilds, told apart by a key only the second has
_TRAJECTORY_TYPES = (JointTrajectory, TimeOptimalTrajectory)


@dataclass(frozen=True)
class MotionMetrics:
    """Figures of the executed motion (SI).

    duration_s : s; flange_travel_m : m, length of the flange's path along the samples;
    joint_travel : (dof,) rad, sum of ``|dq|`` along the samples; peak_jerk : (dof,) rad/s^3, at the samples;
    clearance_m : smallest bare-capsule clearance along the motion, a rigorous lower bound over the chain
    of joint chords between samples (within 0.1 mm of the true minimum of that chain; margin not subtracted).
    """

    duration_s: float
    flange_travel_m: float
    joint_travel: np.ndarray
    peak_jerk: np.ndarray
    clearance_m: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, lengths in mm: ``duration_s, flange_travel_mm, joint_travel_rad, peak_jerk_rad_s3,
        clearance_mm``."""
        return {"duration_s": self.duration_s, "flange_travel_mm": self.flange_travel_m * 1e3,
                "joint_travel_rad": self.joint_travel.tolist(), "peak_jerk_rad_s3": self.peak_jerk.tolist(),
                "clearance_mm": self.clearance_m * 1e3}

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "metrics") -> "MotionMetrics":
        """Inverse of :meth:`to_dict`."""
        for k in ("duration_s", "flange_travel_mm", "clearance_mm"):
            if not isinstance(d, dict) or d.get(k) is None:
                raise InputError(f"{where}.{k}: missing")
        return cls(float(d["duration_s"]), float(d["flange_travel_mm"]) / 1e3,
                   _field(d, "joint_travel_rad", where, 1), _field(d, "peak_jerk_rad_s3", where, 1),
                   float(d["clearance_mm"]) / 1e3)


@dataclass(frozen=True)
class Execution:
    """One checked, timed arm motion and what an export needs to write it (SI, the robot's joint convention:
    FANUC for the bundled models, URDF for URDF-loaded ones; ``dof`` joints).

    Attributes
    ----------
    trajectory : the timed motion, a :class:`~armplan.trajectory.JointTrajectory` (quintic timing) or a
        :class:`~armplan.trajectory.TimeOptimalTrajectory` (``time-optimal``)
    samples : :class:`~armplan.trajectory.TrajectorySamples` every ``dt_s`` from 0 to the end, with
        ``tau`` (N m, RNEA with ``payload_kg`` and friction)
    actuators : :class:`~armplan.trajectory.ActuatorReport` of the samples
    waypoints : (n, dof) rad, the points the motion passes through (after smoothing / densifying)
    waypoint_times : (n,) s, when it passes them
    cnt : (n,) int, the blend of each waypoint: 0 = ``FINE`` (the motion stops), else ``CNTn``
    joint_path : (m, dof) rad, the planner's joint path before smoothing
    mode : ``spline``, ``spline-densified-x2``/``-x4`` or ``rest-to-rest``; smoothing : what the QP did
    timing : name of the timing method; slowdown : the time stretch the torque limits needed
    payload_kg, dt_s : float
    metrics : :class:`MotionMetrics`
    world, robot, planner : str; seed : int or None; frame : the planning frame
    margin_m : the planning safety margin (m)
    joint_names : the robot's joint names (its URDF names)
    tool, user_frame : :class:`~armplan.world.ControllerFrame`, from the world file or the defaults
        (UTOOL 1 at the flange, UFRAME 0 = WORLD); tool_given, user_frame_given say which
    corners : which motion was kept (:data:`CORNERS`): ``blended`` (``CNT`` at the proven corners),
        ``fine`` (no corner could be blended, or ``blend="none"``), ``fine-faster`` (corners could be blended,
        but stopping at every waypoint was faster, so that motion was kept)
    alternative_duration_s : s, the duration of the other motion when both were timed, else None
    joint_map : (dof, dof) the robot model's map from these joint values to its URDF chain values,
        ``q_urdf = joint_map @ q`` (:attr:`RobotModel.joint_map <armplan.robot.model.RobotModel.joint_map>`;
        default: the FANUC map for 6 joints, else the identity)
    prismatic : indices of the prismatic joints (a linear track, a lift): their values are m, m/s, ...,
        and their ``tau`` entries forces (N); every other joint is revolute (rad, N m)
    """

    trajectory: JointTrajectory | TimeOptimalTrajectory = field(repr=False)
    samples: TrajectorySamples = field(repr=False)
    actuators: ActuatorReport = field(repr=False)
    waypoints: np.ndarray = field(repr=False)
    waypoint_times: np.ndarray = field(repr=False)
    cnt: np.ndarray = field(repr=False)
    joint_path: np.ndarray = field(repr=False)
    mode: str
    smoothing: str
    timing: str
    slowdown: float
    payload_kg: float
    dt_s: float
    metrics: MotionMetrics
    world: str
    robot: str
    planner: str | None = None
    seed: int | None = None
    frame: str = "fanuc_world"
    margin_m: float = 0.0
    joint_names: tuple[str, ...] = ("J1", "J2", "J3", "J4", "J5", "J6")
    tool: ControllerFrame = DEFAULT_TOOL
    user_frame: ControllerFrame = DEFAULT_USER_FRAME
    tool_given: bool = False
    user_frame_given: bool = False
    corners: str = "blended"
    alternative_duration_s: float | None = None
    joint_map: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    prismatic: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        from ..robot.model import FANUC_JOINT_MAP

        n = int(np.shape(self.waypoints)[1])
        jm = self.joint_map
        if jm is None:
            jm = FANUC_JOINT_MAP if n == 6 else np.eye(n)
        jm = np.array(jm, dtype=float)
        if jm.shape != (n, n) or not np.all(np.isfinite(jm)) or abs(np.linalg.det(jm)) < 1e-12:
            raise InputError(f"joint_map: must be an invertible ({n}, {n}) matrix (one row per joint), "
                             f"got shape {jm.shape}")
        if len(self.joint_names) != n:
            raise InputError(f"joint_names: must be {n} names (one per joint), got {len(self.joint_names)}")
        jm.setflags(write=False)
        object.__setattr__(self, "joint_map", jm)
        pris = tuple(sorted({int(k) for k in self.prismatic}))
        if any(not 0 <= k < n for k in pris):
            raise InputError(f"prismatic: joint indices must lie in 0..{n - 1}, got {list(pris)}")
        object.__setattr__(self, "prismatic", pris)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.waypoints.shape[1])

    @property
    def convention(self) -> str:
        """The joint convention of the values: :data:`CONVENTION` (FANUC), :data:`URDF_CONVENTION` (identity map)
        or ``"custom joint_map"``."""
        if is_fanuc_convention(self):
            return CONVENTION
        return URDF_CONVENTION if np.array_equal(self.joint_map, np.eye(self.dof)) else "custom joint_map"

    def to_chain(self, x: np.ndarray) -> np.ndarray:
        """Joint values, rates or accelerations ``(..., dof)`` in this execution's convention -> URDF chain values
        (``joint_map @ x``; linear, so rates map alike). The FANUC map is applied as ``j3 = J2 + J3``."""
        x = np.array(x, dtype=float)
        if is_fanuc_convention(self):
            x[..., 2] += x[..., 1]  # exactly robot.dynamics.fanuc_to_urdf
            return x
        return x @ self.joint_map.T

    def torques_to_chain(self, tau: np.ndarray) -> np.ndarray:
        """Generalised forces about this execution's joints ``(..., dof)`` -> about the URDF joints, by virtual work:
        ``tau = joint_map^T tau_urdf``, so ``tau_urdf = joint_map^-T tau`` (FANUC: ``tau2 = tau_J2 - tau_J3``)."""
        tau = np.array(tau, dtype=float)
        if is_fanuc_convention(self):
            tau[..., 1] -= tau[..., 2]  # exactly robot.dynamics.torque_fanuc_to_urdf
            return tau
        return np.linalg.solve(self.joint_map.T, tau.reshape(-1, self.dof).T).T.reshape(tau.shape)

    @property
    def stops(self) -> np.ndarray:
        """(n,) bool, the waypoints where the motion comes to rest (``FINE``)."""
        return self.cnt == 0

    @property
    def duration(self) -> float:
        """s."""
        return float(self.samples.t[-1])

    @property
    def clearance_m(self) -> float:
        """Smallest bare-capsule clearance along the executed motion (m, see :class:`MotionMetrics`)."""
        return self.metrics.clearance_m

    # -- the JSON edge --------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the ``trajectory`` key of ``armplan plan --json``; see ``docs/plan-json.md``).

        Joint values stay in rad (the robot's convention, ``convention``; ``joint_map`` maps them to URDF values),
        lengths are in mm, frame angles in degrees.
        :meth:`from_dict` rebuilds an equal object.
        """
        out = self.samples.to_dict()
        out["actuators"] = self.actuators.to_dict()
        out.update({
            "mode": self.mode, "smoothing": self.smoothing, "duration_s": self.duration, "slowdown": self.slowdown,
            "waypoints": self.waypoints.tolist(), "knots": self.waypoint_times.tolist(), "cnt": self.cnt.tolist(),
            "joint_path": self.joint_path.tolist(), "payload_kg": self.payload_kg, "dt_s": self.dt_s,
            "timing": self.timing, "spline": self.trajectory.to_dict(), "metrics": self.metrics.to_dict(),
            "world": self.world, "robot": self.robot, "planner": self.planner, "seed": self.seed,
            "frame": self.frame, "margin_mm": self.margin_m * 1e3, "clearance_mm": self.clearance_m * 1e3,
            "joint_names": list(self.joint_names), "corners": self.corners,
            "alternative_duration_s": self.alternative_duration_s,
            "tool": _frame_dict(self.tool, self.tool_given), "user_frame": _frame_dict(self.user_frame,
                                                                                      self.user_frame_given),
            "units": _units(self.prismatic, self.joint_names), "convention": self.convention,
            "joint_map": self.joint_map.tolist(), "prismatic": list(self.prismatic),
        })
        return jsonable(out)

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "trajectory") -> "Execution":
        """Inverse of :meth:`to_dict`; a missing or malformed key raises ``InputError`` naming it."""
        if not isinstance(d, dict):
            raise InputError(f"{where}: must be an object")
        for k in ("mode", "smoothing", "slowdown", "payload_kg", "dt_s", "timing", "world", "robot",
                  "margin_mm", "tool", "user_frame", "spline", "metrics", "actuators"):
            if k not in d:
                raise InputError(f"{where}.{k}: missing")
        samples = TrajectorySamples.from_dict(d, where)
        wp = _field(d, "waypoints", where, 2)
        n, dof = wp.shape
        if samples.q.shape[1] != dof:
            raise InputError(f"{where}.q: must have {dof} columns like {where}.waypoints, got {samples.q.shape[1]}")
        jm = _joint_map_from(d, where, dof)
        names = tuple(str(x) for x in d.get("joint_names") or ()) or (
            cls.joint_names if dof == 6 else tuple(f"joint{k + 1}" for k in range(dof)))
        times = _field(d, "knots", where, 1, (n,))
        cnt = np.asarray(_field(d, "cnt", where, 1, (n,)), dtype=int)
        tool, tg = _frame_from(d["tool"], f"{where}.tool")
        uf, ug = _frame_from(d["user_frame"], f"{where}.user_frame")
        kind = TimeOptimalTrajectory if isinstance(d["spline"], dict) and "pieces" in d["spline"] else JointTrajectory
        return cls(trajectory=kind.from_dict(d["spline"], f"{where}.spline"), samples=samples,
                   actuators=ActuatorReport.from_dict(d["actuators"], f"{where}.actuators"), waypoints=wp,
                   waypoint_times=times, cnt=cnt, joint_path=_field(d, "joint_path", where, 2, (None, dof)),
                   mode=str(d["mode"]), smoothing=str(d["smoothing"]), timing=str(d["timing"]),
                   slowdown=float(d["slowdown"]), payload_kg=float(d["payload_kg"]), dt_s=float(d["dt_s"]),
                   metrics=MotionMetrics.from_dict(d["metrics"], f"{where}.metrics"), world=str(d["world"]),
                   robot=str(d["robot"]), planner=d.get("planner"), seed=d.get("seed"),
                   frame=str(d.get("frame", "fanuc_world")), margin_m=float(d["margin_mm"]) / 1e3,
                   joint_names=names, joint_map=jm, prismatic=_prismatic_from(d, where, dof),
                   tool=tool, user_frame=uf, tool_given=tg, user_frame_given=ug,
                   corners=str(d.get("corners", "blended")),
                   alternative_duration_s=None if d.get("alternative_duration_s") is None
                   else float(d["alternative_duration_s"]))


def _units(prismatic: tuple[int, ...], names: tuple[str, ...]) -> dict[str, str]:
    """The JSON's ``units``: :data:`UNITS`, and for a robot with prismatic joints which joints are in metres."""
    if not prismatic:
        return dict(UNITS)
    return {**UNITS, "prismatic": "m, m/s, m/s^2, m/s^3 and N (tau) for joints "
                                  + ", ".join(names[k] for k in prismatic)}


def _prismatic_from(d: dict[str, Any], where: str, dof: int) -> tuple[int, ...]:
    """The execution's prismatic joint indices (a JSON written before the field existed: none)."""
    v = d.get("prismatic", [])
    if not isinstance(v, list) or not all(isinstance(k, int) and not isinstance(k, bool) and 0 <= k < dof for k in v):
        raise InputError(f"{where}.prismatic: must be a list of joint indices 0..{dof - 1}, got {str(v)[:80]}")
    return tuple(v)


def _joint_map_from(d: dict[str, Any], where: str, dof: int) -> np.ndarray:
    """The execution's ``joint_map``; a JSON written before it existed: the FANUC map for a bundled (FANUC) robot,
    else the identity (every other robot armplan loads is a URDF model, identity map)."""
    from ..robot.model import FANUC_JOINT_MAP, bundled_robots

    if d.get("joint_map") is not None:
        return _field(d, "joint_map", where, 2, (dof, dof))
    bundled = str(d.get("robot")).split("+")[0] in bundled_robots()  # "NAME+TOOL": a bundled robot with a tool
    return FANUC_JOINT_MAP if dof == 6 and bundled else np.eye(dof)


def _frame_dict(f: ControllerFrame, given: bool) -> dict[str, Any]:
    return {"number": int(f.number), "xyz_mm": (np.asarray(f.xyz) * 1e3).tolist(),
            "wpr_deg": np.degrees(f.wpr).tolist(), "source": "world" if given else "default"}


def _frame_from(d: Any, where: str) -> tuple[ControllerFrame, bool]:
    if not isinstance(d, dict) or "number" not in d:
        raise InputError(f"{where}.number: missing")
    return (ControllerFrame(int(d["number"]), _field(d, "xyz_mm", where, 1, (3,)) / 1e3,
                            np.radians(_field(d, "wpr_deg", where, 1, (3,)))), d.get("source") == "world")


# ------------------------------------------------------------------------------------------------
def execute(problem: Any, result: Any, *, timing: str | Callable[..., Timed] | None = None,
            smoothing: bool = True, blend: str = "checked", payload_kg: float | None = None, dt: float = DT,
            joint_names: tuple[str, ...] | list[str] | None = None) -> Execution:
    """The checked, timed motion of a successful arm plan (see the module docstring).

    Parameters
    ----------
    problem : the arm problem the result was planned on (a joint- or pose-space problem stands for its arm
        problem, ``problem.arm``, which the joint path is checked and timed on)
    result : :class:`~armplan.result.PlanResult` with a ``joint_path``
    timing : name in :data:`TIMINGS` or a callable like :func:`quintic_timing`; ``None``:
        :data:`DEFAULT_TIMING` (today ``quintic``)
    smoothing : run the QP smoothing of the waypoints
    blend : ``checked`` (``CNT`` where the blended corner is proven free) or ``none`` (stop everywhere)
    payload_kg : payload for the torques (default: the problem's, else 165 kg)
    dt : s, sample period (at most 0.01)
    joint_names : names for exports, one per joint (default: the robot's)
    """
    if getattr(result, "joint_path", None) is None or not result:
        raise InputError("result: no joint path to execute (a failed plan, or a point world)")
    return execute_joint_path(problem, result.joint_path, timing=timing, smoothing=smoothing, blend=blend,
                              payload_kg=payload_kg, dt=dt, joint_names=joint_names, seed=result.seed,
                              planner=result.planner)


def execute_joint_path(problem: Any, joint_path: Any, *, timing: str | Callable[..., Timed] | None = None,
                       smoothing: bool = True, blend: str = "checked", payload_kg: float | None = None,
                       dt: float = DT, joint_names: tuple[str, ...] | list[str] | None = None,
                       seed: int | None = None, planner: str | None = None) -> Execution:
    """:func:`execute` for a joint path ``(n, dof)`` (rad, the robot's convention) that passes
    ``problem.validate_joint_path``."""
    from ..robot.collision import ArmCollision

    problem = getattr(problem, "arm", problem)  # a joint- or pose-space problem: its arm problem (same robot, cell)
    model = problem.robot
    q0 = np.array(joint_path, dtype=float)
    check = problem.validate_joint_path
    v = check(q0)
    if not v:
        raise InputError(f"joint_path: not a valid motion on this problem ({v.reason})")
    if timing is None:
        timing = DEFAULT_TIMING
    if isinstance(timing, str):
        if timing not in TIMINGS:
            raise unknown("timing", timing, TIMINGS)
        tname, tfun = timing, TIMINGS[timing]
    elif callable(timing):
        tname, tfun = getattr(timing, "__name__", "custom"), timing
    else:
        raise InputError(f"timing: must be a name ({', '.join(TIMINGS)}) or a callable, got {timing!r}")
    if blend not in BLENDS:
        raise unknown("blend", blend, BLENDS)
    if not (isinstance(dt, (int, float)) and 0 < dt <= DT):
        raise InputError(f"dt: must be a number in (0, {DT}] s, got {dt!r}")
    fanuc = is_fanuc_convention(model)
    payload = getattr(problem, "payload_kg", DEFAULT_PAYLOAD_KG if fanuc else 0.0) if payload_kg is None else payload_kg
    if not (isinstance(payload, (int, float)) and np.isfinite(payload) and payload >= 0):
        raise InputError(f"payload_kg: must be a finite number >= 0, got {payload!r}")
    names = tuple(model.joint_names) if joint_names is None else tuple(str(n) for n in joint_names)
    dof = model.dof
    if len(names) != dof or len(set(names)) != dof or not all(names):
        raise InputError(f"joint_names: must be {dof} distinct non-empty names (the robot's joints), "
                         f"got {list(names)!r}")
    coll = getattr(problem, "collision", None)
    if not isinstance(coll, ArmCollision):
        coll = ArmCollision(model, problem.world.obstacles, problem.margin, problem.frame)

    q = q0
    smooth_info = "off"
    if smoothing and len(q) > 2:
        sm = smooth_waypoints(q, model=model, collision_check=lambda Q: bool(check(Q)))
        smooth_info = str(getattr(sm.status, "value", sm.status))
        if sm:
            q = np.asarray(sm.path, dtype=float)

    def uniform(duration: float) -> np.ndarray:
        # a uniform grid with step <= dt that ends exactly at the end (the actuator report integrates on it)
        return np.linspace(0.0, duration, int(np.ceil(duration / dt - 1e-9)) + 1)

    def sample(tr: JointTrajectory) -> TrajectorySamples:
        t = uniform(tr.duration)
        qq, qd, qdd = tr.sample(t)
        return TrajectorySamples(t, qq, qd, qdd, tr.jerk(t))

    corners: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def chain_free(Q: np.ndarray) -> bool:
        # a piece of motion anywhere along the path (e.g. a blended corner): limits and the rigorous
        # continuous check of every chord, without the start/goal condition of validate_joint_path
        Q = np.asarray(Q, dtype=float)
        return bool(model.within_limits(Q).all() and (len(Q) < 2 or coll.motions_free(Q[:-1], Q[1:]).all()))

    accepted = _keywords(tfun)
    extra = {k: v for k, v in (("check", chain_free), ("payload", payload)) if k in accepted}

    def sizes(cnt: np.ndarray) -> dict[str, np.ndarray]:
        # a timing that blends corners itself (time-optimal) blends each one at most as far as its CNT
        # region was proven free (CNTn: n/200 of the shorter chord), so the program's CNTn and the sampled
        # motion are the same corner; a blend the timing halves stays inside that region
        return {"blend": cnt / 200.0} if "blend" in accepted else {}

    def layout(factor: int) -> tuple[np.ndarray, np.ndarray]:
        if factor not in corners:
            Q, inserted = densify(q, factor)
            if blend == "checked":
                cnt = corner_cnt(coll, Q, CNT_LEVELS, straight=inserted)
            else:
                cnt = np.zeros(len(Q), dtype=int)
            corners[factor] = (Q, cnt)
        return corners[factor]

    def timed(slowdown: float) -> tuple[str, np.ndarray, np.ndarray, Timed, TrajectorySamples]:
        for factor in DENSIFY:
            Q, cnt = layout(factor)
            tm = tfun(Q, model, slowdown, cnt == 0, **extra, **sizes(cnt))
            s = sample(tm.trajectory)
            if check(s.q):  # limits and whole-arm collision along the sampled motion
                return ("spline" if factor == 1 else f"spline-densified-x{factor}"), Q, _stopped(cnt, tm), tm, s
        return fine(slowdown)

    limits = default_actuator_limits(model)

    def settle(timer: Callable[[float], tuple]) -> tuple:
        # the timing meets the velocity and acceleration limits; torque limits are met by slowing down
        # (inertial torques fall with the square of the time scale; gravity does not)
        for slowdown in SLOWDOWNS:
            mode, Q, cnt, tm, samples = timer(slowdown)
            tau = joint_torques(model, samples.q, samples.qd, samples.qdd, payload)
            report = actuator_report(samples.t, samples.qd, samples.qdd, tau, limits)
            if not report.violations:
                break
        return mode, Q, cnt, tm, samples, tau, report, slowdown

    def fine(slowdown: float) -> tuple[str, np.ndarray, np.ndarray, Timed, TrajectorySamples]:
        # FINE at every waypoint: rest-to-rest moves along exactly the checked chords
        cnt = np.zeros(len(q), dtype=int)
        tm = tfun(q, model, slowdown, cnt == 0, **extra, **sizes(cnt))
        s = sample(tm.trajectory)
        if not check(s.q):  # cannot happen for a timing that keeps to the chords; never hand it out
            raise RuntimeError("rest-to-rest trajectory failed the whole-arm check")
        return "rest-to-rest", q, cnt, tm, s

    best = settle(timed)
    corners, other = ("blended" if np.any(best[2][1:-1] > 0) else "fine"), None
    if corners == "blended":
        # blending is not always faster (a blend may be shrunk or its corner slowed by the jerk limit): the
        # stop-at-every-waypoint motion is timed too unless a lower bound on it (the time-optimal rest-to-rest
        # line times; no jerk limit for timings that do not keep one) already exceeds the blended duration
        lim = model_limits(model)
        jerk = lim.jerk if tname.startswith("time-optimal") else np.full(q.shape[1], np.inf)
        bound = float(line_time(q[:-1], q[1:], lim.vel, lim.acc, jerk).sum())
        if bound < best[4].t[-1]:
            alt = settle(fine)
            if alt[4].t[-1] < best[4].t[-1]:
                best, other, corners = alt, float(best[4].t[-1]), "fine-faster"
            else:
                other = float(alt[4].t[-1])
    mode, Q, cnt, tm, samples, tau, report, slowdown = best
    samples = samples.with_tau(tau)
    w = problem.world
    return Execution(
        trajectory=tm.trajectory, samples=samples, actuators=report, waypoints=Q, waypoint_times=np.asarray(tm.times),
        cnt=cnt, joint_path=q0, mode=mode, smoothing=smooth_info, timing=tname, slowdown=float(slowdown),
        payload_kg=float(payload), dt_s=float(dt), metrics=_metrics(problem, coll, samples), world=w.name,
        robot=model.name, planner=planner, seed=seed, frame=problem.frame, margin_m=float(problem.margin),
        joint_names=names, tool=w.tool or DEFAULT_TOOL, user_frame=w.user_frame or DEFAULT_USER_FRAME,
        tool_given=w.tool is not None, user_frame_given=w.user_frame is not None, corners=corners,
        alternative_duration_s=other, joint_map=model.joint_map,
        prismatic=tuple(int(k) for k in np.flatnonzero(np.asarray(model.chain.kinds) == 1)))


def joint_torques(model: Any, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, payload_kg: float) -> np.ndarray:
    """Joint torques (N m) about ``model``'s public joints of the states ``(K, dof)`` (module docstring): the
    bundled FANUC models with the estimated friction (:func:`~armplan.robot.dynamics.rnea_fanuc`), any other
    model the rigid-body RNEA of its URDF chain without friction, mapped by virtual work."""
    from ..robot.dynamics import DEFAULT_FRICTION, rnea, rnea_fanuc

    if is_fanuc_convention(model):
        return rnea_fanuc(model.chain, q, qd, qdd, payload=payload_kg or None, friction=DEFAULT_FRICTION)
    tau_u = rnea(model.chain, model.to_urdf(q), model.to_urdf(qd), model.to_urdf(qdd), payload=payload_kg or None)
    jm = np.asarray(model.joint_map, float)
    return tau_u if np.array_equal(jm, np.eye(len(jm))) else tau_u @ jm


def _keywords(fn: Callable[..., Any]) -> set[str]:
    try:
        ps = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return set()
    return {p.name for p in ps if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}


def _stopped(cnt: np.ndarray, tm: Any) -> np.ndarray:
    """``cnt`` with 0 wherever the timed trajectory says it comes to rest (a timing may refuse a blend)."""
    st = getattr(tm.trajectory, "stops", None)
    if st is None or np.shape(st) != cnt.shape:
        return cnt
    return np.where(np.asarray(st, bool), 0, cnt)


def _metrics(problem: Any, coll: Any, s: TrajectorySamples) -> MotionMetrics:
    fl = problem.flange_positions(s.q)
    # distinct consecutive samples only: a chord of length zero has nothing to check
    keep = np.concatenate([[True], np.any(np.diff(s.q, axis=0) != 0, axis=1)])
    return MotionMetrics(duration_s=float(s.t[-1]), flange_travel_m=float(np.linalg.norm(np.diff(fl, axis=0),
                                                                                      axis=1).sum()),
                         joint_travel=np.abs(np.diff(s.q, axis=0)).sum(axis=0), peak_jerk=np.abs(s.jerk).max(axis=0),
                         clearance_m=chain_clearance(coll, s.q[keep]))


def chain_clearance(coll: Any, qs: np.ndarray) -> float:
    """Smallest clearance (m) along the chain of joint chords through ``qs (n, dof)``: the minimum over the
    chords of the continuous check's lower bound (``ArmCollision.motion(..., clearance=True)``).

    Branch and bound, same answer as checking every chord: a chord whose cheap bound, the smallest over the
    capsules of ``(m_a + m_b - D) / 2`` (the capsule's end clearances ``m``, ``D`` the largest distance any
    of its points can move along the chord, from the collision model's reach radii), is no lower than the best found cannot hold the minimum, so only the few
    chords near the minimum get the refined check (about 1 ms each instead of one per 10 ms sample).
    """
    qs = np.asarray(qs, dtype=float)
    qu = coll.model.to_urdf(qs)
    m = coll.clearances_urdf(qu)  # (n, C + P) entries: capsules, then self pairs
    if len(qs) == 1:
        return float(m[0].min(initial=np.inf))
    reach = (np.abs(np.diff(qu, axis=0)) @ coll.reach)  # (n - 1, C): how far each capsule's points can move
    # a self pair's distance moves at most as far as any capsule can (a loose but valid bound)
    D = np.concatenate([reach, np.repeat(reach.max(axis=1, keepdims=True), m.shape[1] - reach.shape[1], axis=1)],
                       axis=1)
    lb = (0.5 * (m[:-1] + m[1:] - D)).min(axis=1, initial=np.inf)
    best = np.inf
    for i in np.argsort(lb, kind="stable"):
        if lb[i] >= best:
            break
        best = min(best, float(coll.motion(qs[i], qs[i + 1], clearance=True)[2]))
    return best
