"""Quintic joint trajectories through waypoints, timed from joint limits (paper sec. 4.5.2).

Formulation (well-posed, documented in ``docs/trajectory.md``)
----------------------------------------------------------------
Each segment ``k`` (duration ``h_k``) is the quintic fixed by position, velocity and acceleration
at both ends (the paper's Hermite conditions), so the piecewise quintic is C2 by construction.
The interior velocities ``v_k`` and accelerations ``a_k`` (``k = 1..m-1``) are the unknowns; they
are fixed by **continuity of jerk and snap** at every interior waypoint, which makes the curve
the C4 quintic interpolating spline with clamped ends ``v_0 = a_0 = v_m = a_m = 0``. That spline
exists and is unique for strictly increasing knots (``m + 5`` coefficients of a C4 quintic
spline, ``m + 1`` interpolation plus 4 end conditions), so the ``2(m-1)`` equations are
non-singular. Ordered ``(v_1, a_1, v_2, a_2, ...)`` they form a banded (block-tridiagonal,
2 x 2 blocks) system with 3 sub- and 3 super-diagonals, solved with
``scipy.linalg.solve_banded`` (batched dense ``numpy.linalg.solve`` for many candidates).

Time allocation
---------------
1. ``h_k`` starts at the rest-to-rest quintic minimum time of the slowest joint,
   ``max_j max(1.875 |dq| / vmax_j, sqrt(5.7735 |dq| / amax_j))`` (floor ``min_segment``).
2. ``per-segment`` (default): ``iterations`` times, each segment is stretched or shrunk by its
   own limit ratio ``r_k = max_j max(peak|qd| / vmax, sqrt(peak|qdd| / amax))``.
3. Final uniform scaling of all durations by ``s = max_k r_k`` (but never below a total of
   ``m * min_segment``, for tiny motions). Uniform scaling divides velocities by ``s`` and
   accelerations by ``s^2`` exactly, so afterwards every ratio is <= 1.

**Guarantee.** Peaks are not taken from samples: on each segment the maxima of ``|qd|`` and
``|qdd|`` are computed from the segment ends and the stationary points (real roots of ``qdd``, a
cubic, and of the jerk, a quadratic, in closed form and Newton-polished; a coarse grid is added as
a safety net). Peaks scale exactly under uniform time scaling, so after step 3 the true ``|qd|``
and ``|qdd|`` are within the limits everywhere (up to rounding, ~1e-9 relative margin), not only
at samples; the tests check this on dense samplings.

Joint values are whatever convention the waypoints use (FANUC for armplan results; the map to
URDF is linear, so the result is a quintic in both).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.linalg import solve_banded

from ..backend import resolve
from ..errors import InputError
from . import _kernels
from .limits import check_limit_vector, model_limits
from .. import _validate as V

__all__ = ["JointTrajectory", "TrajectorySamples", "quintic_trajectory", "fit_quintic",
           "time_parameterize_batch", "sample_batch", "spline_coefficients"]

#: grid intervals per segment added to the exact stationary-point search (safety net)
GRID = 8
_REST_V = 1.875        # peak |qd| of a rest-to-rest quintic = 1.875 dq / T
_REST_A = 5.773502692  # peak |qdd| = 10 / sqrt(3) dq / T^2
TIME_SCALINGS = ("per-segment", "uniform")


# ----------------------------------------------------------------------------- validation

def _check_waypoints(waypoints: Any, name: str = "waypoints") -> np.ndarray:
    Q = np.asarray(waypoints, dtype=float)
    if Q.ndim != 2 or Q.shape[0] < 2 or Q.shape[1] < 1:
        raise InputError(f"{name}: must have shape (m+1, n_joints) with at least 2 waypoints, "
                         f"got {np.shape(waypoints)}")
    V.require_finite(Q, f"{name}")
    return Q


# ----------------------------------------------------------------------------- core maths

def _system(Q: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense C4 system for interior (v, a): A (B, 2(m-1), 2(m-1)), rhs (B, 2(m-1), J).

    ``Q (B, m+1, J)``, ``h (B, m)`` already normalised (mean duration 1).
    """
    B, m1, J = Q.shape
    m = m1 - 1
    n = 2 * (m - 1)
    A = np.zeros((B, n, n))
    rhs = np.zeros((B, n, J))
    dQ = np.diff(Q, axis=1)  # (B, m, J)
    for k in range(1, m):
        hp, hn = h[:, k - 1], h[:, k]
        dp, dn = dQ[:, k - 1], dQ[:, k]
        rj, rs = 2 * (k - 1), 2 * (k - 1) + 1
        cv, ca = 2 * (k - 1), 2 * (k - 1) + 1
        # jerk continuity
        A[:, rj, cv] = -36 / hp ** 2 + 36 / hn ** 2
        A[:, rj, ca] = 9 / hp + 9 / hn
        rhs[:, rj] = 60 * dn / hn[:, None] ** 3 - 60 * dp / hp[:, None] ** 3
        # snap continuity
        A[:, rs, cv] = -192 / hp ** 3 - 192 / hn ** 3
        A[:, rs, ca] = 36 / hp ** 2 - 36 / hn ** 2
        rhs[:, rs] = -360 * dp / hp[:, None] ** 4 - 360 * dn / hn[:, None] ** 4
        if k > 1:  # previous knot's unknowns
            A[:, rj, cv - 2] = -24 / hp ** 2
            A[:, rj, ca - 2] = -3 / hp
            A[:, rs, cv - 2] = -168 / hp ** 3
            A[:, rs, ca - 2] = -24 / hp ** 2
        if k < m - 1:  # next knot's unknowns
            A[:, rj, cv + 2] = 24 / hn ** 2
            A[:, rj, ca + 2] = -3 / hn
            A[:, rs, cv + 2] = -168 / hn ** 3
            A[:, rs, ca + 2] = 24 / hn ** 2
    return A, rhs


def _hermite_coeffs(Q: np.ndarray, V: np.ndarray, Acc: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Power-basis coefficients (B, m, 6, J) of each segment in local time ``t in [0, h_k]``."""
    q0, q1 = Q[:, :-1], Q[:, 1:]
    v0, v1 = V[:, :-1], V[:, 1:]
    a0, a1 = Acc[:, :-1], Acc[:, 1:]
    T = h[:, :, None]
    d = q1 - q0
    c = np.empty(q0.shape[:2] + (6,) + q0.shape[2:])
    c[:, :, 0] = q0
    c[:, :, 1] = v0
    c[:, :, 2] = a0 / 2
    c[:, :, 3] = (20 * d - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T ** 2) / (2 * T ** 3)
    c[:, :, 4] = (-30 * d + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T ** 2) / (2 * T ** 4)
    c[:, :, 5] = (12 * d - 6 * (v1 + v0) * T + (a1 - a0) * T ** 2) / (2 * T ** 5)
    return c


def _to_banded(A: np.ndarray, l: int = 3, u: int = 3) -> np.ndarray:
    n = A.shape[0]
    ab = np.zeros((l + u + 1, n))
    for i in range(n):
        for j in range(max(0, i - l), min(n, i + u + 1)):
            ab[u + i - j, j] = A[i, j]
    return ab


def spline_coefficients(Q: np.ndarray, h: np.ndarray, solver: str = "dense") -> np.ndarray:
    """C4 clamped quintic spline through ``Q (B, m+1, J)`` with durations ``h (B, m)``.

    Returns coefficients ``(B, m, 6, J)``; ``solver`` is ``"dense"`` (batched LU) or
    ``"banded"`` (``scipy.linalg.solve_banded``, one system at a time).
    """
    B, m1, J = Q.shape
    m = m1 - 1
    scale = h.mean(axis=1)  # normalise time so the system is well scaled
    hn = h / scale[:, None]
    V = np.zeros((B, m1, J))
    Acc = np.zeros((B, m1, J))
    if m > 1:
        A, rhs = _system(Q, hn)
        if solver == "banded":
            x = np.stack([solve_banded((3, 3), _to_banded(A[b]), rhs[b]) for b in range(B)])
        else:
            x = np.linalg.solve(A, rhs)
        V[:, 1:-1] = x[:, 0::2] / scale[:, None, None]
        Acc[:, 1:-1] = x[:, 1::2] / scale[:, None, None] ** 2
    return _hermite_coeffs(Q, V, Acc, h)


def _deriv(c: np.ndarray, order: int) -> np.ndarray:
    """Coefficients of the ``order``-th derivative along axis -2 (powers)."""
    for _ in range(order):
        p = np.arange(1, c.shape[-2], dtype=float)
        c = c[..., 1:, :] * p[:, None]
    return c


def _polyval(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Horner: ``c (..., P, J)`` powers along -2, ``t`` broadcast to ``(...)`` -> ``(..., J)``."""
    out = c[..., -1, :]
    for p in range(c.shape[-2] - 2, -1, -1):
        out = out * t[..., None] + c[..., p, :]
    return out


def _polyval_j(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Horner with a time per joint: ``c (..., P, J)``, ``t (..., J)``."""
    out = c[..., -1, :]
    for p in range(c.shape[-2] - 2, -1, -1):
        out = out * t + c[..., p, :]
    return out


def _quad_abs_max(c: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Exact ``max |p(t)|`` on ``[0, h]`` of quadratics ``c (B, m, 3, J)`` (powers along -2)."""
    a, b = c[:, :, 2], c[:, :, 1]
    H = h[:, :, None]
    cand = [np.zeros_like(a), np.broadcast_to(H, a.shape)]
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.where(a != 0, -b / (2 * a), 0.0)
    cand.append(np.clip(tv, 0.0, H))
    vals = [np.abs(_polyval_j(c, t)) for t in cand]
    return np.maximum.reduce(vals)


def _cubic_abs_max(c: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Exact ``max |p(t)|`` on ``[0, h]`` of cubics ``c (B, m, 4, J)``: ends and roots of p'."""
    d = _deriv(c, 1)  # quadratic
    a, b, e = d[:, :, 2], d[:, :, 1], d[:, :, 0]
    H = h[:, :, None]
    cand = [np.zeros_like(a), np.broadcast_to(H, a.shape)]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(b * b - 4 * a * e, 0.0))
        small = np.abs(a) * H * H <= 1e-13 * (np.abs(a) * H * H + np.abs(b) * H + np.abs(e) + 1e-300)
        qq = -0.5 * (b + np.where(b >= 0, disc, -disc))  # stable quadratic formula
        r1 = np.where(small, np.where(b != 0, -e / b, 0.0), qq / a)
        r2 = np.where(small, 0.0, np.where(qq != 0, e / qq, qq / a))
    for r in (r1, r2):
        cand.append(np.clip(np.nan_to_num(r), 0.0, H))
    vals = [np.abs(_polyval_j(c, t)) for t in cand]
    return np.maximum.reduce(vals)


def _cubic_roots_unit(E: np.ndarray) -> list[np.ndarray]:
    """Real roots in ``[0, 1]`` (clipped; 0 where absent) of cubics ``E (..., 4)`` (powers), vectorised.

    Cardano / trigonometric formulas (quadratic or linear when the leading terms vanish), each
    root polished by two Newton steps.
    """
    e0, e1, e2, e3 = E[..., 0], E[..., 1], E[..., 2], E[..., 3]
    scale = np.abs(E).max(axis=-1) + 1e-300
    cub = np.abs(e3) > 1e-9 * scale
    quad = ~cub & (np.abs(e2) > 1e-12 * scale)  # the remaining rows are linear
    roots = []
    with np.errstate(all="ignore"):
        a3 = np.where(cub, e3, 1.0)
        A, Bc, C = e2 / a3, e1 / a3, e0 / a3
        p = Bc - A * A / 3
        q = 2 * A ** 3 / 27 - A * Bc / 3 + C
        disc = (q / 2) ** 2 + (p / 3) ** 3
        sd = np.sqrt(np.maximum(disc, 0.0))
        one = np.cbrt(-q / 2 + sd) + np.cbrt(-q / 2 - sd)
        r = np.sqrt(np.maximum(-p / 3, 0.0))
        phi = np.arccos(np.clip(np.where(r > 0, (-q / 2) / np.where(r > 0, r, 1.0) ** 3, 0.0), -1, 1))
        three = [2 * r * np.cos((phi - 2 * np.pi * k) / 3) for k in range(3)]
        cubic_roots = [np.where(disc > 0, one, three[0]) - A / 3,
                       np.where(disc > 0, one, three[1]) - A / 3,
                       np.where(disc > 0, one, three[2]) - A / 3]
        a2 = np.where(quad, e2, 1.0)
        qd_ = np.sqrt(np.maximum(e1 * e1 - 4 * a2 * e0, 0.0))
        quad_roots = [(-e1 + qd_) / (2 * a2), (-e1 - qd_) / (2 * a2)]
        lin_root = np.where(e1 != 0, -e0 / np.where(e1 != 0, e1, 1.0), 0.0)
        for k in range(3):
            x = np.where(cub, cubic_roots[k],
                         np.where(quad, quad_roots[min(k, 1)], lin_root))
            x = np.clip(np.nan_to_num(x, nan=0.0, posinf=0.0, neginf=0.0), -0.5, 1.5)
            for _ in range(2):
                f = ((e3 * x + e2) * x + e1) * x + e0
                df = (3 * e3 * x + 2 * e2) * x + e1
                step = np.where(np.abs(df) > 1e-14 * scale, f / np.where(df != 0, df, 1.0), 0.0)
                x = x - np.clip(step, -0.5, 0.5)
            roots.append(np.clip(np.nan_to_num(x, nan=0.0), 0.0, 1.0))
    return roots


def _peak_bound(c: np.ndarray, h: np.ndarray, order: int) -> np.ndarray:
    """``max |d^order q / dt^order|`` per segment and joint, ``c (B, m, 6, J)``, ``h (B, m)`` -> ``(B, m, J)``.

    Exact up to rounding: the maximum over the segment ends and the stationary points (roots of
    the next derivative: a quadratic for order 2, a cubic for order 1, solved in closed form and
    Newton-polished), plus a coarse grid of ``GRID`` intervals as a safety net.
    """
    f = _deriv(c, order)
    if order == 2:
        return _cubic_abs_max(f, h)
    if order == 3:
        return _quad_abs_max(f, h)
    g = _deriv(f, 1)  # (B, m, 4, J) for order 1
    H = h[:, :, None]
    G = np.moveaxis(g, -2, -1) * H[..., None] ** np.arange(g.shape[-2])  # normalised, (B, m, J, 4)
    cand = [H * r for r in _cubic_roots_unit(G)] if g.shape[-2] == 4 else []
    tau = np.linspace(0.0, 1.0, GRID + 1)
    best = np.abs(_polyval(f[:, :, None], h[:, :, None] * tau)).max(axis=2)
    for t in cand:
        best = np.maximum(best, np.abs(_polyval_j(f, t)))
    return best


def _ratios(c: np.ndarray, h: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
            backend: str = "auto") -> np.ndarray:
    """Per-segment limit ratio ``max_j max(vpeak/vmax, sqrt(apeak/amax))``, shape (B, m)."""
    if resolve(backend) == "numba":
        return _kernels.peak_ratios(np.ascontiguousarray(c), np.ascontiguousarray(h),
                                    np.ascontiguousarray(vmax, dtype=float),
                                    np.ascontiguousarray(amax, dtype=float))
    rv = _peak_bound(c, h, 1) / vmax
    ra = np.sqrt(_peak_bound(c, h, 2) / amax)
    return np.maximum(rv, ra).max(axis=2)


def time_parameterize_batch(
    Q: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    *,
    time_scaling: str = "per-segment",
    iterations: int = 6,
    min_segment: float = 0.02,
    slowdown: float = 1.0,
    solver: str = "dense",
    backend: str = "auto",
) -> tuple[np.ndarray, np.ndarray]:
    """Time allocation + C4 quintic spline for a batch of waypoint sets ``Q (B, m+1, J)``.

    Returns ``h (B, m)`` segment durations (s) and coefficients ``(B, m, 6, J)``. After the call
    ``|qd| <= vmax`` and ``|qdd| <= amax`` hold everywhere (see module docstring); ``slowdown >= 1``
    stretches every duration afterwards (task-dependent extension, paper sec. 4.5.2).
    """
    if time_scaling not in TIME_SCALINGS:
        raise InputError(f"time_scaling: must be one of {', '.join(TIME_SCALINGS)}, got {time_scaling!r}")
    dq = np.abs(np.diff(Q, axis=1))  # (B, m, J)
    h = np.maximum(_REST_V * dq / vmax, np.sqrt(_REST_A * dq / amax)).max(axis=2)
    h = np.maximum(h, min_segment)
    best_h = best_c = best_T = None
    n_iter = iterations if time_scaling == "per-segment" else 0
    for it in range(n_iter + 1):
        c = spline_coefficients(Q, h, solver)
        r = _ratios(c, h, vmax, amax, backend)  # (B, m)
        s = r.max(axis=1) * (1.0 + 1e-9)
        # never shorter in total than m * min_segment (tiny or no motion); stretching is always safe
        s = np.maximum(s, min_segment * h.shape[1] / h.sum(axis=1))
        T = h.sum(axis=1) * s
        if best_T is None:
            best_h, best_c, best_T, best_s = h, c, T, s
        else:  # keep, per candidate, the shortest feasible (uniformly rescaled) timing so far
            better = T < best_T
            best_h = np.where(better[:, None], h, best_h)
            best_c = np.where(better[:, None, None, None], c, best_c)
            best_s = np.where(better, s, best_s)
            best_T = np.where(better, T, best_T)
        if it < n_iter:  # damped per-segment update towards r_k = max r (all segments active)
            h = np.maximum(h * np.clip(np.sqrt(r / s[:, None]), 0.7, 1.5), min_segment)
    # exact uniform rescaling by s (velocities / s, accelerations / s^2): c_p -> c_p / s^p
    s = best_s * slowdown
    h = best_h * s[:, None]
    c = best_c / s[:, None, None, None] ** np.arange(6)[:, None]
    return h, c


def sample_batch(h: np.ndarray, coeffs: np.ndarray, n_samples: int,
                 backend: str = "auto") -> tuple[np.ndarray, ...]:
    """``n_samples`` (>= 2) uniform samples in ``[0, T_b]`` of each trajectory of a batch.

    Returns ``t (B, K)``, ``q, qd, qdd (B, K, J)``.
    """
    if int(n_samples) < 2:
        raise InputError(f"n_samples: must be >= 2, got {n_samples}")
    if resolve(backend) == "numba":
        return _kernels.sample(np.ascontiguousarray(h, dtype=float), np.ascontiguousarray(coeffs),
                               int(n_samples))
    B, m = h.shape
    knots = np.concatenate([np.zeros((B, 1)), np.cumsum(h, axis=1)], axis=1)
    t = knots[:, -1:] * np.linspace(0.0, 1.0, n_samples)
    seg = np.empty(t.shape, dtype=np.int64)
    for b in range(B):  # searchsorted is per row; B small loops are cheap compared with the rest
        seg[b] = np.clip(np.searchsorted(knots[b], t[b], side="right") - 1, 0, m - 1)
    tl = t - np.take_along_axis(knots, seg, axis=1)
    c = np.take_along_axis(coeffs, seg[:, :, None, None], axis=1)  # (B, K, 6, J)
    q = _polyval(c, tl)
    qd = _polyval(_deriv(c, 1), tl)
    qdd = _polyval(_deriv(c, 2), tl)
    return t, q, qd, qdd


# ----------------------------------------------------------------------------- objects

@dataclass(frozen=True)
class TrajectorySamples:
    """A sampled trajectory: ``t (K,)`` s, ``q, qd, qdd, jerk (K, J)`` and optional ``tau (K, J)`` N m."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    tau: np.ndarray | None = None

    def with_tau(self, tau: np.ndarray) -> "TrajectorySamples":
        """A copy with joint torques ``tau (K, J)`` filled in."""
        tau = np.asarray(tau, float)
        if tau.shape != self.q.shape:
            raise InputError(f"tau: must have shape {self.q.shape}, got {tau.shape}")
        return replace(self, tau=tau)

    def to_dict(self) -> dict[str, list]:
        """JSON-ready ``{"t", "q", "qd", "qdd", "jerk"[, "tau"]}`` (lists)."""
        d = {"t": self.t.tolist(), "q": self.q.tolist(), "qd": self.qd.tolist(),
             "qdd": self.qdd.tolist(), "jerk": self.jerk.tolist()}
        if self.tau is not None:
            d["tau"] = self.tau.tolist()
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "samples") -> "TrajectorySamples":
        """Inverse of :meth:`to_dict` (``tau`` optional); shapes checked, errors name the key."""
        t = _field(data, "t", where, 1)
        arrs = {k: _field(data, k, where, 2, (len(t), None)) for k in ("q", "qd", "qdd", "jerk")}
        J = arrs["q"].shape[1]
        for k, a in arrs.items():
            if a.shape != (len(t), J):
                raise InputError(f"{where}.{k}: must have shape ({len(t)}, {J}), got {a.shape}")
        tau = None if data.get("tau") is None else _field(data, "tau", where, 2, (len(t), J))
        return cls(t=t, tau=tau, **arrs)


def _field(data: Any, key: str, where: str, ndim: int, shape: tuple | None = None) -> np.ndarray:
    """``data[key]`` as a finite float array of ``ndim`` dimensions (``None`` in ``shape`` = any)."""
    if not isinstance(data, dict) or data.get(key) is None:
        raise InputError(f"{where}.{key}: missing")
    try:
        a = np.asarray(data[key], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}.{key}: must be numbers") from None
    if a.ndim != ndim or (shape is not None and any(s is not None and s != n for s, n in zip(shape, a.shape))):
        want = "x".join("n" if s is None else str(s) for s in shape) if shape else f"{ndim}-D"
        raise InputError(f"{where}.{key}: must have shape {want}, got {a.shape}")
    V.require_finite(a, f"{where}.{key}")
    return a


@dataclass(frozen=True)
class JointTrajectory:
    """A piecewise-quintic joint trajectory (queried by time, like ruckig's Trajectory).

    Attributes
    ----------
    knots : (m+1,) s, time of each waypoint (``knots[0] = 0``)
    coeffs : (m, 6, J) power-basis coefficients of segment ``k`` in local time ``t - knots[k]``
    waypoints : (m+1, J) joint values at the knots
    vmax, amax : (J,) limits used for the timing (rad/s, rad/s^2)
    time_scaling : str, how the durations were chosen (``per-segment``, ``uniform``, ``given``)
    """

    knots: np.ndarray
    coeffs: np.ndarray = field(repr=False)
    waypoints: np.ndarray = field(repr=False)
    vmax: np.ndarray | None = field(default=None, repr=False)
    amax: np.ndarray | None = field(default=None, repr=False)
    time_scaling: str = "given"

    @property
    def duration(self) -> float:
        """Total duration (s)."""
        return float(self.knots[-1])

    @property
    def durations(self) -> np.ndarray:
        """(m,) segment durations (s)."""
        return np.diff(self.knots)

    def _eval(self, t: Any, order: int) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)):
            raise InputError("t: must be finite")
        t = np.clip(t, 0.0, self.duration)
        seg = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.coeffs) - 1)
        return _polyval(_deriv(self.coeffs[seg], order), t - self.knots[seg])

    def sample(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q, qd, qdd)`` at times ``t`` (scalar or array; clamped to ``[0, duration]``), each ``(K, J)``."""
        return self._eval(t, 0), self._eval(t, 1), self._eval(t, 2)

    def jerk(self, t: Any) -> np.ndarray:
        """Third derivative ``(K, J)`` at times ``t``."""
        return self._eval(t, 3)

    def derivative(self, t: Any, order: int) -> np.ndarray:
        """Any derivative ``order`` (0..5) at times ``t``, ``(K, J)``."""
        if order not in range(6):
            raise InputError(f"order: must be 0..5, got {order}")
        return self._eval(t, order)

    def sample_uniform(self, dt: float) -> TrajectorySamples:
        """Samples every ``dt`` seconds from 0, the end time always included."""
        if not (np.isfinite(dt) and dt > 0):
            raise InputError(f"dt: must be a finite number > 0, got {dt}")
        n = int(np.floor(self.duration / dt + 1e-9))
        t = np.arange(n + 1) * dt
        if t[-1] < self.duration - 1e-12:
            t = np.append(t, self.duration)
        q, qd, qdd = self.sample(t)
        return TrajectorySamples(t, q, qd, qdd, self.jerk(t))

    def peak_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Rigorous upper bounds ``(vpeak, apeak)`` of ``|qd|``, ``|qdd|`` per joint, each ``(J,)``."""
        h = self.durations[None]
        c = self.coeffs[None]
        return _peak_bound(c, h, 1)[0].max(axis=0), _peak_bound(c, h, 2)[0].max(axis=0)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (knots and coefficients; limits when known)."""
        d = {"knots": self.knots.tolist(), "coeffs": self.coeffs.tolist(),
             "waypoints": self.waypoints.tolist(), "time_scaling": self.time_scaling}
        for k in ("vmax", "amax"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k).tolist()
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "trajectory") -> "JointTrajectory":
        """Inverse of :meth:`to_dict`; shapes checked, errors name the key."""
        knots = _field(data, "knots", where, 1)
        m = len(knots) - 1
        if m < 1 or np.any(np.diff(knots) <= 0):
            raise InputError(f"{where}.knots: must be at least 2 strictly increasing times")
        coeffs = _field(data, "coeffs", where, 3, (m, 6, None))
        J = coeffs.shape[2]
        wp = _field(data, "waypoints", where, 2, (None, J))
        lim = {k: (_field(data, k, where, 1, (J,)) if data.get(k) is not None else None) for k in ("vmax", "amax")}
        return cls(knots=knots, coeffs=coeffs, waypoints=wp, time_scaling=str(data.get("time_scaling", "given")),
                   **lim)


def fit_quintic(waypoints: Any, times: Any) -> JointTrajectory:
    """C4 quintic spline through ``waypoints (m+1, J)`` at the given knot ``times (m+1,)``.

    Zero velocity and acceleration at both ends; no limits are applied.
    """
    Q = _check_waypoints(waypoints)
    t = np.asarray(times, dtype=float)
    if t.shape != (Q.shape[0],):
        raise InputError(f"times: must have {Q.shape[0]} values (one per waypoint), got shape {t.shape}")
    h = np.diff(t)
    if not np.all(np.isfinite(t)) or np.any(h <= 0):
        k = int(np.argmax(~(h > 0))) + 1 if np.any(~(h > 0)) else 0
        raise InputError(f"times[{k}]: must be finite and strictly increasing, got {t[k]}")
    c = spline_coefficients(Q[None], h[None], solver="banded")[0]
    return JointTrajectory(knots=t - t[0], coeffs=c, waypoints=Q.copy(), time_scaling="given")


def quintic_trajectory(
    waypoints: Any,
    vmax: Any = None,
    amax: Any = None,
    *,
    model: Any = None,
    time_scaling: str = "per-segment",
    iterations: int = 6,
    min_segment: float = 0.02,
    slowdown: float = 1.0,
) -> JointTrajectory:
    """Time-parameterised C4 quintic trajectory through ``waypoints (m+1, 6)``, rest to rest.

    Parameters
    ----------
    waypoints : (m+1, J) joint values (rad), FANUC convention for armplan paths
    vmax, amax : (J,) limits (rad/s, rad/s^2); default the model's (``model``) or the reference
        R-2000iC/165F velocities and estimated ``nominal`` accelerations
    time_scaling : ``"per-segment"`` (iterate each segment's duration on its own limit ratio, then
        scale uniformly) or ``"uniform"`` (only the final uniform scaling)
    iterations : per-segment iterations
    min_segment : s, floor on a segment's duration (repeated waypoints)
    slowdown : >= 1, extra uniform stretch after the limits are met

    Returns
    -------
    JointTrajectory with ``|qd| <= vmax`` and ``|qdd| <= amax`` everywhere.
    """
    Q = _check_waypoints(waypoints)
    J = Q.shape[1]
    lim = model_limits(model)
    vmax = check_limit_vector("vmax", lim.vel if vmax is None else vmax, J)
    amax = check_limit_vector("amax", lim.acc if amax is None else amax, J)
    if not (np.isfinite(slowdown) and slowdown >= 1.0):
        raise InputError(f"slowdown: must be a finite number >= 1, got {slowdown}")
    if not (np.isfinite(min_segment) and min_segment > 0):
        raise InputError(f"min_segment: must be a finite number > 0, got {min_segment}")
    if int(iterations) < 0:
        raise InputError(f"iterations: must be >= 0, got {iterations}")
    h, c = time_parameterize_batch(Q[None], vmax, amax, time_scaling=time_scaling,
                                   iterations=int(iterations), min_segment=min_segment,
                                   slowdown=slowdown, solver="banded")
    knots = np.concatenate([[0.0], np.cumsum(h[0])])
    return JointTrajectory(knots=knots, coeffs=c[0], waypoints=Q.copy(), vmax=vmax, amax=amax,
                           time_scaling=time_scaling)
