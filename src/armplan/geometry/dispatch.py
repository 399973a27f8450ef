"""The public batched geometry that has two implementations, and the one place that picks one.

The convention of :mod:`armplan.backend`: :mod:`armplan.geometry.distance` is the numpy reference,
:mod:`armplan.geometry.fast` the numba implementation, and each function here checks its
arguments once, resolves ``backend`` and calls the function **of the same name and signature** in
one of the two modules. Neither implementation module dispatches. ``fast`` (and numba) is imported
on first use only, so the reference works without compiling anything.
"""
from __future__ import annotations

from types import ModuleType

import numpy as np

from ..backend import resolve
from ..errors import InputError
from . import distance
from .distance import PUSH_MARGIN, _bounds, _check_obs, _points, _segments
from .obstacles import Obstacles


def implementation(backend: str = "auto", field: str = "backend") -> ModuleType:
    """The module that implements the two-backend functions for ``backend``: ``distance`` or ``fast``."""
    if resolve(backend, field) == "numpy":
        return distance
    from . import fast  # numba is imported (and the kernels compiled or loaded) here, once

    return fast


def path_costs(paths: np.ndarray, obs: Obstacles, backend: str = "auto"
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Length, penetration and number of colliding segments of a population of polylines.

    Parameters
    ----------
    paths : (P, M, d) array of P polylines of M points each
    obs : Obstacles of dimension d
    backend : ``"auto"``, ``"numba"`` or ``"numpy"`` (:mod:`armplan.backend`); both give the same numbers

    Returns
    -------
    length : (P,) sum of segment lengths
    penetration : (P,) sum over segments of :func:`~armplan.geometry.segment_penetration`
    n_colliding : (P,) int64, segments for which :func:`~armplan.geometry.segments_collide` is true

    Notes
    -----
    A segment with a NaN or inf coordinate counts as colliding and adds ``+inf`` to both the
    length and the penetration, so that such a path ranks last instead of poisoning a sort.
    """
    _check_obs(obs)
    paths = _points(paths, "paths", obs.dim, ndim=3, finite=False)
    return implementation(backend).path_costs(paths, obs)


def push_out(waypoints: np.ndarray, obs: Obstacles, lower: np.ndarray, upper: np.ndarray,
             passes: int = 3, backend: str = "auto") -> np.ndarray:
    """Move waypoints that lie inside an obstacle to just outside its surface (repair step).

    A waypoint inside a sphere moves radially (from the exact centre: along the first axis)
    to distance ``r + PUSH_MARGIN * scale``; one inside a box moves through its nearest face
    to ``PUSH_MARGIN * scale`` beyond it, where ``scale = max(|p|_inf, |c|_inf, r or max h)``.
    Obstacles are visited in order, for up to ``passes`` rounds (a move can land in another
    obstacle); the result is then clipped to the bounds. It is not guaranteed to be free.

    Parameters
    ----------
    waypoints : (P, K, d) array (any (..., d) is accepted)
    obs : Obstacles of dimension d
    lower, upper : (d,) bounds
    passes : rounds over the obstacles (at least 1)
    backend : ``"auto"``, ``"numba"`` or ``"numpy"``; both give the same numbers

    Returns
    -------
    new array of the same shape
    """
    _check_obs(obs)
    w = np.asarray(waypoints, dtype=float)
    if w.ndim < 1 or w.shape[-1] != obs.dim:
        raise InputError(f"waypoints: must have shape (P, K, {obs.dim}), got {w.shape}")
    lo, hi = _bounds(lower, upper, obs.dim)
    q = w.reshape(-1, obs.dim).copy()
    out = implementation(backend).push_out_points(q, obs, lo, hi, max(1, int(passes)), PUSH_MARGIN)
    return out.reshape(w.shape)


def segments_collide(a: np.ndarray, b: np.ndarray, obs: Obstacles, backend: str = "auto") -> np.ndarray:
    """Does each closed segment ``a[i] -> b[i]`` enter the interior of an obstacle?

    :func:`armplan.geometry.segments_collide` (the numpy reference, same booleans) behind the
    backend switch; planners ask it through ``Problem.segments_free`` thousands of times per run.

    Parameters
    ----------
    a, b : (n, d) finite arrays
    obs : Obstacles of dimension d
    backend : ``"auto"``, ``"numba"`` or ``"numpy"`` (:mod:`armplan.backend`)

    Returns
    -------
    (n,) bool
    """
    a, b = _segments(a, b, obs)
    return implementation(backend).segments_collide(a, b, obs)


def points_collide(p: np.ndarray, obs: Obstacles, backend: str = "auto") -> np.ndarray:
    """Is each point ``p (n, d)`` strictly inside some obstacle? :func:`armplan.geometry.points_collide`
    behind the backend switch (same booleans)."""
    _check_obs(obs)
    p = _points(p, "p", obs.dim)
    return implementation(backend).points_collide(p, obs)


__all__ = ["implementation", "path_costs", "points_collide", "push_out", "segments_collide"]
