"""Compiled line times and path ranking times of the cycle-time planner (numba, serial).

Units: rad, rad/s, rad/s^2, rad/s^3, s. These are the numba implementations of
:func:`armplan.trajectory.bounds.line_time` (per joint line) and of the planner's ranking measure
(:meth:`armplan.planners.cycle_time._Search.path_times`, numpy reference :func:`path_times_numpy`), with the
same signatures on flat arrays. They evaluate the same expressions in the same order as the numpy
reference, so the two give the same numbers (tests compare them bit for bit); the planner spends a third of its
CPU in the numpy reference on 4-5-node paths (many tiny arrays), which is why they exist.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..trajectory.bounds import double_s_time, line_time


@nb.njit(cache=True, inline="always")
def _double_s(d: float, v: float, a: float, j: float) -> float:
    """Scalar :func:`armplan.trajectory.bounds.double_s_time` (same expressions, same order)."""
    d = abs(d)
    if not d > 0.0:
        return 0.0
    if v * j >= a * a:
        tj = a / j
        ta = tj + v / a
    else:
        tj = math.sqrt(v / j)
        ta = 2.0 * tj
    if d >= v * ta:
        return ta + d / v
    tj2 = a / j
    if d >= 2.0 * (a * a * a) / (j * j):
        return tj2 + 2.0 * math.sqrt((tj2 / 2.0) * (tj2 / 2.0) + d / a)
    return 4.0 * np.cbrt(d / (2.0 * j))  # libm's cbrt, as the numpy reference


@nb.njit(cache=True, inline="always")
def _line(qa: np.ndarray, qb: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray, k: float) -> float:
    lv = np.inf
    la = np.inf
    lj = np.inf
    for i in range(qa.shape[0]):
        d = abs(qb[i] - qa[i])
        if d > 0.0:
            lv = min(lv, vel[i] / d)
            la = min(la, acc[i] / d)
            lj = min(lj, jerk[i] / d)
    if not np.isfinite(lv):
        return 0.0
    return _double_s(1.0, k * lv, k * la, k * lj)


@nb.njit(cache=True)
def line_times_numba(qa: np.ndarray, qb: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray,
                     headroom: float) -> np.ndarray:
    """Line times ``(n,)`` of the joint lines ``qa[i] -> qb[i]`` (``(n, J)`` each), as :func:`line_time`."""
    k = 1.0 - headroom
    out = np.empty(qa.shape[0])
    for i in range(qa.shape[0]):
        out[i] = _line(qa[i], qb[i], vel, acc, jerk, k)
    return out


@nb.njit(cache=True)
def path_times_numba(q: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray, headroom: float,
                     gain: float) -> np.ndarray:
    """Ranking times ``(P,)`` of joint paths ``q (P, M, J)``: as :func:`path_times_numpy`."""
    P, M, J = q.shape
    k = 1.0 - headroom
    out = np.empty(P)
    run = np.empty(J)
    sg = np.empty(J)
    t = np.empty(J)
    for p in range(P):
        stop = 0.0
        for m in range(M - 1):
            stop += _line(q[p, m], q[p, m + 1], vel, acc, jerk, k)
        if M < 3 or gain == 0.0:
            out[p] = stop
            continue
        joint = -np.inf
        for i in range(J):
            v, a, j = k * vel[i], k * acc[i], k * jerk[i]
            x0 = q[p, 1, i] - q[p, 0, i]
            r = abs(x0)
            s = np.sign(x0)
            ti = 0.0
            for m in range(1, M - 1):
                x = q[p, m + 1, i] - q[p, m, i]
                sx = np.sign(x)
                if sx == s or sx == 0.0 or s == 0.0:
                    ti += 0.0
                    r = r + abs(x)
                    if s == 0.0:
                        s = sx
                else:
                    ti += _double_s(r, v, a, j)
                    r = abs(x)
                    s = sx
            joint = max(joint, ti + _double_s(r, v, a, j))
        out[p] = stop - gain * max(stop - joint, 0.0)
    return out


def line_times_numpy(qa: np.ndarray, qb: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray,
                     headroom: float) -> np.ndarray:
    """The numpy reference of :func:`line_times_numba` (:func:`armplan.trajectory.bounds.line_time`)."""
    return np.asarray(line_time(qa, qb, vel, acc, jerk, headroom), dtype=float).reshape(len(qa))


def path_times_numpy(q: np.ndarray, vel: np.ndarray, acc: np.ndarray, jerk: np.ndarray, headroom: float,
                     gain: float) -> np.ndarray:
    """Ranking times ``(P,)`` of joint paths ``q (P, M, J)`` (s): the stop-to-stop duration ``T_stop`` (the sum of
    the line times) less ``gain`` of what blending the corners could save at most, ``T_stop - T_joint``, where
    ``T_joint`` lets every joint run each of its monotone stretches (consecutive moves in one direction) as one
    double-S move (:func:`double_s_time`) -- a lower bound of any timing through these corners."""
    q = np.asarray(q, dtype=float)
    stop = np.asarray(line_time(q[:, :-1, :], q[:, 1:, :], vel, acc, jerk, headroom)).reshape(len(q), -1)
    stop = _seq_sum(stop)
    if q.shape[1] < 3 or gain == 0.0:
        return stop
    d = np.diff(q, axis=1)
    v, a, j = ((1.0 - headroom) * np.asarray(x, float) for x in (vel, acc, jerk))
    run, sg = np.abs(d[:, 0, :]), np.sign(d[:, 0, :])
    t = np.zeros_like(run)
    for k in range(1, d.shape[1]):
        x = d[:, k, :]
        sx = np.sign(x)
        same = (sx == sg) | (sx == 0) | (sg == 0)
        t += np.where(same, 0.0, double_s_time(run, v, a, j))
        run = np.where(same, run + np.abs(x), np.abs(x))
        sg = np.where(sg == 0, sx, np.where(same, sg, sx))
    joint = (t + double_s_time(run, v, a, j)).max(axis=-1)
    return stop - gain * np.maximum(stop - joint, 0.0)


def _seq_sum(x: np.ndarray) -> np.ndarray:
    """Row sums added left to right (numpy's pairwise sum orders long rows differently from a loop)."""
    out = np.zeros(len(x))
    for k in range(x.shape[1]):
        out = out + x[:, k]
    return out
