"""Robot models as data: the ``armplan-robot/1`` JSON format, :class:`RobotModel` and :class:`Chain`.

A model file describes a serial 6R arm URDF-style (per joint: origin from the parent link,
axis), its joint limits in FANUC convention (plus coupled limits such as J2+J3), speeds,
nominal accelerations, inertials, envelope capsules per link, the flange and the planning
frames. The format is documented in ``docs/robot.md``. Everything is SI (m, rad, s, kg).

Joint values: everywhere in the public API, in files and in JSON outputs they are **FANUC
convention** (J3 measured from the horizontal). The kinematic :class:`Chain` uses **URDF
convention** (``j3_urdf = J3 + J2``); :meth:`RobotModel.to_urdf` / :meth:`RobotModel.from_urdf`
convert. The map is data (:attr:`RobotModel.joint_map`, ``q_chain = joint_map @ q``): models loaded
from a URDF (:mod:`armplan.robot.urdf`) use the identity, any number of joints, and revolute or
prismatic joints (:attr:`Chain.kinds`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from .. import _validate as V
from ..errors import RobotModelError, did_you_mean, unknown

FORMAT = "armplan-robot/1"
DEFAULT_ROBOT = "fanuc_r2000ic_165f"
N_JOINTS = 6  #: joints of an ``armplan-robot/1`` file (the JSON format is for 6R arms)
REVOLUTE = 0  #: :attr:`Chain.kinds` value of a revolute (or continuous) joint
PRISMATIC = 1  #: :attr:`Chain.kinds` value of a prismatic joint
#: FANUC -> URDF joint map of the 6R JSON models: ``j3_urdf = J2 + J3``
FANUC_JOINT_MAP = np.eye(6) + np.eye(6, k=-1) * (np.arange(6) == 1)[None, :]


def _ro(a: Any, dtype: Any = float) -> np.ndarray:
    """A read-only copy of ``a`` (model data never changes after loading)."""
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


def _set_fields(obj: Any, **values: Any) -> None:
    """Set fields of a frozen dataclass from its ``__post_init__`` (the normalised, read-only values)."""
    for k, v in values.items():
        object.__setattr__(obj, k, v)


class _ReadOnlyArrays:
    """Mixin of the frozen model dataclasses: after :meth:`_defaults` has filled the fields given as
    None, every field named in ``_ARRAYS`` becomes a read-only copy of its dtype."""

    _ARRAYS: ClassVar[dict[str, Any]] = {}

    def _defaults(self) -> dict[str, Any]:
        """Values of the optional fields that were given as None."""
        return {}

    def __post_init__(self) -> None:
        _set_fields(self, **self._defaults())
        _set_fields(self, **{k: _ro(getattr(self, k), dtype) for k, dtype in self._ARRAYS.items()})


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes x, y, z) -> rotation matrix ``Rz(y) Ry(p) Rx(r)``."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(xyz: Any, rpy: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Homogeneous (4, 4) transform from a translation and URDF rpy angles."""
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(np.asarray(rpy, dtype=float))
    t[:3, 3] = xyz
    return t


@dataclass(frozen=True)
class Chain(_ReadOnlyArrays):
    """Kinematic and inertial chain of a serial arm, the contract used by FK and by dynamics (RNEA).

    Joint variables of the chain are **URDF convention** (for the FANUC JSON models
    ``j3_urdf = J3_fanuc + J2_fanuc``); convert with :meth:`RobotModel.to_urdf`. With ``n`` joints,
    link ``i`` (0-based, ``i = 0..n-1``) is the child of joint ``i`` (J1_link .. J6_link for the
    6R models). All arrays are read-only float64, SI.

    With ``T_i(q) = origins[i] @ Rot(axes[i], q_i)`` for a revolute joint and
    ``origins[i] @ Trans(axes[i] q_i)`` for a prismatic one (``kinds[i]``), the pose of link ``i`` in
    base_link is ``T_0 @ ... @ T_i``, the flange is ``T_0 @ ... @ T_{n-1} @ flange`` and the pose in
    the planning frame is ``base @ (...)``. Fixed URDF joints are folded into the next origin.

    Attributes
    ----------
    origins : (n, 4, 4) fixed transform parent link -> joint frame at q = 0 (URDF joint origin);
        the parent of joint 0 is base_link
    axes : (n, 3) unit joint axis in the joint frame (= the child link frame)
    masses : (n,) kg, link masses (the fixed base_link is not included)
    coms : (n, 3) m, centre of mass of each child link in that link's frame
    inertias : (n, 3, 3) kg m^2, inertia tensor about the COM in link-frame axes
    flange : (4, 4) last link -> flange (the 6R models: URDF ``flange``, x out of the faceplate)
    base : (4, 4) planning frame -> base_link, i.e. the pose of base_link in the model's default
        world frame (``fanuc_world`` for the bundled models: base_link 0.670 m below)
    gravity : (3,) m/s^2, gravity in base_link, (0, 0, -9.81)
    kinds : (n,) int64, :data:`REVOLUTE` or :data:`PRISMATIC` per joint (default: all revolute)
    """

    origins: np.ndarray = field(repr=False)
    axes: np.ndarray = field(repr=False)
    masses: np.ndarray = field(repr=False)
    coms: np.ndarray = field(repr=False)
    inertias: np.ndarray = field(repr=False)
    flange: np.ndarray = field(repr=False)
    base: np.ndarray = field(repr=False)
    gravity: np.ndarray = field(repr=False)
    kinds: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    _ARRAYS: ClassVar[dict[str, Any]] = {
        **dict.fromkeys(("origins", "axes", "masses", "coms", "inertias", "flange", "base", "gravity"), float),
        "kinds": np.int64}

    def _defaults(self) -> dict[str, Any]:
        return {"kinds": np.zeros(len(self.origins))} if self.kinds is None else {}

    @property
    def dof(self) -> int:
        """Number of joints ``n``."""
        return len(self.origins)


@dataclass(frozen=True)
class Capsules(_ReadOnlyArrays):
    """Link envelopes as capsules (segment ``p0``-``p1`` plus ``radius``), structure of arrays.

    ``link`` is the index of the frame each capsule is fixed to: -1 for base_link (fixed),
    ``0..n-1`` for the moving links (J1_link..J6_link of the 6R models). End points are in that link's URDF frame, metres; the radii
    are the tight fitted radii (the safety margin is added by the collision checker). ``owner`` is
    the index of the collision link (:attr:`RobotModel.link_names`) each capsule belongs to, the unit
    of self-collision pairs (default ``link + 1``: one collision link per frame, base first).
    """

    names: tuple[str, ...]
    link: np.ndarray = field(repr=False)
    p0: np.ndarray = field(repr=False)
    p1: np.ndarray = field(repr=False)
    radius: np.ndarray = field(repr=False)
    owner: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    _ARRAYS: ClassVar[dict[str, Any]] = {"link": np.int64, "owner": np.int64, "p0": float, "p1": float,
                                         "radius": float}

    def _defaults(self) -> dict[str, Any]:
        return {"owner": np.asarray(self.link, np.int64) + 1} if self.owner is None else {}

    def __len__(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class RobotModel:
    """A validated serial arm model (see :func:`load_robot`, :func:`armplan.robot.urdf.load_urdf`); SI.

    Joint values are the model's public convention: FANUC for the 6R JSON models, URDF for models
    loaded from a URDF (``joint_map`` is then the identity).

    Attributes
    ----------
    name, description : str
    joint_names : tuple of n str
    lower, upper : (n,) rad (m for prismatic joints), joint limits (public convention)
    coupled : (C, n) coefficients of coupled limits ``lower_c <= coupled @ q <= upper_c``
        (FANUC values; e.g. J2+J3, the J2/J3 interference limit)
    coupled_lower, coupled_upper : (C,) rad
    coupled_names : tuple of str
    velocity : (n,) rad/s (m/s), maximum joint speeds
    acceleration : (n,) rad/s^2 (m/s^2), nominal accelerations (**estimated**, see ``sources``)
    jerk : (n,) rad/s^3 (m/s^3), joint jerk limits (**estimated**, see ``sources``; 4 x acceleration when the
        file gives none)
    chain : :class:`Chain` (URDF convention)
    capsules : :class:`Capsules`
    frames : dict frame name -> (4, 4) pose of base_link in that frame (planning frame -> base_link)
    default_frame : str
    fanuc_flange : (4, 4) flange -> FANUC flange frame (UTOOL 0, z out of the faceplate)
    base_inertial : dict (mass, com, inertia) of the fixed base_link (not part of the chain)
    sources : dict of provenance strings
    source : str, where the model came from
    joint_map : (n, n) public joint values -> chain (URDF) values, ``q_chain = joint_map @ q``
        (default: the FANUC map for 6 joints)
    effort : (n,) N m (N), URDF effort limits (``inf`` when not given)
    link_names : names of the collision links (``Capsules.owner`` indexes them; the 6R JSON models:
        base_link, J1_link .. J6_link)
    allowed_pairs : frozenset of ``(i, j)`` pairs (``i < j``) of collision links never checked against
        each other for self-collision (adjacent, one rigid body, SRDF ``disable_collisions``, an
        allowed-collision matrix, sampled; see :mod:`armplan.robot.selfcollision`)
    self_collision : whether :class:`~armplan.robot.collision.ArmCollision` checks link pairs
    named_states : dict name -> (n,) joint values (SRDF ``group_state``)
    link_poses : dict URDF link name -> ``(body, (4, 4) body -> link)`` (URDF models; body -1 = the base), where
        extra geometry on a link is placed (:func:`armplan.robot.tool.attach`)
    opw : :class:`~armplan.robot.opw.OPWParameters` of an ortho-parallel-wrist arm, or None
    """

    name: str
    description: str
    joint_names: tuple[str, ...]
    lower: np.ndarray = field(repr=False)
    upper: np.ndarray = field(repr=False)
    coupled: np.ndarray = field(repr=False)
    coupled_lower: np.ndarray = field(repr=False)
    coupled_upper: np.ndarray = field(repr=False)
    coupled_names: tuple[str, ...] = ()
    velocity: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    acceleration: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    jerk: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    chain: Chain = field(default=None, repr=False)  # type: ignore[assignment]
    capsules: Capsules = field(default=None, repr=False)  # type: ignore[assignment]
    frames: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    default_frame: str = "fanuc_world"
    fanuc_flange: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    base_inertial: dict[str, Any] = field(default_factory=dict, repr=False)
    sources: dict[str, str] = field(default_factory=dict, repr=False)
    source: str = ""
    joint_map: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    effort: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    link_names: tuple[str, ...] = ()
    allowed_pairs: frozenset = frozenset()
    self_collision: bool = False
    named_states: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    opw: Any = field(default=None, repr=False)
    link_poses: dict[str, tuple[int, np.ndarray]] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        n = len(self.joint_names)
        jm = self.joint_map
        if jm is None:
            jm = FANUC_JOINT_MAP if n == N_JOINTS else np.eye(n)
        # sparse form of the map: exact for the FANUC map (q3 + q2), cheap for the identity
        off = np.array(jm, dtype=float) - np.eye(n)
        _set_fields(self, joint_map=_ro(jm), _map_off=_ro(off), _inv_off=_ro(np.linalg.inv(jm) - np.eye(n)),
                    _map_identity=not off.any())
        if self.effort is None:
            _set_fields(self, effort=_ro(np.full(n, np.inf)))
        if self.jerk is None and self.acceleration is not None:
            # the bundled models' estimate (no published jerk limits): 4 x acceleration
            _set_fields(self, jerk=_ro(4.0 * np.asarray(self.acceleration, dtype=float)))
        if self.fanuc_flange is None:
            _set_fields(self, fanuc_flange=_ro(np.eye(4)))

    # -- conventions ---------------------------------------------------------------------
    @property
    def dof(self) -> int:
        """Number of joints ``n``."""
        return len(self.joint_names)

    def to_urdf(self, q: np.ndarray) -> np.ndarray:
        """Public joint values -> chain (URDF) values, ``joint_map @ q``; any ``(..., n)``.

        For the FANUC models ``j3_urdf = J3 + J2``; for URDF-loaded models a copy.
        """
        q = np.array(q, dtype=float)
        if not self._map_identity:
            q += q @ self._map_off.T
        return q

    def from_urdf(self, q: np.ndarray) -> np.ndarray:
        """Chain (URDF) joint values -> public values (FANUC: ``J3 = j3_urdf - j2``); any ``(..., n)``."""
        q = np.array(q, dtype=float)
        if not self._map_identity:
            q += q @ self._inv_off.T
        return q

    @property
    def mid(self) -> np.ndarray:
        """(n,) middle of each joint range."""
        return 0.5 * (self.lower + self.upper)

    def frame(self, name: str | None = None) -> np.ndarray:
        """(4, 4) planning frame ``name`` -> base_link (the pose of base_link in that frame)."""
        name = self.default_frame if name is None else name
        if name not in self.frames:
            raise unknown("frame", name, self.frames)
        return self.frames[name]

    # -- limits ----------------------------------------------------------------------------
    def limit_excess(self, q: np.ndarray) -> np.ndarray:
        """How far (rad) each configuration ``(..., 6)`` is outside the limits; 0 when inside.

        Sum over the joints and the coupled limits of the excess beyond the bound.
        """
        q = np.asarray(q, dtype=float)
        ex = np.maximum(0.0, self.lower - q) + np.maximum(0.0, q - self.upper)
        c = q @ self.coupled.T
        exc = np.maximum(0.0, self.coupled_lower - c) + np.maximum(0.0, c - self.coupled_upper)
        return ex.sum(axis=-1) + exc.sum(axis=-1)

    def within_limits(self, q: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Boolean mask: each configuration ``(..., 6)`` satisfies all joint and coupled limits."""
        q = np.asarray(q, dtype=float)
        ok = np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)
        c = q @ self.coupled.T
        return ok & np.all((c >= self.coupled_lower - tol) & (c <= self.coupled_upper + tol), axis=-1)

    def phi_limits(self, q: np.ndarray) -> np.ndarray:
        """Joint-limit proximity penalty of paper sec. 4.5.1, ``(..., 6) -> (...)``.

        ``sum_i (2 |q_i - q_mid,i| / (q_max,i - q_min,i))^4`` over the joints and the coupled
        limits: 0 at mid-range, 1 per joint at a limit. (The paper's ``max(0, .)`` around a
        fourth power of an absolute value is a no-op, so it is dropped.)
        """
        q = np.asarray(q, dtype=float)
        s = ((2.0 * (q - self.mid) / (self.upper - self.lower)) ** 4).sum(axis=-1)
        c = q @ self.coupled.T
        cm = 0.5 * (self.coupled_lower + self.coupled_upper)
        return s + ((2.0 * (c - cm) / (self.coupled_upper - self.coupled_lower)) ** 4).sum(axis=-1)

    def random_configurations(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """``(n, dof)`` configurations drawn uniformly inside all limits (rejection sampling)."""
        g = np.random.default_rng(rng)
        out = np.empty((0, self.dof))
        while len(out) < n:
            q = g.uniform(self.lower, self.upper, size=(max(2 * (n - len(out)), 16), self.dof))
            out = np.concatenate([out, q[self.within_limits(q)]])
        return out[:n]

    def describe(self) -> dict[str, Any]:
        """Short summary for results."""
        return {"name": self.name, "joint_names": list(self.joint_names), "default_frame": self.default_frame}


# ----------------------------------------------------------------------------------------------
# parsing and validation: each error names the offending field


def _fail(where: str, problem: str, got: Any = None, show: bool = True) -> RobotModelError:
    return V.fail(RobotModelError, where, problem, got, show)


def _num(v: Any, where: str, positive: bool = False, nonneg: bool = False) -> float:
    return V.number(RobotModelError, v, where, positive, nonneg)


def _vec(v: Any, where: str, n: int = 3) -> np.ndarray:
    if not isinstance(v, list) or len(v) != n:
        raise _fail(where, f"must be a list of {n} numbers", v)
    return np.array([_num(x, f"{where}[{i}]") for i, x in enumerate(v)])


def _obj(d: Any, where: str, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict:
    if not isinstance(d, dict):
        raise _fail(where, "must be an object", d)
    V.keys(RobotModelError, d, where, required, optional)
    return d


def _str(v: Any, where: str) -> str:
    return V.string(RobotModelError, v, where)


def _origin(d: Any, where: str) -> np.ndarray:
    _obj(d, where, ("xyz",), ("rpy",))
    return transform(_vec(d["xyz"], f"{where}.xyz"), _vec(d.get("rpy", [0.0, 0.0, 0.0]), f"{where}.rpy"))


def _inertial(d: Any, where: str) -> tuple[float, np.ndarray, np.ndarray]:
    _obj(d, where, ("mass", "com", "inertia"))
    m = _num(d["mass"], f"{where}.mass", nonneg=True)
    com = _vec(d["com"], f"{where}.com")
    i = _obj(d["inertia"], f"{where}.inertia", ("ixx", "iyy", "izz"), ("ixy", "ixz", "iyz"))
    g = {k: _num(i.get(k, 0.0), f"{where}.inertia.{k}") for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    tensor = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]])
    if np.linalg.eigvalsh(tensor).min() < -1e-9:
        raise _fail(f"{where}.inertia", "must be positive semi-definite", i)
    return m, com, tensor


def _capsules(lst: Any, where: str, link: int, link_name: str) -> list[tuple[str, int, np.ndarray, np.ndarray, float]]:
    if not isinstance(lst, list):
        raise _fail(where, "must be a list", lst)
    out = []
    for k, c in enumerate(lst):
        w = f"{where}[{k}]"
        _obj(c, w, ("p0", "p1", "radius"), ("name",))
        out.append((link_name + "/" + _str(c.get("name", f"c{k}"), f"{w}.name"), link, _vec(c["p0"], f"{w}.p0"),
                    _vec(c["p1"], f"{w}.p1"), _num(c["radius"], f"{w}.radius", positive=True)))
    return out


_TOP_REQ = ("format", "name", "joints", "links", "flange", "frames")
_TOP_OPT = ("description", "units", "sources", "acceleration_status", "jerk_status", "base", "coupled_limits", "fanuc_flange",
            "opw")
_JOINT_REQ = ("name", "origin", "axis", "lower", "upper", "velocity")
_JOINT_OPT = ("child", "acceleration", "jerk")


def robot_from_dict(data: Any, source: str = "<dict>") -> RobotModel:
    """Validate a parsed ``armplan-robot/1`` object and build a :class:`RobotModel`.

    Raises
    ------
    RobotModelError
        naming the first offending field, e.g. ``robot.joints[2].axis: must be a unit vector``.
    """
    w = "robot"
    _obj(data, w, _TOP_REQ, _TOP_OPT)
    if data["format"] != FORMAT:
        raise _fail(f"{w}.format", f"unsupported format version (expected '{FORMAT}')", data["format"])
    name = _str(data["name"], f"{w}.name")
    if not name.strip():
        raise _fail(f"{w}.name", "must not be empty", name)
    joints = data["joints"]
    if not isinstance(joints, list) or len(joints) != N_JOINTS:
        raise _fail(f"{w}.joints", f"must be a list of {N_JOINTS} joints (only 6R arms are supported)",
                    len(joints) if isinstance(joints, list) else joints)
    links = data["links"]
    if not isinstance(links, list) or len(links) != N_JOINTS:
        raise _fail(f"{w}.links", f"must be a list of {N_JOINTS} links (the child of each joint)",
                    len(links) if isinstance(links, list) else links)
    names, origins, axes, lo, hi, vel, acc, jerk = [], [], [], [], [], [], [], []
    for i, j in enumerate(joints):
        wj = f"{w}.joints[{i}]"
        _obj(j, wj, _JOINT_REQ, _JOINT_OPT)
        names.append(_str(j["name"], f"{wj}.name"))
        origins.append(_origin(j["origin"], f"{wj}.origin"))
        a = _vec(j["axis"], f"{wj}.axis")
        if abs(np.linalg.norm(a) - 1.0) > 1e-9:
            raise _fail(f"{wj}.axis", "must be a unit vector", j["axis"])
        axes.append(a)
        lo.append(_num(j["lower"], f"{wj}.lower"))
        hi.append(_num(j["upper"], f"{wj}.upper"))
        if not lo[-1] < hi[-1]:
            raise RobotModelError(f"{wj}: lower = {lo[-1]:g} must be < upper = {hi[-1]:g}")
        vel.append(_num(j["velocity"], f"{wj}.velocity", positive=True))
        acc.append(_num(j.get("acceleration", 2.0 * vel[-1]), f"{wj}.acceleration", positive=True))
        # no published jerk limits exist; 4 x acceleration is the estimate of the bundled models
        jerk.append(_num(j.get("jerk", 4.0 * acc[-1]), f"{wj}.jerk", positive=True))
    if len(set(names)) != N_JOINTS:
        raise _fail(f"{w}.joints", "joint names must be unique", names)

    masses, coms, inertias, caps = [], [], [], []
    for i, ln in enumerate(links):
        wl = f"{w}.links[{i}]"
        _obj(ln, wl, ("name", "inertial"), ("capsules",))
        lname = _str(ln["name"], f"{wl}.name")
        m, c, t = _inertial(ln["inertial"], f"{wl}.inertial")
        masses.append(m)
        coms.append(c)
        inertias.append(t)
        caps += _capsules(ln.get("capsules", []), f"{wl}.capsules", i, lname)
    base_inertial: dict[str, Any] = {}
    if "base" in data:
        b = _obj(data["base"], f"{w}.base", ("name",), ("inertial", "capsules"))
        if "inertial" in b:
            m, c, t = _inertial(b["inertial"], f"{w}.base.inertial")
            base_inertial = {"mass": m, "com": c, "inertia": t}
        caps = _capsules(b.get("capsules", []), f"{w}.base.capsules", -1, _str(b["name"], f"{w}.base.name")) + caps

    cl = data.get("coupled_limits", [])
    if not isinstance(cl, list):
        raise _fail(f"{w}.coupled_limits", "must be a list", cl)
    cnames, ccoef, clo, chi = [], [], [], []
    for k, c in enumerate(cl):
        wc = f"{w}.coupled_limits[{k}]"
        _obj(c, wc, ("coefficients", "lower", "upper"), ("name", "note"))
        cnames.append(_str(c.get("name", f"c{k}"), f"{wc}.name"))
        ccoef.append(_vec(c["coefficients"], f"{wc}.coefficients", N_JOINTS))
        clo.append(_num(c["lower"], f"{wc}.lower"))
        chi.append(_num(c["upper"], f"{wc}.upper"))
        if not clo[-1] < chi[-1]:
            raise RobotModelError(f"{wc}: lower = {clo[-1]:g} must be < upper = {chi[-1]:g}")

    fl = _obj(data["flange"], f"{w}.flange", ("origin",), ("parent", "note"))
    flange = _origin(fl["origin"], f"{w}.flange.origin")
    fanuc_flange = np.eye(4)
    if "fanuc_flange" in data:
        ff = _obj(data["fanuc_flange"], f"{w}.fanuc_flange", ("rpy",), ("note",))
        fanuc_flange = transform([0.0, 0.0, 0.0], _vec(ff["rpy"], f"{w}.fanuc_flange.rpy"))

    fr = _obj(data["frames"], f"{w}.frames", ("default",), tuple(k for k in data["frames"] if k != "default")
              if isinstance(data["frames"], dict) else ())
    frames: dict[str, np.ndarray] = {}
    for k, v in fr.items():
        if k == "default" or str(k).startswith("x-"):
            continue
        _obj(v, f"{w}.frames.{k}", ("xyz",), ("rpy", "note"))
        # the file gives the pose of the planning frame in base_link; store its inverse
        t = _origin({"xyz": v["xyz"], "rpy": v.get("rpy", [0.0, 0.0, 0.0])}, f"{w}.frames.{k}")
        frames[k] = _ro(np.linalg.inv(t))
    default = _str(fr["default"], f"{w}.frames.default")
    if default not in frames:
        raise RobotModelError(f"{w}.frames.default: unknown frame '{default}'{did_you_mean(default, frames)}; "
                              f"defined: {', '.join(sorted(frames))}")

    chain = Chain(origins=np.array(origins), axes=np.array(axes), masses=np.array(masses), coms=np.array(coms),
                  inertias=np.array(inertias), flange=flange, base=frames[default],
                  gravity=np.array([0.0, 0.0, -9.81]))
    capsules = Capsules(names=tuple(c[0] for c in caps), link=[c[1] for c in caps],
                        p0=np.array([c[2] for c in caps]).reshape(-1, 3),
                        p1=np.array([c[3] for c in caps]).reshape(-1, 3), radius=np.array([c[4] for c in caps]))
    opw = None
    if "opw" in data:
        from .opw import OPWParameters  # the solver module imports this one

        opw = OPWParameters.from_dict(data["opw"], f"{w}.opw")
    sources = data.get("sources", {})
    if not isinstance(sources, dict):
        raise _fail(f"{w}.sources", "must be an object of strings", sources)
    return RobotModel(
        name=name, description=_str(data.get("description", ""), f"{w}.description"), joint_names=tuple(names),
        lower=_ro(lo), upper=_ro(hi), coupled=_ro(np.array(ccoef).reshape(-1, N_JOINTS)),
        coupled_lower=_ro(clo), coupled_upper=_ro(chi), coupled_names=tuple(cnames), velocity=_ro(vel),
        acceleration=_ro(acc), jerk=_ro(jerk), chain=chain, capsules=capsules, frames=frames, default_frame=default,
        fanuc_flange=_ro(fanuc_flange), base_inertial=base_inertial, sources={str(k): str(v) for k, v in sources.items()},
        source=source, joint_map=FANUC_JOINT_MAP, link_names=(data["base"]["name"] if "base" in data else "base_link",)
        + tuple(str(ln["name"]) for ln in links), opw=opw,
        allowed_pairs=frozenset((i, i + 1) for i in range(N_JOINTS)))  # adjacent: base-J1, J1-J2, ...


def bundled_robots() -> list[str]:
    """Names of the robot models shipped inside the package."""
    d = resources.files("armplan") / "models"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".json"))


_CACHE: dict[str, RobotModel] = {}


def load_robot(name_or_path: str | Path | RobotModel | None = None) -> RobotModel:
    """Load a robot model: a bundled name (see :func:`bundled_robots`), a path to a JSON file, or a model.

    ``None`` gives the default model (``fanuc_r2000ic_165f``). Bundled models are cached (models are
    immutable).

    Raises
    ------
    RobotModelError
        for an unreadable file, invalid JSON or an invalid field (the message names the field).
    UnknownNameError
        for an unknown bundled name.
    """
    if isinstance(name_or_path, RobotModel):
        return name_or_path
    s = DEFAULT_ROBOT if name_or_path is None else str(name_or_path)
    p = Path(s)
    if not p.exists() and "/" not in s and not s.endswith(".json"):
        if s in _CACHE:
            return _CACHE[s]
        names = bundled_robots()
        if s not in names:
            raise unknown("robot", s, names)
        text = (resources.files("armplan") / "models" / f"{s}.json").read_text()
        _CACHE[s] = _parse(text, f"bundled:{s}")
        return _CACHE[s]
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RobotModelError(f"robot '{s}': file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise RobotModelError(f"robot '{s}': cannot read file ({e.__class__.__name__}: {e})") from None
    return _parse(text, s)


def _parse(text: str, source: str) -> RobotModel:
    return robot_from_dict(V.loads_json(RobotModelError, text, f"robot '{source}'"), source)
