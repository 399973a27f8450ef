"""Verdicts on finished paths: the exact :func:`validate_path` and the brute-force :func:`dense_check`.

:func:`validate_path` uses the exact (slightly conservative, see
:mod:`armplan.geometry.distance`) predicates and says in one line what is wrong.
:func:`dense_check` is the independent reference of the tests: it samples every segment
and applies the plain definition of a free point to each sample, with no tolerance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import distance as _d
from .obstacles import Obstacles


@dataclass(frozen=True)
class PathCheck:
    """Verdict on one path: ``valid``; if not, a one-line ``reason`` and the first bad ``segment``."""

    valid: bool
    reason: str = ""
    segment: int | None = None

    def __bool__(self) -> bool:
        return self.valid


def _fmt(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:g}" for x in np.asarray(v, dtype=float)) + ")"


def _obstacle(obs: Obstacles, col: int) -> str:
    if col < obs.n_spheres:
        return (f"sphere {col} (center {_fmt(obs.sphere_centers[col])}, "
                f"radius {obs.sphere_radii[col]:g})")
    j = col - obs.n_spheres
    return f"box {j} (center {_fmt(obs.box_centers[j])}, size {_fmt(2 * obs.box_half[j])})"


def validate_path(path: np.ndarray, lower: np.ndarray, upper: np.ndarray, obs: Obstacles) -> PathCheck:
    """Exact check of one polyline: finite, right shape, in bounds, every segment free.

    Problems with ``path`` itself (shape, NaN, bounds, collisions) give an invalid
    :class:`PathCheck`, never an exception; the first problem along the path is reported.
    A single point is a valid path when the point is free.

    Parameters
    ----------
    path : (n, d) array
    lower, upper : (d,) bounds (inclusive)
    obs : Obstacles of dimension d

    Returns
    -------
    PathCheck

    Raises
    ------
    InputError
        when ``obs``, ``lower`` or ``upper`` are malformed (the caller's set-up, not the path).
    """
    _d._check_obs(obs)
    d = obs.dim
    lo, hi = _d._bounds(lower, upper, d)
    try:
        p = np.asarray(path, dtype=float)
    except (TypeError, ValueError) as e:
        return PathCheck(False, f"path: not an array of numbers ({e})")
    if p.ndim != 2 or p.shape[1] != d:
        return PathCheck(False, f"path: must have shape (n, {d}), got {p.shape}")
    n = len(p)
    if n == 0:
        return PathCheck(False, "path: is empty")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        what = "NaN" if np.isnan(p[i]).any() else "inf"
        return PathCheck(False, f"point {i} {_fmt(p[i])} contains {what}", max(0, i - 1) if n > 1 else None)
    inb = _d.points_in_bounds(p, lo, hi)
    if n == 1:
        if not inb[0]:
            return PathCheck(False, f"point 0 {_fmt(p[0])} is outside the bounds [{_fmt(lo)}, {_fmt(hi)}]")
        hits = _d._collide_masks(p, p, obs)[0]
        if hits.any():
            col = int(np.argmax(hits))
            return PathCheck(False, f"point 0 {_fmt(p[0])} is inside obstacle {_obstacle(obs, col)}")
        return PathCheck(True)
    a, b = p[:-1], p[1:]
    hits = _d._collide_masks(a, b, obs)
    seg_bad = hits.any(axis=1)
    pt_bad = ~inb
    # first problem along the path: point i out of bounds spoils segment max(i-1, 0)
    first_pt = int(np.argmax(pt_bad)) if pt_bad.any() else n
    first_seg = int(np.argmax(seg_bad)) if seg_bad.any() else n
    if first_pt < n and max(first_pt - 1, 0) <= first_seg:
        i = first_pt
        return PathCheck(False, f"point {i} {_fmt(p[i])} is outside the bounds [{_fmt(lo)}, {_fmt(hi)}]",
                         max(i - 1, 0))
    if first_seg < n:
        i = first_seg
        col = int(np.argmax(hits[i]))
        sd = _d.segment_signed_distances(a[i:i + 1], b[i:i + 1], obs)[0, col]
        how = (f"enters obstacle {_obstacle(obs, col)}, penetration depth {-sd:.3g}" if sd < 0 else
               f"touches obstacle {_obstacle(obs, col)} (clearance {sd:.3g} is within the "
               f"safety tolerance {_d.REL_TOL:g} x scale)")
        return PathCheck(False, f"segment {i} (from {_fmt(a[i])} to {_fmt(b[i])}) {how}", i)
    return PathCheck(True)


@dataclass(frozen=True)
class PointIssue:
    """Why a point is not free, by the planners' own predicates.

    kind : ``"bounds"`` (outside the closed bounds), ``"inside"`` (strictly inside an obstacle) or
        ``"touching"`` (outside or on the surface, but closer than the collision tolerance)
    obstacle : column of the obstacle (spheres first, then boxes), None for ``"bounds"``
    distance : signed distance to that obstacle (< 0 inside), None for ``"bounds"``
    tolerance : the collision tolerance ``REL_TOL x scale`` of that point/obstacle pair
    text : one line, e.g. ``"lies inside sphere 2 (center (8, 6), radius 3), depth 0.5"``
    """

    kind: str
    obstacle: int | None
    distance: float | None
    tolerance: float | None
    text: str


def point_issue(p: np.ndarray, lower: np.ndarray, upper: np.ndarray, obs: Obstacles) -> PointIssue | None:
    """``None`` when ``p`` is free (the test of ``points_in_bounds`` and ``points_collide``), else why not.

    The world loader and every point problem use this, so a start or goal the loader accepts is
    one the planners accept, and a refusal says which obstacle and by how much.
    """
    q = np.asarray(p, dtype=float).reshape(1, -1)
    lo, hi = _d._bounds(lower, upper, q.shape[1])
    if not np.isfinite(q).all() or not _d.points_in_bounds(q, lo, hi)[0]:
        return PointIssue("bounds", None, None, None, f"lies outside the bounds [{_fmt(lo)}, {_fmt(hi)}]")
    _d._check_obs(obs)
    hits = _d._collide_masks(q, q, obs)[0]
    if not hits.any():
        return None
    col = int(np.argmax(hits))
    sd = float(_d.segment_signed_distances(q, q, obs)[0, col])
    mag = _d.sphere_mag(obs)[col] if col < obs.n_spheres else _d.box_mag(obs)[col - obs.n_spheres]
    tol = _d.REL_TOL * max(float(np.abs(q).max()), float(mag))
    if sd < 0:
        return PointIssue("inside", col, sd, tol, f"lies inside {_obstacle(obs, col)}, depth {-sd:.3g}")
    return PointIssue("touching", col, sd, tol,
                      f"is {sd:.3g} from the surface of {_obstacle(obs, col)}: closer than the collision "
                      f"tolerance {tol:.3g} ({_d.REL_TOL:g} x scale), which counts as touching")


def dense_check(path: np.ndarray, lower: np.ndarray, upper: np.ndarray, obs: Obstacles,
                step: float) -> bool:
    """Brute-force validity: sample every segment at spacing ``<= step`` and test each sample.

    A sample is free when it is inside the closed bounds, at distance ``>= r`` from every
    sphere centre and not strictly inside any box (``lo < p < hi`` in every coordinate).
    No tolerance. It can miss intrusions shorter than ``step``; it is the tests' reference.

    Parameters
    ----------
    path : (n, d) array
    lower, upper : (d,) bounds
    obs : Obstacles of dimension d
    step : float > 0, maximal spacing of the samples

    Returns
    -------
    bool, True when no sample is in collision or out of bounds
    """
    _d._check_obs(obs)
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise InputError(f"step: must be a finite number > 0, got {step!r}")
    p = _d._points(path, "path", obs.dim, finite=False)
    lo, hi = _d._bounds(lower, upper, obs.dim)
    if len(p) == 0 or not np.isfinite(p).all():
        return False
    blo, bhi = obs.box_lo, obs.box_hi
    segs = [(p[0], p[0])] if len(p) == 1 else list(zip(p[:-1], p[1:]))
    for a, b in segs:
        k = max(2, int(math.ceil(float(np.linalg.norm(b - a)) / step)) + 1)
        for t in np.array_split(np.linspace(0.0, 1.0, k), max(1, k // 100_000)):
            q = a + t[:, None] * (b - a)
            if t[-1] == 1.0:
                q[-1] = b  # the end point itself, not a rounded copy
            if not ((q >= lo) & (q <= hi)).all():
                return False
            if obs.n_spheres:
                dist = np.sqrt(((q[:, None, :] - obs.sphere_centers[None]) ** 2).sum(axis=-1))
                if (dist < obs.sphere_radii[None]).any():
                    return False
            if obs.n_boxes:
                inside = ((q[:, None, :] > blo[None]) & (q[:, None, :] < bhi[None])).all(axis=-1)
                if inside.any():
                    return False
    return True
