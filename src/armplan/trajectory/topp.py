"""Time-optimal, jerk-limited timing of a blended joint path, with actuator torques (RNEA + payload).

Units: SI (rad, s, N m), joint values in FANUC convention for armplan paths. See ``docs/trajectory.md``.

Method
------
1. **Geometric path.** :func:`~armplan.trajectory.path.blend_path` turns the checked joint
   polyline into rest-to-rest pieces ``q(s)``, C2 in ``s``, each blended corner checked by the
   caller's ``check`` (a failing blend becomes a stop at that waypoint).
2. **Phase-plane profile.** Along each piece the motion is ``s(t)``; with ``x = sdot^2`` and
   ``u = sddot``::

       qd   = q' sdot                     qdd = q' u + q'' x
       jerk = sdot (q''' x + 3 q'' u + q' du/ds)
       tau  = a(s) u + b(s) x + g(s) + friction      (a, b, g from three RNEA calls per node)

   ``u`` is piecewise linear in ``s`` on a grid (so ``x`` is piecewise quadratic and ``sddot``
   continuous: finite jerk). Velocity, acceleration and torque constraints are linear in
   ``(x, u)`` (the TOPP-RA constraint set, with the payload in the RNEA terms and friction taken
   at its worst value); the jerk constraint is linearised by freezing ``sdot = sqrt(xbar)``. A
   sequence of solves, the first without jerk (``xbar`` = that profile), then with ``x <= rho
   xbar`` and the jerk limit divided by ``sqrt(rho)``, which makes every iterate jerk-feasible at
   the nodes (``sqrt(x) <= sqrt(rho xbar)``); the fastest iterate is kept. Each solve is, by
   default (``method="reachability"``), one O(N) compiled pass (:mod:`armplan.trajectory._reach`:
   backward controllable sets as 2-D polygons in ``(x, u)``, then a greedy forward pass that keeps
   the true jerk at its actual speed), run from both ends of the piece, the faster kept; with
   ``method="lp"`` it is a sparse LP (HiGHS) minimising ``sum ds / sqrt(x)`` (the convex
   ``1/sqrt(x)`` outer-approximated by ``N_CUTS`` tangents per node), the session-3 solver.
3. **Rest.** A profile in ``s`` cannot leave ``sdot = 0`` with bounded jerk and ``sddot = 0``
   (``x`` grows like ``s^(4/3)``), so each piece starts and ends with an exact constant-jerk
   ramp in time, ``s = j t^3 / 6``, joined to the grid profile with matching ``x`` and ``u``.
4. **Exact motion.** On each grid interval ``sddot = u_i + k_i (s - s_i)`` is a linear ODE;
   its closed form (cosh/sinh, cos/sin or polynomial) gives ``s, sdot, sddot, sdddot`` at any
   time, and the interval durations are its Newton-solved crossing times. Nothing is
   interpolated after the fact.
5. **Guarantee between samples (verified dense check with a margin).** The LP aims at
   ``1 - headroom`` (default 1 %) of every limit. The finished piece is then evaluated at 8
   points in every grid interval, its ends and both ramps, with RNEA torques. Velocity and
   acceleration between samples are bounded rigorously by ``sample max + (next-derivative limit)
   x h/2`` (``h`` the largest sample spacing); jerk and torque by the sample max plus half the
   largest change between neighbouring samples. If any bound exceeds its limit the piece is
   stretched uniformly in time (``qd/k``, ``qdd/k^2``, ``jerk/k^3``; torque re-evaluated) by
   the smallest ``k`` that restores it. The result's ``verification`` holds the final ratios.
   A torque limit broken by gravity alone cannot be cured by slowing down and is reported.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from ..errors import InputError
from ..params import Param
from .limits import check_limit_vector, model_limits
from .path import DEFAULT_BLEND, BlendedPath, PathPiece, blend_path
from .quintic import JointTrajectory

__all__ = ["TimeOptimalTrajectory", "time_optimal_trajectory", "time_optimal_timing", "time_optimal_lp_timing",
           "TimedPath", "TorqueModel", "DEFAULT_HEADROOM", "PieceProfile", "path_time_optimal", "concatenate",
           "METHOD", "METHODS"]

GRID_STEP = 0.04          #: rad of s, default phase-plane grid spacing (0.02 gives durations 0-1 % shorter, 2x slower)
DEFAULT_HEADROOM = 0.01   #: fraction of every limit kept free for the between-sample bound
RAMP_FRACTION = 0.6       #: rest ramps end at this fraction of the path acceleration limit
RHOS = (1.0, 1.5, 1.2, 1.1)  #: growth allowed per jerk iteration (see module docstring)
BLEND_NODES = 16          #: fewest grid intervals on each blend
MIN_INTERVALS = 40        #: fewest phase-plane grid intervals per piece
SUBSAMPLES = 8            #: verification points per grid interval
_X_CAP = 1e4              #: cap on sdot^2 where the path barely moves (rad^2/s^2 of s)
N_CUTS = 6                #: tangent cuts of 1/sqrt(x) per node (at xmax * 8^-j) in the time objective
COARSE_STEP = 0.12        #: rad of s, grid of the first (coarse) jerk iterations; 0 = single resolution
COARSE_MIN_INTERVALS = 16 #: fewest intervals of the coarse grid
COARSE_RHOS = RHOS        #: jerk iterations on the coarse grid
FINE_CUTS = (3, 1.6)      #: tangent cuts (count, ratio) on the fine grid, where x stays near the coarse answer
FINE_RHOS = (1.1,)        #: jerk iterations on the fine grid after the coarse ones
REACH_RHOS = RHOS         #: jerk iterations of the reachability method (one O(N) pass each)
REACH_FINE_RHOS = (1.2, 1.1)  #: its fine-grid iterations after the coarse route
REACH_ROUTES = ("fine",)  #: iteration routes of the reachability method; the fastest result is kept
REACH_BOTH_WAYS = True    #: the reachability pass runs from both ends and keeps the faster profile
REACH_EXACT = True        #: its forward pass keeps the true jerk at the actual speed (not the frozen rows)
METHODS = ("reachability", "lp")  #: how the profile is solved (see :data:`METHOD`)
METHOD = Param("method", "reachability", "str", "phase-plane solver: 'reachability' (O(N) compiled backward/"
               "forward pass, numba) or 'lp' (the session-3 HiGHS LPs, kept for comparison)", choices=METHODS)
CUT_RATIO = 8.0           #: ratio between consecutive tangent points


@dataclass(frozen=True)
class TorqueModel:
    """Actuator torque limits and the dynamics used in them (FANUC joints, N m).

    chain : the model's kinematic/inertial :class:`~armplan.robot.model.Chain`
    tau_max : (6,) N m peak torque limits; payload : kg at the flange, a ``Payload`` or None;
    friction : ``Friction`` or None
    """

    chain: Any
    tau_max: np.ndarray
    payload: Any = 165.0
    friction: Any = None

    def torques(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """RNEA torques about the FANUC joints, payload and friction included, ``(K, 6)``."""
        from ..robot.dynamics import rnea_fanuc

        return rnea_fanuc(self.chain, q, qd, qdd, payload=self.payload or None, friction=self.friction)

    def rigid(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        from ..robot.dynamics import rnea_fanuc

        return rnea_fanuc(self.chain, q, qd, qdd, payload=self.payload or None, friction=None)

    def friction_max(self, vel: np.ndarray) -> np.ndarray:
        """Largest friction magnitude (N m) up to the joint speeds ``vel``."""
        if self.friction is None:
            return np.zeros_like(vel)
        return np.asarray(self.friction.coulomb, float) + np.asarray(self.friction.viscous, float) * vel


# ----------------------------------------------------------------------------- exact interval motion

def _motion(u: np.ndarray, k: np.ndarray, v: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, ...]:
    """``e, e', e'', e'''`` of ``e'' = u + k e``, ``e(0) = 0``, ``e'(0) = v`` at times ``tau`` (elementwise)."""
    z = k * tau * tau
    small = np.abs(z) < 1e-3
    with np.errstate(all="ignore"):
        w = np.sqrt(np.abs(k))
        wt = w * tau
        ch = np.where(k > 0, np.cosh(wt), np.cos(wt))
        S = np.where(k > 0, np.sinh(wt), np.sin(wt)) / np.where(w > 0, w, 1.0)
        C = (ch - 1.0) / np.where(k != 0, k, 1.0)
    t2 = tau * tau
    S = np.where(small, tau * (1 + z / 6 + z * z / 120), S)
    ch = np.where(small, 1 + z / 2 + z * z / 24, ch)
    C = np.where(small, t2 * (0.5 + z / 24 + z * z / 720), C)
    e = u * C + v * S
    e1 = u * S + v * ch
    e2 = u + k * e
    return e, e1, e2, k * e1


def _crossing_times(u: np.ndarray, k: np.ndarray, x0: np.ndarray, x1: np.ndarray, ds: np.ndarray) -> np.ndarray:
    """Time to cover ``ds`` on each interval (Newton on the closed form, trapezoid start)."""
    v0, v1 = np.sqrt(x0), np.sqrt(x1)
    tau = 2 * ds / np.maximum(v0 + v1, 1e-300)
    for _ in range(30):
        e, e1, _, _ = _motion(u, k, v0, tau)
        step = (e - ds) / np.maximum(e1, 1e-12)
        tau = np.maximum(tau - step, 0.5 * tau)
        if np.all(np.abs(step) <= 1e-13 * np.maximum(tau, 1e-9)):
            break
    return tau


# ----------------------------------------------------------------------------- one piece

@dataclass(frozen=True)
class PieceProfile:
    """Timing of one :class:`PathPiece`: rest ramps + grid profile, stretched by ``scale``.

    s, x, u : (N+1,) grid nodes, ``sdot^2`` and ``sddot`` there (unscaled); k : (N,) ``du/ds``
    tau : (N+1,) unscaled node times (after the start ramp); j0, t0 / j1, t1 : start / end ramp
    jerk (rad/s^3 of s) and duration; scale : uniform time stretch (>= 1)
    """

    s: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    u: np.ndarray = field(repr=False)
    k: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    j0: float = 0.0
    t0: float = 0.0
    j1: float = 0.0
    t1: float = 0.0
    length: float = 0.0
    scale: float = 1.0

    @property
    def raw_duration(self) -> float:
        return float(self.tau[-1] + self.t1)

    @property
    def duration(self) -> float:
        """Duration (s) of this piece."""
        return self.raw_duration * self.scale

    def phase(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """``s, sdot, sddot, sdddot`` at piece times ``t`` (s, clamped), scaling applied."""
        c = self.scale
        tr = np.clip(np.asarray(t, dtype=float) / c, 0.0, self.raw_duration)
        s = np.empty_like(tr)
        v = np.empty_like(tr)
        a = np.empty_like(tr)
        j = np.empty_like(tr)
        r0 = tr <= self.t0
        r1 = tr >= self.tau[-1]
        mid = ~r0 & ~r1
        t = tr[r0]
        s[r0], v[r0], a[r0], j[r0] = self.j0 * t ** 3 / 6, self.j0 * t ** 2 / 2, self.j0 * t, self.j0
        t = self.raw_duration - tr[r1]
        s[r1], v[r1], a[r1], j[r1] = (self.length - self.j1 * t ** 3 / 6, self.j1 * t ** 2 / 2, -self.j1 * t,
                                      np.full(t.shape, self.j1))
        if mid.any():
            i = np.clip(np.searchsorted(self.tau, tr[mid], side="right") - 1, 0, len(self.k) - 1)
            e, e1, e2, e3 = _motion(self.u[i], self.k[i], np.sqrt(self.x[i]), tr[mid] - self.tau[i])
            s[mid], v[mid], a[mid], j[mid] = self.s[i] + e, e1, e2, e3
        return s, v / c, a / c ** 2, j / c ** 3

    def with_scale(self, scale: float) -> "PieceProfile":
        from dataclasses import replace

        return replace(self, scale=float(scale))

    def check_times(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Verification times (scaled) at most ``h`` apart, and a smooth-run id per time.

        Each grid interval and each ramp is one run, sampled at both (one-sided) ends and inside.
        """
        c = self.scale
        spans = np.concatenate([[0.0], self.tau, [self.tau[-1] + self.t1]])  # run boundaries, unscaled
        d = np.diff(spans) * c
        n = np.clip(np.ceil(d / h).astype(int), SUBSAMPLES, 4000)
        run = np.repeat(np.arange(len(d)), n + 1)
        start = np.repeat(np.concatenate([[0], np.cumsum(n + 1)[:-1]]), n + 1)
        f = (np.arange(run.size) - start) / np.repeat(n, n + 1)
        f = np.clip(f, 1e-7, 1.0 - 1e-7)  # one-sided ends: jerk may jump at nodes
        return (spans[run] + f * np.diff(spans)[run]) * c, run

def _rest_torque_accel(piece: PathPiece, s: float, seg: int, tm: TorqueModel, lim: dict, alpha: float,
                       sign: float) -> float:
    """Largest path acceleration ``|sddot|`` (sign ``sign``) at rest at ``s`` within the LP's torque rows."""
    q = piece.eval([s], 0, [seg])
    q1 = piece.eval([s], 1, [seg])
    z = np.zeros_like(q)
    g = tm.rigid(q, z, z)[0]
    a = (tm.rigid(q, z, q1)[0] - g) * sign
    F = tm.friction_max(lim["vel"])
    hi = tm.tau_max * alpha - F - g
    lo = -tm.tau_max * alpha + F - g
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.where(a > 1e-12, hi / a, np.where(a < -1e-12, lo / a, np.inf))
    return float(max(np.min(m), 1e-6))


def _ramp(q1: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray, length: float,
          alpha: float, straight: float, a_cap: float = np.inf, fraction: float = 0.6) -> tuple[float, float]:
    """Constant path jerk and duration of a rest ramp along direction ``q1 = q'(end)``.

    ``straight`` is the length of the straight chord at that end: on it the joint jerk is exactly
    ``q1 * j``; a ramp reaching into a blend keeps 20 % for the curvature terms. ``a_cap`` is the
    torque-limited path acceleration at rest there.
    """
    a1 = np.abs(q1)
    nz = a1 > 1e-12
    js = alpha * float((jmax[nz] / a1[nz]).min())
    as_ = min(alpha * float((amax[nz] / a1[nz]).min()), a_cap)
    t = fraction * as_ / js
    # the shortest rest-to-rest motion of jerk j over ``length`` has four phases of (length / 2j)^(1/3):
    # half of that keeps the rest of the piece reachable
    t = min(t, 0.5 * (length / (2 * js)) ** (1 / 3))
    if js * t ** 3 / 6 > straight:
        js *= 0.8
        t = min(fraction * as_ / js, 0.5 * (length / (2 * js)) ** (1 / 3))
    return js, t


class _Rows(NamedTuple):
    """The linear rows of one piece's grid (shared by both methods): node rows ``lo <= cx x + cu u <= hi``
    (``(n1, J)`` each, acceleration then torque; ``keep`` says which are rows at all), ``x <= xmax``, and
    the one-sided path derivatives at both ends of every interval for the jerk rows."""

    ds: np.ndarray
    xmax: np.ndarray
    umax: np.ndarray
    node: tuple[tuple[np.ndarray, ...], ...]
    ends: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    jerk_keep: tuple[np.ndarray, np.ndarray]
    jmax: np.ndarray


def _path_rows(piece: PathPiece, s: np.ndarray, lim: dict, tm: TorqueModel | None, alpha: float) -> _Rows:
    n1 = len(s)
    vmax, amax, jmax = lim["vel"] * alpha, lim["acc"] * alpha, lim["jerk"] * alpha
    q0 = piece.eval(s, 0)
    q1 = piece.eval(s, 1)
    q2 = piece.eval(s, 2)
    J = q0.shape[1]
    # one-sided third derivatives: the interval's own segment at both of its ends
    seg = piece.segment(0.5 * (s[:-1] + s[1:]))
    q3L = piece.eval(s[:-1], 3, seg)
    q3R = piece.eval(s[1:], 3, seg)
    q1L, q1R = piece.eval(s[:-1], 1, seg), piece.eval(s[1:], 1, seg)
    q2L, q2R = piece.eval(s[:-1], 2, seg), piece.eval(s[1:], 2, seg)

    xmax = np.min((vmax / np.maximum(np.abs(q1), 1e-6)) ** 2, axis=1)
    xmax = np.minimum(xmax, _X_CAP)
    # |u| bound the acceleration rows imply (the tightest joint's row is always kept)
    umax = np.min((amax + np.abs(q2) * xmax[:, None]) / np.maximum(np.abs(q1), 1e-9), axis=1)
    full = (n1, J)
    node = [(q2, q1, np.broadcast_to(-amax, full), np.broadcast_to(amax, full), _tightest(q1, q2, amax))]
    if tm is not None:
        z = np.zeros_like(q1)
        g = tm.rigid(q0, z, z)
        a_ = tm.rigid(q0, z, q1) - g
        b_ = tm.rigid(q0, q1, q2) - g
        F = tm.friction_max(lim["vel"])
        tmax = tm.tau_max * alpha
        sgn = np.sign(np.where(np.abs(q1) > 1e-9, q1, 0.0))
        hi = tmax - F * (sgn >= 0) - g
        lo = -tmax + F * (sgn <= 0) - g
        # gravity alone beyond the limit cannot be helped by timing: keep the LP feasible, report later
        hi = np.maximum(hi, 1e-6)
        lo = np.minimum(lo, -1e-6)
        # rows that cannot bind inside the velocity and acceleration limits are left out (speed)
        reach = np.abs(a_) * umax[:, None] + np.abs(b_) * xmax[:, None]
        node.append((b_, a_, lo, hi, reach > np.minimum(hi, -lo)))
    jerk_keep = (_tightest(q1L, q2L, jmax, q3L), _tightest(q1R, q2R, jmax, q3R))
    return _Rows(np.diff(s), xmax, umax, tuple(node), ((q1L, q2L, q3L), (q1R, q2R, q3R)), jerk_keep, jmax)


def _lp_profile(piece: PathPiece, s: np.ndarray, lim: dict, tm: TorqueModel | None, alpha: float,
                xa: float, ua: float, xb: float, ub: float, xbar0: np.ndarray | None = None,
                rhos: tuple[float, ...] = RHOS) -> tuple[np.ndarray, np.ndarray] | None:
    """Sequential LPs of the module docstring on the grid ``s``; returns ``(x, u)`` or None.

    ``xbar0`` (on ``s``) replaces the first, jerk-free LP as the linearisation point (a coarser
    grid's answer); ``rhos`` are the growth factors of the jerk iterations."""
    n1 = len(s)
    N = n1 - 1
    rw = _path_rows(piece, s, lim, tm, alpha)
    ds, xmax, jmax, jerk_keep = rw.ds, rw.xmax, rw.jmax, rw.jerk_keep
    (q1L, q2L, q3L), (q1R, q2R, q3R) = rw.ends
    J = q1L.shape[1]
    nodes = np.arange(n1)
    X, U = nodes, n1 + nodes  # variable indices

    rows, cols, vals, lo_, hi_ = [], [], [], [], []
    r = 0

    def add(cx: np.ndarray, cu: np.ndarray, lo: np.ndarray, hi: np.ndarray, keep: np.ndarray | None = None) -> None:
        nonlocal r
        # cx, cu: (n1, J) coefficients of x_i and u_i in one row per (node, joint); ``keep`` drops rows
        keep = np.ones((n1, J), bool) if keep is None else np.broadcast_to(keep, (n1, J))
        k = int(keep.sum())
        idx = r + np.arange(k)
        rows.extend([idx, idx])
        cols.extend([np.broadcast_to(X[:, None], (n1, J))[keep], np.broadcast_to(U[:, None], (n1, J))[keep]])
        vals.extend([cx[keep], cu[keep]])
        lo_.append(np.broadcast_to(lo, (n1, J))[keep])
        hi_.append(np.broadcast_to(hi, (n1, J))[keep])
        r += k

    for row in rw.node:
        add(*row)
    base = (sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(r, 3 * n1)),
            np.concatenate(lo_), np.concatenate(hi_))

    # equalities x_{i+1} - x_i - ds (u_i + u_{i+1}) = 0
    i = np.arange(N)
    Aeq = sp.csr_matrix((np.concatenate([np.ones(N), -np.ones(N), -ds, -ds]),
                         (np.tile(i, 4), np.concatenate([X[i + 1], X[i], U[i], U[i + 1]]))), shape=(N, 3 * n1))
    beq = np.zeros(N)

    def jerk_rows(sq: np.ndarray, lim_j: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
        # at both ends e of interval i: sq_e (q3_e x_e + 3 q2_e u_e + q1_e (u_{i+1} - u_i) / ds)
        R, C, Vv, B = [], [], [], []
        rr = 0
        for e, (qa, qb, qc) in ((0, (q3L, q2L, q1L)), (1, (q3R, q2R, q1R))):
            node = i + e
            sqe = sq[node][:, None]
            keep = jerk_keep[e]
            nk = int(keep.sum())
            idx = np.full((N, J), -1)
            idx[keep] = rr + np.arange(nk)
            for col, val in ((X[node], sqe * qa), (U[node], sqe * 3 * qb),
                             (U[i + 1], sqe * qc / ds[:, None]), (U[i], -sqe * qc / ds[:, None])):
                R.append(idx[keep])
                C.append(np.broadcast_to(col[:, None], (N, J))[keep])
                Vv.append(val[keep])
            B.append(np.broadcast_to(lim_j, (N, J))[keep])
            rr += nk
        A = sp.csr_matrix((np.concatenate(Vv), (np.concatenate(R), np.concatenate(C))), shape=(rr, 3 * n1))
        bj = np.concatenate(B)
        return A, -bj, bj

    w = np.zeros(n1)  # node weights: half of each adjacent interval (trapezoid rule for the time)
    w[:-1] += ds / 2
    w[1:] += ds / 2
    T = 2 * n1 + nodes  # epigraph variables t_i >= 1 / sqrt(x_i) = dt/ds

    ncut, ratio = (N_CUTS, CUT_RATIO) if xbar0 is None else FINE_CUTS

    def cuts(top: np.ndarray) -> sp.csr_matrix:
        # tangents of the convex 1/sqrt(x) at top * ratio^-j, scaled by sqrt(xk): sqrt(xk) t + x / (2 xk) >= 1.5
        xk = np.maximum(top, 1e-12)[:, None] * ratio ** -np.arange(ncut)[None]  # (n1, K)
        rows = np.arange(n1 * ncut)
        R = np.concatenate([rows, rows])
        C = np.concatenate([np.repeat(T, ncut), np.repeat(X, ncut)])
        V = np.concatenate([np.sqrt(xk).ravel(), (0.5 / xk).ravel()])
        return sp.csr_matrix((V, (R, C)), shape=(n1 * ncut, 3 * n1))

    def solve(extra=None, xcap=None):
        """Minimise sum w t (the travel time, outer-approximated) subject to everything."""
        A, lo, hi = base
        ub_x = xmax if xcap is None else np.minimum(xmax, xcap)
        parts, los, his = [A, Aeq, cuts(ub_x)], [lo, beq, np.full(n1 * ncut, 1.5)], \
            [hi, beq, np.full(n1 * ncut, np.inf)]
        if extra is not None:
            parts.append(extra[0])
            los.append(extra[1])
            his.append(extra[2])
        bounds = np.zeros((3 * n1, 2))
        bounds[:n1, 1] = ub_x
        bounds[n1:2 * n1] = (-np.inf, np.inf)
        bounds[2 * n1:] = (0.0, np.inf)
        bounds[0], bounds[N], bounds[n1], bounds[n1 + N] = (xa, xa), (xb, xb), (ua, ua), (ub, ub)
        if np.any(bounds[:n1, 1] < bounds[:n1, 0] - 1e-15):
            return None
        c = np.concatenate([np.zeros(2 * n1), w / w.max()])
        A = sp.vstack(parts, format="csr")
        lo, hi = np.concatenate(los), np.concatenate(his)
        eq = lo == hi
        up, dn = np.isfinite(hi) & ~eq, np.isfinite(lo) & ~eq
        # HiGHS dual simplex: about 4x faster here than its MIP front end (scipy's milp) on the same LP
        res = linprog(c, A_ub=sp.vstack([A[up], -A[dn]], format="csr"), b_ub=np.concatenate([hi[up], -lo[dn]]),
                      A_eq=A[eq], b_eq=lo[eq], bounds=bounds, method="highs-ds")
        if res.status != 0 or res.x is None:
            return None
        return np.maximum(res.x[:n1], 0.0), res.x[n1:2 * n1]

    if xbar0 is None:
        sol = solve()
        if sol is None:
            return None
        xbar = sol[0]
    else:
        xbar = np.minimum(np.maximum(xbar0, 0.0), xmax)
        xbar[0], xbar[-1] = xa, xb
    best, best_t = None, np.inf
    for rho in rhos:
        if rho:  # conservative: jerk-feasible at the nodes by construction
            sol = solve(jerk_rows(np.sqrt(rho * xbar), jmax / np.sqrt(rho)), rho * xbar)
        else:  # plain linearisation at xbar: moves faster towards the fixed point
            sol = solve(jerk_rows(np.sqrt(xbar), jmax))
        if sol is None:
            continue
        x, u = sol
        if rho:
            tt = _profile_time(x, u, ds)
            if tt < best_t:
                best, best_t = (x, u), tt
        xbar = x
    return best


def _reach_profile(piece: PathPiece, s: np.ndarray, lim: dict, tm: TorqueModel | None, alpha: float,
                   xa: float, ua: float, xb: float, ub: float, xbar0: np.ndarray | None = None,
                   rhos: tuple[float, ...] | None = None, rows: "_Rows | None" = None
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """The LP iterations of :func:`_lp_profile` with each LP replaced by the O(N) reachability pass of
    :mod:`armplan.trajectory._reach` (same rows, same linearisation, ``xbar0`` and ``rhos`` as there);
    ``(x, u)`` or None."""
    from ._reach import reach_profile

    rw = _path_rows(piece, s, lim, tm, alpha) if rows is None else rows
    inf = np.inf
    cx = np.concatenate([r[0] for r in rw.node], axis=1)
    cu = np.concatenate([r[1] for r in rw.node], axis=1)
    keep = np.concatenate([np.broadcast_to(r[4], r[0].shape) for r in rw.node], axis=1)
    clo = np.where(keep, np.concatenate([np.broadcast_to(r[2], r[0].shape) for r in rw.node], axis=1), -inf)
    chi = np.where(keep, np.concatenate([np.broadcast_to(r[3], r[0].shape) for r in rw.node], axis=1), inf)
    (q1L, q2L, q3L), (q1R, q2R, q3R) = rw.ends
    kL, kR = rw.jerk_keep
    umax = rw.umax * (1 + 1e-9)  # the box must not cut what the acceleration rows allow

    r_ = slice(None, None, -1)
    # the same rows seen from the end (s -> L - s, time reversed: u -> -u, q1 -> -q1, q3 -> -q3, the two ends
    # of every interval swap), for the greedy pass run backwards (below)
    rev = (rw.ds[r_], cx[r_], -cu[r_], clo[r_], chi[r_], umax[r_], -q1R[r_], q2R[r_], -q3R[r_], -q1L[r_], q2L[r_],
           -q3L[r_], kR[r_], kL[r_])
    rev = tuple(np.ascontiguousarray(a) for a in rev)

    def run(xcap: np.ndarray, sq: np.ndarray | None, jl: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        # the greedy forward pass is not optimal with a 2-D state (it speeds up as early as it can and may have
        # to brake harder later); the same pass from the end makes the opposite choice; the faster is kept
        jerk = sq is not None
        sq = np.zeros(len(s)) if sq is None else sq
        xcap = np.ascontiguousarray(xcap)
        best, best_t = None, np.inf
        st, x, u = reach_profile(rw.ds, cx, cu, clo, chi, xcap, umax, jerk, sq[:-1], sq[1:],
                                 q1L, q2L, q3L, q1R, q2R, q3R, jl, kL, kR, float(xa), float(ua), float(xb), float(ub),
                                 REACH_EXACT, rw.jmax)
        if st == 0:
            best, best_t = (x, u), _rank_time(x, rw.ds)
        if REACH_BOTH_WAYS:
            d, c_x, c_u, lo_, hi_, um, a1, a2, a3, b1, b2, b3, k1, k2 = rev
            sqr = np.ascontiguousarray(sq[r_])
            st, x, u = reach_profile(d, c_x, c_u, lo_, hi_, np.ascontiguousarray(xcap[r_]), um, jerk, sqr[:-1],
                                     sqr[1:], a1, a2, a3, b1, b2, b3, jl, k1, k2, float(xb), -float(ub), float(xa),
                                     -float(ua), REACH_EXACT, rw.jmax)
            if st == 0:
                x, u = x[r_].copy(), -u[r_]
                t = _rank_time(x, rw.ds)
                if t < best_t:
                    best, best_t = (x, u), t
        return best

    seq = REACH_RHOS if rhos is None else rhos
    if xbar0 is None:
        sol = run(rw.xmax, None, rw.jmax)
        if sol is None or not seq:  # no iterations: the jerk-free profile (TOPP-RA on these rows)
            return sol
        xbar = sol[0]
    else:
        xbar = np.minimum(np.maximum(xbar0, 0.0), rw.xmax)
        xbar[0], xbar[-1] = xa, xb
    best, best_t = None, np.inf
    for rho in seq:  # conservative iterations: jerk-feasible at the nodes by construction (module docstring)
        sol = run(np.minimum(rw.xmax, rho * xbar), np.sqrt(rho * xbar), rw.jmax / np.sqrt(rho))
        if sol is None:
            continue
        x, u = sol
        tt = _rank_time(x, rw.ds)
        if tt < best_t:
            best, best_t = (x, u), tt
        xbar = x
    return best


def _tightest(q1: np.ndarray, q2: np.ndarray, lim: np.ndarray, q3: np.ndarray | None = None) -> np.ndarray:
    """Row mask ``(n, J)``: on straight stretches (``q'' = q''' = 0``) the rows ``|q1_j| y <= lim_j`` of all
    joints are parallel, and only the tightest one (largest ``|q1_j| / lim_j``) can bind; elsewhere all."""
    keep = np.ones(q1.shape, bool)
    flat = np.abs(q2).max(axis=1) < 1e-12
    if q3 is not None:
        flat &= np.abs(q3).max(axis=1) < 1e-12
    if flat.any():
        only = np.zeros((int(flat.sum()), q1.shape[1]), bool)
        only[np.arange(len(only)), np.argmax(np.abs(q1[flat]) / lim, axis=1)] = True
        keep[flat] = only
    return keep


def _rank_time(x: np.ndarray, ds: np.ndarray) -> float:
    """Travel time of a grid profile, trapezoid in ``sdot`` (within a fraction of a per cent of
    :func:`_profile_time` on these grids, 30x cheaper): only to rank candidate profiles."""
    v = np.sqrt(np.maximum(x, 0.0))
    if np.any(v[1:-1] <= 0):
        return np.inf
    return float(np.sum(2 * ds / (v[:-1] + v[1:])))


def _profile_time(x: np.ndarray, u: np.ndarray, ds: np.ndarray) -> float:
    if np.any(x[1:-1] <= 0):
        return np.inf
    k = np.diff(u) / ds
    return float(_crossing_times(u[:-1], k, x[:-1], x[1:], ds).sum())


def _grid(piece: PathPiece, sa: float, sb: float, step: float, max_nodes: int, fewest: int = 0) -> np.ndarray:
    """Phase-plane grid on ``[sa, sb]``: spacing ``step`` (at least 40, at most ``max_nodes`` intervals),
    refined geometrically towards both ends, with the path's segment joins as nodes."""
    N = int(np.clip(np.ceil((sb - sa) / step), fewest or MIN_INTERVALS, max_nodes))
    s = np.linspace(sa, sb, N + 1)
    # near rest the motion is slow, so a coarse grid there costs time: refine geometrically
    h = (sb - sa) / N * 0.5 ** np.arange(1, 9)
    s = np.union1d(s, np.concatenate([sa + h, sb - h]))
    # path segment joins are grid nodes: q''' jumps there, so jerk may jump, but only at a node
    br = piece.breaks[1:-1]
    # blends curve: their acceleration q'' x + q' u changes fast between nodes (on the scale of the blend's
    # length), and the verified bound between nodes would stretch the whole piece, so each blend gets at
    # least BLEND_NODES intervals
    for k, kind in enumerate(piece.kinds):
        if kind == "blend":
            a, b = max(piece.breaks[k], sa), min(piece.breaks[k + 1], sb)
            if b > a:
                n = max(int(np.ceil((b - a) / step)), BLEND_NODES)
                br = np.concatenate([br, np.linspace(a, b, n + 1)[1:-1]])
    br = br[(br > sa) & (br < sb)]
    if len(br):
        keep = np.abs(s[:, None] - br[None]).min(axis=1) > 0.2 * np.gradient(s)
        keep[0] = keep[-1] = True
        s = np.union1d(s[keep], br)
    return s


def _piece_timing(piece: PathPiece, lim: dict, tm: TorqueModel | None, alpha: float,
                  grid_step: float, max_nodes: int, fraction: float = RAMP_FRACTION,
                  method: str = "reachability") -> PieceProfile | None:
    L = piece.length
    last_seg = len(piece.coeffs) - 1
    first = piece.breaks[1] if piece.kinds[0] == "line" else 0.0
    last = piece.breaks[-1] - piece.breaks[-2] if piece.kinds[-1] == "line" else 0.0
    cap0 = cap1 = np.inf
    if tm is not None:
        cap0 = _rest_torque_accel(piece, 0.0, 0, tm, lim, alpha, 1.0)
        cap1 = _rest_torque_accel(piece, L, last_seg, tm, lim, alpha, -1.0)
    j0, t0 = _ramp(piece.eval([0.0], 1)[0], lim["vel"], lim["acc"], lim["jerk"], L, alpha, first, cap0, fraction)
    j1, t1 = _ramp(piece.eval([L], 1, [last_seg])[0], lim["vel"], lim["acc"], lim["jerk"], L, alpha, last, cap1,
                   fraction)
    sa, sb = j0 * t0 ** 3 / 6, L - j1 * t1 ** 3 / 6
    xa, ua = (j0 * t0 ** 2 / 2) ** 2, j0 * t0
    xb, ub = (j1 * t1 ** 2 / 2) ** 2, -j1 * t1
    s = _grid(piece, sa, sb, grid_step, max_nodes)
    sol = None
    if method == "reachability":
        # the jerk iterations are a local method: started from the coarse grid's answer (jerk rows at fewer
        # nodes: a faster linearisation point) they sometimes end faster than on the fine grid alone, and
        # sometimes slower; both routes cost a few milliseconds, so both run and the faster is kept
        rows = _path_rows(piece, s, lim, tm, alpha)
        cands = [_reach_profile(piece, s, lim, tm, alpha, xa, ua, xb, ub, rows=rows)] if "fine" in REACH_ROUTES else []
        if "coarse" in REACH_ROUTES and COARSE_STEP > 1.5 * grid_step:
            sc = _grid(piece, sa, sb, COARSE_STEP, max_nodes, COARSE_MIN_INTERVALS)
            coarse = _reach_profile(piece, sc, lim, tm, alpha, xa, ua, xb, ub, rhos=COARSE_RHOS)
            if coarse is not None:
                cands.append(_reach_profile(piece, s, lim, tm, alpha, xa, ua, xb, ub, xbar0=np.interp(s, sc, coarse[0]),
                                            rhos=REACH_FINE_RHOS, rows=rows))
        cands = [c for c in cands if c is not None]
        if not cands and "fine" not in REACH_ROUTES:
            cands = [_reach_profile(piece, s, lim, tm, alpha, xa, ua, xb, ub, rows=rows)]
            cands = [c for c in cands if c is not None]
        sol = min(cands, key=lambda c: _rank_time(c[0], rows.ds)) if cands else None
    elif COARSE_STEP > 1.5 * grid_step:
        # multi-resolution: the jerk iterations converge on a coarse grid (LPs a few times smaller), and the
        # fine grid needs only the last iterations from there (same answer within ~0.3 %, 2-3x faster)
        sc = _grid(piece, sa, sb, COARSE_STEP, max_nodes, COARSE_MIN_INTERVALS)
        coarse = _lp_profile(piece, sc, lim, tm, alpha, xa, ua, xb, ub, rhos=COARSE_RHOS)
        if coarse is not None:
            sol = _lp_profile(piece, s, lim, tm, alpha, xa, ua, xb, ub, xbar0=np.interp(s, sc, coarse[0]),
                              rhos=FINE_RHOS)
    if sol is None and method == "lp":
        sol = _lp_profile(piece, s, lim, tm, alpha, xa, ua, xb, ub)
    if sol is None:
        return None
    x, u = sol
    if np.any(x[1:-1] <= 0):
        return None
    ds = np.diff(s)
    k = np.diff(u) / ds
    d = _crossing_times(u[:-1], k, x[:-1], x[1:], ds)
    tau = t0 + np.concatenate([[0.0], np.cumsum(d)])
    return PieceProfile(s=s, x=x, u=u, k=k, tau=tau, j0=j0, t0=t0, j1=j1, t1=t1, length=L)


def _piece_samples(piece: PathPiece, prof: PieceProfile, t: np.ndarray) -> tuple[np.ndarray, ...]:
    s, sd, sdd, sddd = prof.phase(t)
    seg = piece.segment(s)
    q = piece.eval(s, 0, seg)
    q1, q2, q3 = piece.eval(s, 1, seg), piece.eval(s, 2, seg), piece.eval(s, 3, seg)
    qd = q1 * sd[:, None]
    qdd = q2 * (sd * sd)[:, None] + q1 * sdd[:, None]
    jerk = q3 * (sd ** 3)[:, None] + 3 * q2 * (sd * sdd)[:, None] + q1 * sddd[:, None]
    return q, qd, qdd, jerk


def _bounds(prof: PieceProfile, piece: PathPiece, lim: dict, tm: TorqueModel | None,
            headroom: float) -> dict[str, Any]:
    """Between-sample bounds / limits (ratios) of a timed piece; see the module docstring (step 5)."""
    # sample spacing such that the rigorous slope term stays within the headroom
    h = max(float(np.min(np.concatenate([lim["vel"] / lim["acc"], lim["acc"] / lim["jerk"]]))) * max(headroom, 1e-3),
            1e-5)
    t, run = prof.check_times(h)
    q, qd, qdd, jerk = _piece_samples(piece, prof, t)
    same = (run[1:] == run[:-1])[:, None]
    dt = np.diff(t)[:, None]

    def slope_bound(f: np.ndarray, slope: np.ndarray) -> np.ndarray:
        # |f'| <= slope on [t_i, t_i+1]  =>  max |f| <= (|f_i| + |f_i+1|) / 2 + slope (t_i+1 - t_i) / 2
        a = np.abs(f)
        pair = np.where(same, 0.5 * (a[1:] + a[:-1]) + 0.5 * slope * dt, 0.0)
        return np.maximum(a.max(axis=0), pair.max(axis=0))

    def change_bound(f: np.ndarray) -> np.ndarray:
        # smooth between samples: sample max plus half the largest change between neighbours
        d = np.where(same, np.abs(np.diff(f, axis=0)), 0.0)
        return np.abs(f).max(axis=0) + 0.5 * d.max(axis=0)

    out = {"vel": slope_bound(qd, lim["acc"]) / lim["vel"],
           "acc": slope_bound(qdd, lim["jerk"]) / lim["acc"],
           "jerk": change_bound(jerk) / lim["jerk"]}
    if tm is not None:
        tau = tm.torques(q, qd, qdd)
        z = np.zeros_like(q)
        out["torque"] = change_bound(tau) / tm.tau_max
        out["gravity"] = np.abs(tm.torques(q, z, z)).max(axis=0) / tm.tau_max
    return out


def _fit_scale(prof: PieceProfile, piece: PathPiece, lim: dict, tm: TorqueModel | None,
               headroom: float) -> tuple[PieceProfile, dict]:
    """Smallest uniform stretch that puts every verified bound within its limit."""
    for _ in range(8):
        b = _bounds(prof, piece, lim, tm, headroom)
        need = max(1.0, float(b["vel"].max()), float(np.sqrt(b["acc"].max())), float(np.cbrt(b["jerk"].max())))
        if tm is not None:
            tq = b["torque"]
            gravity_bound = b["gravity"] >= 1.0
            if np.any(tq[~gravity_bound] > 1.0):
                need = max(need, float(np.sqrt(tq[~gravity_bound].max())))
        if need <= 1.0 + 1e-12:
            return prof, b
        prof = prof.with_scale(prof.scale * need * (1 + 1e-9))
    return prof, _bounds(prof, piece, lim, tm, headroom)


# ----------------------------------------------------------------------------- whole trajectory

@dataclass(frozen=True)
class TimeOptimalTrajectory:
    """A jerk-limited, time-optimal joint trajectory (queried by time like ``JointTrajectory``).

    path : the :class:`BlendedPath` it follows; profiles : one :class:`PieceProfile` per piece
    starts : (P+1,) s, start time of each piece (``starts[-1]`` = duration)
    knots : (m+1,) s, time at which the motion passes each waypoint (its blend middle)
    vel, acc, jerk : (J,) the limits it keeps; tau_max : (6,) N m or None
    verification : per limit, the largest verified bound / limit over the whole motion (<= 1)
    """

    path: BlendedPath = field(repr=False)
    profiles: tuple[PieceProfile, ...] = field(repr=False)
    starts: np.ndarray = field(repr=False)
    knots: np.ndarray = field(repr=False)
    vel: np.ndarray = field(repr=False)
    acc: np.ndarray = field(repr=False)
    jerk_limit: np.ndarray = field(repr=False)
    tau_max: np.ndarray | None = field(default=None, repr=False)
    verification: dict = field(default_factory=dict)
    time_scaling: str = "time-optimal"

    @property
    def duration(self) -> float:
        """Total duration (s)."""
        return float(self.starts[-1])

    @property
    def waypoints(self) -> np.ndarray:
        return self.path.waypoints

    @property
    def stops(self) -> np.ndarray:
        """Boolean per waypoint: at rest there (FINE) rather than blended (CNT)."""
        return self.path.stops

    def _all(self, t: Any) -> tuple[np.ndarray, ...]:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)):
            raise InputError("t: must be finite")
        t = np.clip(t, 0.0, self.duration)
        p = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.profiles) - 1)
        J = self.path.waypoints.shape[1]
        out = [np.empty((len(t), J)) for _ in range(4)]
        for i, (piece, prof) in enumerate(zip(self.path.pieces, self.profiles)):
            m = p == i
            if m.any():
                for o, v in zip(out, _piece_samples(piece, prof, t[m] - self.starts[i])):
                    o[m] = v
        return tuple(out)

    def sample(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at times ``t`` (clamped to ``[0, duration]``), each ``(K, J)``."""
        q, qd, qdd, _ = self._all(t)
        return q, qd, qdd

    def jerk(self, t: Any) -> np.ndarray:
        """Third derivative ``(K, J)`` at times ``t``."""
        return self._all(t)[3]

    #: samples every ``dt`` seconds from 0, the end time always included (the quintic's method, duck-typed)
    sample_uniform = JointTrajectory.sample_uniform

    def stretched(self, factor: float) -> "TimeOptimalTrajectory":
        """The same motion ``factor >= 1`` times slower (``qd / f``, ``qdd / f^2``, ``jerk / f^3``)."""
        from dataclasses import replace

        if not (np.isfinite(factor) and factor >= 1.0):
            raise InputError(f"slowdown: must be a finite number >= 1, got {factor}")
        return replace(self, profiles=tuple(p.with_scale(p.scale * factor) for p in self.profiles),
                       starts=self.starts * factor, knots=self.knots * factor)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description from which :meth:`from_dict` rebuilds the same motion (SI, rad)."""
        P = self.path
        return {"time_scaling": self.time_scaling, "duration_s": self.duration, "knots": self.knots.tolist(),
                "waypoints": P.waypoints.tolist(), "corner": list(P.corner), "stops": self.stops.tolist(),
                "blend_size_rad": P.blend_size.tolist(), "waypoint_piece": P.waypoint_piece.tolist(),
                "waypoint_s": P.waypoint_s.tolist(), "checks": P.checks,
                "pieces": [{"breaks": p.breaks.tolist(), "coeffs": p.coeffs.tolist(), "kinds": list(p.kinds)}
                           for p in P.pieces],
                "profiles": [{"s": f.s.tolist(), "x": f.x.tolist(), "u": f.u.tolist(), "k": f.k.tolist(),
                              "tau": f.tau.tolist(), "j0": f.j0, "t0": f.t0, "j1": f.j1, "t1": f.t1,
                              "length": f.length, "scale": f.scale} for f in self.profiles],
                "starts": self.starts.tolist(), "vel": self.vel.tolist(), "acc": self.acc.tolist(),
                "jerk": self.jerk_limit.tolist(), "tau_max": None if self.tau_max is None else self.tau_max.tolist(),
                "verification": {k: float(v) for k, v in self.verification.items()}}

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "spline") -> "TimeOptimalTrajectory":
        """Inverse of :meth:`to_dict`; a missing key raises ``InputError`` naming it."""
        if not isinstance(d, dict):
            raise InputError(f"{where}: must be an object")
        for k in ("pieces", "profiles", "starts", "knots", "waypoints", "corner", "vel", "acc", "jerk"):
            if k not in d:
                raise InputError(f"{where}.{k}: missing")
        a = np.asarray
        try:
            pieces = tuple(PathPiece(a(p["breaks"], float), a(p["coeffs"], float), tuple(p["kinds"]))
                           for p in d["pieces"])
            profs = tuple(PieceProfile(a(f["s"], float), a(f["x"], float), a(f["u"], float), a(f["k"], float),
                                       a(f["tau"], float), float(f["j0"]), float(f["t0"]), float(f["j1"]),
                                       float(f["t1"]), float(f["length"]), float(f["scale"])) for f in d["profiles"])
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{where}.pieces/profiles: malformed ({e})") from None
        path = BlendedPath(pieces, a(d["waypoints"], float), tuple(d["corner"]), a(d["blend_size_rad"], float),
                           a(d["waypoint_piece"], int), a(d["waypoint_s"], float), int(d.get("checks", 0)))
        tm = d.get("tau_max")
        return cls(path=path, profiles=profs, starts=a(d["starts"], float), knots=a(d["knots"], float),
                   vel=a(d["vel"], float), acc=a(d["acc"], float), jerk_limit=a(d["jerk"], float),
                   tau_max=None if tm is None else a(tm, float), verification=dict(d.get("verification", {})),
                   time_scaling=str(d.get("time_scaling", "time-optimal")))


def _limits(model: Any, vmax: Any, amax: Any, jmax: Any, J: int) -> dict[str, np.ndarray]:
    lim = model_limits(model)
    return {"vel": check_limit_vector("vmax", lim.vel if vmax is None else vmax, J),
            "acc": check_limit_vector("amax", lim.acc if amax is None else amax, J),
            "jerk": check_limit_vector("jmax", lim.jerk if jmax is None else jmax, J)}


def path_time_optimal(
    path: BlendedPath,
    lim: dict[str, np.ndarray],
    torque: TorqueModel | None = None,
    *,
    headroom: float = DEFAULT_HEADROOM,
    grid_step: float = GRID_STEP,
    max_nodes: int = 300,
    method: str = "reachability",
) -> TimeOptimalTrajectory:
    """Time a :class:`BlendedPath` under ``lim`` (``vel``, ``acc``, ``jerk`` (J,)) and optional torques.

    ``method`` (:data:`METHOD`): ``reachability`` (default) or ``lp``; see :func:`time_optimal_trajectory`."""
    if not (np.isfinite(headroom) and 0.0 <= headroom < 0.5):
        raise InputError(f"headroom: must be in [0, 0.5), got {headroom}")
    METHOD.validate(method)
    alpha = 1.0 - headroom
    profiles, ver = [], {}
    for piece in path.pieces:
        prof = None
        for m in ((method, "lp") if method != "lp" else ("lp",)):
            # infeasible from these rest ramps (or a reachability pass that fails on rounding, then the LP):
            # gentler ramps, then half the limits
            prof = _piece_timing(piece, lim, torque, alpha, grid_step, max_nodes, method=m)
            if prof is None:
                prof = _piece_timing(piece, lim, torque, alpha, grid_step, max_nodes, fraction=0.1, method=m)
            if prof is not None:
                break
        if prof is None:
            prof = _piece_timing(piece, {k: v * 0.5 for k, v in lim.items()}, None, alpha, grid_step, max_nodes,
                                 method="lp")
        if prof is None:
            raise RuntimeError("time-optimal timing failed on a path piece")
        prof, b = _fit_scale(prof, piece, lim, torque, headroom)
        profiles.append(prof)
        for k, v in b.items():
            ver[k] = max(ver.get(k, 0.0), float(np.max(v)))
    starts = np.concatenate([[0.0], np.cumsum([p.duration for p in profiles])])
    knots = np.empty(len(path.waypoints))
    for pi, prof in enumerate(profiles):
        m = path.waypoint_piece == pi
        knots[m] = starts[pi] + _times_at(prof, path.waypoint_s[m])
    return TimeOptimalTrajectory(path=path, profiles=tuple(profiles), starts=starts, knots=knots,
                                 vel=lim["vel"], acc=lim["acc"], jerk_limit=lim["jerk"],
                                 tau_max=None if torque is None else torque.tau_max, verification=ver)


def concatenate(parts: list[TimeOptimalTrajectory]) -> TimeOptimalTrajectory:
    """One trajectory from rest-to-rest parts run one after the other (each ends where the next starts)."""
    pieces, profs, corner, size, wpp, wps, starts, knots = [], [], [], [], [], [], [0.0], []
    ver: dict[str, float] = {}
    for i, p in enumerate(parts):
        off = len(pieces)
        pieces += list(p.path.pieces)
        profs += list(p.profiles)
        starts += list(starts[-1] + p.starts[1:])
        sl = slice(0 if i == 0 else 1, None)  # a shared waypoint is listed once (as the arrival)
        wpp += list(p.path.waypoint_piece[sl] + off)
        wps += list(p.path.waypoint_s[sl])
        knots += list(starts[-len(p.starts)] + p.knots[sl])
        if i:
            corner.append("stop")
            size.append(0.0)
        corner += list(p.path.corner)
        size += list(p.path.blend_size)
        for k, v in p.verification.items():
            ver[k] = max(ver.get(k, 0.0), v)
    Q = np.concatenate([parts[0].waypoints] + [p.waypoints[1:] for p in parts[1:]])
    path = BlendedPath(tuple(pieces), Q, tuple(corner), np.array(size), np.array(wpp), np.array(wps),
                       sum(p.path.checks for p in parts))
    f = parts[0]
    return TimeOptimalTrajectory(path=path, profiles=tuple(profs), starts=np.array(starts), knots=np.array(knots),
                                 vel=f.vel, acc=f.acc, jerk_limit=f.jerk_limit, tau_max=f.tau_max, verification=ver)


def _times_at(prof: PieceProfile, s: np.ndarray) -> np.ndarray:
    """Piece times (s, scaled) at which the motion reaches path parameters ``s`` (bisection, vectorised)."""
    s = np.asarray(s, dtype=float)
    lo, hi = np.zeros_like(s), np.full_like(s, prof.duration)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = prof.phase(mid)[0] < s
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def time_optimal_trajectory(
    waypoints: Any,
    *,
    model: Any = None,
    vmax: Any = None,
    amax: Any = None,
    jmax: Any = None,
    torque: bool = True,
    payload: Any = 165.0,
    friction: Any = "default",
    tau_max: Any = None,
    check: Callable[[np.ndarray], bool] | None = None,
    blend: Any = DEFAULT_BLEND,
    headroom: float = DEFAULT_HEADROOM,
    grid_step: float = GRID_STEP,
    max_nodes: int = 300,
    method: str = "reachability",
) -> TimeOptimalTrajectory:
    """Fastest jerk-limited timing through a checked joint path (see the module docstring).

    Parameters
    ----------
    waypoints : (m+1, J) joint path (rad, FANUC convention), every straight joint motion checked
    model : robot model (limits, chain); reference limits when None
    vmax, amax, jmax : (J,) override the model's velocity / acceleration / jerk limits
    torque : keep the actuator peak torques (needs a model with a chain, J = 6)
    payload : kg at the flange (or a ``Payload``); friction : ``"default"`` (the estimated
        ``DEFAULT_FRICTION``), a ``Friction`` or None; tau_max : (6,) N m, default the URDF efforts
    check : ``(K, J) -> bool``, validity of a dense joint polyline; used on every blended corner
    blend : corner size (fraction of the shorter chord, 0..0.5; 0 = stop at every waypoint), or one
        value per waypoint
    headroom : fraction of each limit kept for the between-sample bound (default 1 %)
    grid_step, max_nodes : phase-plane grid spacing (rad of s) and its cap per piece
    method : ``reachability`` (default: the O(N) compiled backward/forward pass of
        :mod:`~armplan.trajectory._reach` per jerk iteration) or ``lp`` (the same rows as sparse HiGHS LPs,
        coarse-then-fine grid; slower, kept for comparison)

    Returns
    -------
    TimeOptimalTrajectory, at rest at both ends, within every limit (``verification``).
    """
    Q = np.asarray(waypoints, dtype=float)
    J = Q.shape[1] if Q.ndim == 2 else 0
    lim = _limits(model, vmax, amax, jmax, J)
    pl = model_limits(model)
    path = blend_path(Q, check=check, blend=blend, lower=pl.pos_min if J == 6 else None,
                      upper=pl.pos_max if J == 6 else None)
    tm = None
    if torque and model is not None and getattr(model, "chain", None) is not None and J == 6:
        from ..robot.dynamics import DEFAULT_FRICTION
        from .actuators import TAU_PEAK_URDF_EFFORT

        fr = DEFAULT_FRICTION if isinstance(friction, str) and friction == "default" else friction
        tmax = TAU_PEAK_URDF_EFFORT if tau_max is None else check_limit_vector("tau_max", tau_max, 6)
        tm = TorqueModel(model.chain, np.asarray(tmax, float), payload, fr)
    return path_time_optimal(path, lim, tm, headroom=headroom, grid_step=grid_step, max_nodes=max_nodes,
                             method=method)


# ----------------------------------------------------------------------------- pipeline adapter

class TimedPath(NamedTuple):
    """A timing method's answer: the trajectory and the time it passes each waypoint (s)."""

    trajectory: TimeOptimalTrajectory
    times: np.ndarray


def time_optimal_lp_timing(waypoints: np.ndarray, model: Any, slowdown: float, stops: np.ndarray,
                           check: Callable[[np.ndarray], bool] | None = None, payload: Any = 165.0,
                           blend: Any = DEFAULT_BLEND) -> TimedPath:
    """:func:`time_optimal_timing` with ``method="lp"`` (the session-3 HiGHS LPs; for comparisons)."""
    return time_optimal_timing(waypoints, model, slowdown, stops, check=check, payload=payload, blend=blend,
                               method="lp")


def time_optimal_timing(waypoints: np.ndarray, model: Any, slowdown: float, stops: np.ndarray,
                        check: Callable[[np.ndarray], bool] | None = None, payload: Any = 165.0,
                        blend: Any = DEFAULT_BLEND, method: str = "reachability") -> TimedPath:
    """Timing method with the signature of ``execution.quintic_timing``: ``(waypoints, model, slowdown,
    stops) -> (trajectory, times)``.

    Stops where ``stops`` is true (and wherever :func:`blend_path` refuses a corner); every other
    corner is blended (``blend``: fraction of the shorter chord, or one per waypoint, e.g.
    ``CNT / 200`` of the corners the execution proved free) and, given ``check``, checked.
    ``slowdown >= 1`` stretches the result uniformly; ``method`` as in :func:`time_optimal_trajectory`.
    """
    Q = np.asarray(waypoints, dtype=float)
    stops = np.asarray(stops, dtype=bool)
    idx = np.flatnonzero(stops)
    if len(idx) < 2 or idx[0] != 0 or idx[-1] != len(Q) - 1:
        raise InputError("stops: must be true at the first and the last waypoint")
    # repeated waypoints are one waypoint of the path; they get the same time
    keep = np.concatenate([[True], np.linalg.norm(np.diff(Q, axis=0), axis=1) > 1e-9])
    pos = np.cumsum(keep) - 1
    Qk, sk = Q[keep], np.zeros(int(keep.sum()), dtype=bool)
    sk[pos[idx]] = True
    ik = np.flatnonzero(sk)
    bl = np.broadcast_to(np.asarray(blend, dtype=float), (len(Q),))
    blk = np.array([bl[pos == g].min() for g in range(len(Qk))])
    parts = [time_optimal_trajectory(Qk[a:b + 1], model=model, check=check, payload=payload,
                                     blend=blk[a:b + 1], method=method) for a, b in zip(ik[:-1], ik[1:]) if b > a]
    tr = parts[0] if len(parts) == 1 else concatenate(parts)
    if slowdown != 1.0:
        tr = tr.stretched(slowdown)
    return TimedPath(tr, tr.knots[pos].copy())
