"""Blended joint paths: the checked joint polyline with smooth corners, each corner checked again.

The time-optimal timing (:mod:`armplan.trajectory.topp`) needs a geometric path ``q(s)`` that is
C2 in its parameter ``s`` (a jump in ``q''`` would be a jump in joint acceleration, i.e. infinite
jerk, at any speed above zero). The planner's joint polyline is only C0, so each interior corner
``w_k`` is replaced by a quintic blend from ``A = w_k - d e_in`` to ``B = w_k + d e_out`` (unit
directions of the two chords, ``d`` at most ``blend`` x the shorter chord), with matched tangent
and zero second derivative at both ends (C2 joins with the straight parts), over a parameter
length ``2 d`` (exactly the chord when the corner is straight).

Units: joint values in rad (FANUC convention for armplan paths); ``s`` is in rad too (the
Euclidean length of joint motion along the straight parts).

Why each corner is checked: a blend leaves the straight chords the planner checked. Every blend is
sampled so that no joint moves more than ``CHECK_STEP`` rad between samples and handed to the
caller's ``check(q_samples) -> bool`` (e.g. ``problem.validate_joint_path``, which checks the
straight joint motions between the samples continuously, joint limits included). Between two
samples the curve leaves their chord by at most ``max|q''| step^2 / 8`` (about 1e-4 rad for the
tightest blend used, well inside any clearance margin). A blend that fails is halved up to
``HALVINGS`` times; then the path stops at that waypoint (``corner = "stop"``): the motion there
runs along the checked chords and comes to rest. Corners that turn by more than 120 deg are
always stops. Without ``check`` only the joint limits are checked.

Containment: the blend is ``w + f(sigma) (-e_in) + g(sigma) e_out`` with the same scalar functions for
every turn angle, ``f, g`` in ``[0, d]``, so it lies in the parallelogram ``{w - u a + v b : u, v in
[0, d / min(|a|, |b|)]}`` of the two chords ``a = w - w_prev``, ``b = w_next - w`` (checked numerically in
the tests). A corner whose parallelogram with ``lam >= blend`` is proven free (the execution's ``CNT``
proof, :mod:`armplan.trajectory.blend`) is therefore free along this blend too.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from .quintic import _check_waypoints, _deriv, _polyval

__all__ = ["PathPiece", "BlendedPath", "blend_path", "chord_check", "DEFAULT_BLEND", "CHECK_STEP", "HALVINGS"]

DEFAULT_BLEND = 0.5   #: fraction of the shorter adjacent chord a corner blend may use on each side
MAX_TURN_COS = -0.5   #: corners turning by more than 120 deg (cos below this) are stops
CHECK_STEP = 0.005    #: rad, largest joint step between blend samples handed to ``check``
HALVINGS = 3          #: blend-size halvings before a failing corner becomes a stop
_EPS_LEN = 1e-9


@dataclass(frozen=True)
class PathPiece:
    """One rest-to-rest part of a blended path: piecewise polynomials in ``s``.

    breaks : (n+1,) rad, segment boundaries (``breaks[0] = 0``)
    coeffs : (n, 6, J) power-basis coefficients of each segment in ``s - breaks[k]``
    kinds : ``"line"`` or ``"blend"`` per segment
    """

    breaks: np.ndarray
    coeffs: np.ndarray = field(repr=False)
    kinds: tuple[str, ...] = ()

    @property
    def length(self) -> float:
        """Parameter length (rad)."""
        return float(self.breaks[-1])

    def segment(self, s: np.ndarray) -> np.ndarray:
        """Index of the segment holding each ``s`` (clamped)."""
        return np.clip(np.searchsorted(self.breaks, s, side="right") - 1, 0, len(self.coeffs) - 1)

    def eval(self, s: Any, order: int = 0, seg: np.ndarray | None = None) -> np.ndarray:
        """``d^order q / ds^order`` at ``s`` ``(K,) -> (K, J)``; ``seg`` forces the segment (one-sided values)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        k = self.segment(s) if seg is None else np.asarray(seg)
        c = self.coeffs[k]
        return _polyval(_deriv(c, order), s - self.breaks[k]) if order < 6 else np.zeros((len(s), c.shape[-1]))


@dataclass(frozen=True)
class BlendedPath:
    """A joint path made of rest-to-rest :class:`PathPiece` s (see the module docstring).

    waypoints : (m+1, J) the input waypoints (consecutive duplicates removed)
    corner : per interior waypoint ``"blend"``, ``"straight"`` (collinear, no deviation) or ``"stop"``
    blend_size : (m-1,) rad, the ``d`` used at each corner (0 for stops)
    waypoint_piece, waypoint_s : where each waypoint (or its blend middle) lies on the path
    checks : number of ``check`` calls made
    """

    pieces: tuple[PathPiece, ...]
    waypoints: np.ndarray = field(repr=False)
    corner: tuple[str, ...] = ()
    blend_size: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    waypoint_piece: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    waypoint_s: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    checks: int = 0

    @property
    def stops(self) -> np.ndarray:
        """Boolean per waypoint: the motion is at rest there (ends and stop corners)."""
        return np.array([True] + [c == "stop" for c in self.corner] + [True])

    def max_deviation(self, n: int = 64) -> float:
        """Largest distance (rad, Euclidean) of the blended path from the polyline corner it replaces."""
        dev = 0.0
        for p in self.pieces:
            for k, kind in enumerate(p.kinds):
                if kind != "blend":
                    continue
                s = np.linspace(p.breaks[k], p.breaks[k + 1], n)
                q = p.eval(s, 0, np.full(n, k))
                a, b = q[0], q[-1]
                w = self.waypoints[np.argmin(np.linalg.norm(self.waypoints - 0.5 * (a + b), axis=1))]
                # distance to the two chords a-w, w-b
                d1 = _seg_dist(q, a, w)
                d2 = _seg_dist(q, w, b)
                dev = max(dev, float(np.minimum(d1, d2).max()))
        return dev


def _seg_dist(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    t = np.clip(((q - a) @ d) / max(float(d @ d), 1e-300), 0.0, 1.0)
    return np.linalg.norm(q - (a + t[:, None] * d), axis=1)


def _line(p0: np.ndarray, p1: np.ndarray) -> tuple[float, np.ndarray]:
    L = float(np.linalg.norm(p1 - p0))
    c = np.zeros((6, len(p0)))
    c[0], c[1] = p0, (p1 - p0) / L
    return L, c


def _blend(A: np.ndarray, ea: np.ndarray, B: np.ndarray, eb: np.ndarray, H: float) -> np.ndarray:
    """Quintic with p(0)=A, p'(0)=ea, p''(0)=0, p(H)=B, p'(H)=eb, p''(H)=0 (power basis, (6, J))."""
    M = np.array([[H ** 3, H ** 4, H ** 5], [3 * H ** 2, 4 * H ** 3, 5 * H ** 4], [6 * H, 12 * H ** 2, 20 * H ** 3]])
    rhs = np.stack([B - A - ea * H, eb - ea, np.zeros_like(A)])
    c = np.zeros((6, len(A)))
    c[0], c[1] = A, ea
    c[3:] = np.linalg.solve(M, rhs)
    return c


def _blend_samples(c: np.ndarray, H: float) -> np.ndarray:
    n = 3
    for _ in range(8):  # refine until no joint steps more than CHECK_STEP
        q = _polyval(c[None], np.linspace(0.0, H, n))
        if np.abs(np.diff(q, axis=0)).max() <= CHECK_STEP:
            return q
        n = 2 * n - 1
    return q


def chord_check(problem: Any) -> Callable[[np.ndarray], bool]:
    """``check(q_samples) -> bool`` for an arm problem: joint limits at every sample and the rigorous
    continuous whole-arm check (``problem.motion``) of every straight joint motion between samples.
    Unlike ``problem.validate_joint_path`` it does not ask the samples to start and end at the world's
    start and goal, so it checks any stretch of motion (a blend)."""
    def check(q: np.ndarray) -> bool:
        q = np.asarray(q, dtype=float)
        if not problem.robot.within_limits(q).all():
            return False
        return all(bool(problem.motion(a, b)[0]) for a, b in zip(q[:-1], q[1:]))

    return check


def blend_path(
    waypoints: Any,
    *,
    check: Callable[[np.ndarray], bool] | None = None,
    blend: Any = DEFAULT_BLEND,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> BlendedPath:
    """Blend the corners of a checked joint polyline (see the module docstring).

    Parameters
    ----------
    waypoints : (m+1, J) joint path (rad) whose straight joint motions were checked
    check : ``(K, J) joint samples -> bool`` (True = the polyline through them is valid)
    blend : in [0, 0.5], corner size as a fraction of the shorter adjacent chord; 0 = stop at
        every waypoint (the stop-at-waypoint motion along the checked chords); or one value per
        waypoint (m+1,) (the ends are ignored), e.g. ``CNT / 200`` of corners proven free
    lower, upper : (J,) joint limits applied to blends when ``check`` is None

    Returns
    -------
    BlendedPath
    """
    Q = _check_waypoints(waypoints)
    bl = np.broadcast_to(np.asarray(blend, dtype=float), (len(Q),)) if np.ndim(blend) in (0, 1) else None
    if bl is None or bl.shape != (len(Q),) or not np.all(np.isfinite(bl)) or np.any((bl < 0) | (bl > 0.5)):
        raise InputError(f"blend: must be a number or one number per waypoint, each in [0, 0.5], got {blend!r}")
    keep = np.concatenate([[True], np.linalg.norm(np.diff(Q, axis=0), axis=1) > _EPS_LEN])
    Q = Q[keep]
    # a repeated waypoint keeps the smallest blend of its copies
    grp = np.cumsum(keep) - 1
    bl = np.array([bl[grp == g].min() for g in range(len(Q))])
    if len(Q) < 2:
        raise InputError("waypoints: the path has no motion (all waypoints coincide)")
    m = len(Q) - 1
    dQ = np.diff(Q, axis=0)
    L = np.linalg.norm(dQ, axis=1)
    E = dQ / L[:, None]
    corner = ["stop"] * (m - 1)
    size = np.zeros(max(m - 1, 0))
    coeffs: dict[int, np.ndarray] = {}
    checks = 0
    for i in range(1, m):
        ea, eb = E[i - 1], E[i]
        cos = float(ea @ eb)
        if bl[i] == 0.0 or cos < MAX_TURN_COS:
            continue
        d = bl[i] * min(L[i - 1], L[i])
        if cos > 1.0 - 1e-12:  # collinear: the blend is the chord itself, nothing to check
            corner[i - 1], size[i - 1] = "straight", d
            coeffs[i] = _blend(Q[i] - d * ea, ea, Q[i] + d * eb, eb, 2 * d)
            continue
        for _ in range(HALVINGS + 1):
            c = _blend(Q[i] - d * ea, ea, Q[i] + d * eb, eb, 2 * d)
            qs = _blend_samples(c, 2 * d)
            if check is not None:
                checks += 1
                ok = bool(check(qs))
            else:
                ok = bool((lower is None or np.all(qs >= lower)) and (upper is None or np.all(qs <= upper)))
            if ok:
                corner[i - 1], size[i - 1] = "blend", d
                coeffs[i] = c
                break
            d *= 0.5
    pieces: list[PathPiece] = []
    wp_piece = np.zeros(m + 1, dtype=int)
    wp_s = np.zeros(m + 1)
    breaks, cs, kinds = [0.0], [], []

    def close() -> None:
        pieces.append(PathPiece(np.array(breaks), np.array(cs), tuple(kinds)))

    for i in range(m):
        d0 = size[i - 1] if i >= 1 and corner[i - 1] != "stop" else 0.0
        d1 = size[i] if i < m - 1 and corner[i] != "stop" else 0.0
        p0, p1 = Q[i] + d0 * E[i], Q[i + 1] - d1 * E[i]
        if np.linalg.norm(p1 - p0) > _EPS_LEN:
            Ls, c = _line(p0, p1)
            breaks.append(breaks[-1] + Ls)
            cs.append(c)
            kinds.append("line")
        if i < m - 1 and corner[i] != "stop":
            wp_piece[i + 1], wp_s[i + 1] = len(pieces), breaks[-1] + d1
            breaks.append(breaks[-1] + 2 * d1)
            cs.append(coeffs[i + 1])
            kinds.append("blend")
        else:
            wp_piece[i + 1], wp_s[i + 1] = len(pieces), breaks[-1]
            close()
            breaks, cs, kinds = [0.0], [], []
    return BlendedPath(tuple(pieces), Q, tuple(corner), size, wp_piece, wp_s, checks)
