"""Exact segment-versus-obstacle geometry, batched numpy reference.

Every function takes whole batches (structure of arrays) and one
:class:`~armplan.geometry.obstacles.Obstacles` set; no Python loop runs over
segments or points, only over the (at most 3) coordinates.

Definitions
-----------
A point is *free* when it is not strictly inside any obstacle: distance to a
sphere's centre ``>= r``, and not ``lo < p < hi`` in every coordinate of a box.
A closed segment ``a -> b`` is free when every point of it is free, so touching
a sphere, or a box face, edge or corner, is allowed mathematically.

Tolerance (the safety side)
---------------------------
Floating point cannot decide exact contact, so the collision *predicates*
(:func:`points_collide`, :func:`segments_collide`, the collision count of
:func:`path_costs`, :func:`~armplan.geometry.validate.validate_path`) are
conservative by a tiny relative margin: for each segment/obstacle pair

    tol = REL_TOL * max(|a|_inf, |b|_inf, |c|_inf, r or max(h))     (REL_TOL = 1e-12)

and the pair collides when the closest-point distance is ``< r + tol`` (sphere)
or the segment enters the open box grown by ``tol`` on every side (slab method
with strict inequalities). The rounding error of these formulas, and of a
sampled check ``a + t (b - a)``, is a few ``1e-16 * max(...)``, so anything they
call free is free under the plain definition; the price is that contact closer
than ``tol`` (exact tangency included) is reported as a collision. The measures
(:func:`segment_clearance`, :func:`segment_penetration`) use no tolerance.

Signed distance of a segment to a box (exact, closed form per piece)
---------------------------------------------------------------------
``g(t) = max_k (|a_k + t v_k - c_k| - h_k)`` is a lower bound of the box SDF and
equal to it inside the box; it is the maximum of ``2 d`` affine functions, so its
minimum over ``[0, 1]`` is attained at ``t = 0``, ``t = 1`` or a pairwise
intersection of the lines: we evaluate all of them. When that minimum is
negative it is the signed distance (the penetration depth, negated). Otherwise
the segment is outside and the distance is found exactly: the slab crossings cut
``[0, 1]`` into at most ``2 d + 1`` pieces on each of which the squared distance
is one quadratic in ``t``, minimised in closed form. Both are exact up to a few
ulps of rounding (far below 1e-12 relative).
"""
from __future__ import annotations

from itertools import combinations

import numpy as np

from ..errors import InputError
from .obstacles import Obstacles, box_mag, sphere_mag

REL_TOL = 1e-12
"""Relative safety margin of the collision predicates (see module docstring)."""

PUSH_MARGIN = 1e-9
"""Relative distance outside the surface where :func:`push_out` puts a waypoint."""

# ----------------------------------------------------------------------------------------------
# argument checks: one-line InputError naming the argument


def _check_obs(obs: Obstacles) -> None:
    if not isinstance(obs, Obstacles):
        raise InputError(f"obs: must be an armplan.geometry.Obstacles, got {type(obs).__name__}")


def _points(x: np.ndarray, name: str, dim: int, ndim: int = 2, finite: bool = True) -> np.ndarray:
    """``x`` as a float array of ``ndim`` axes whose last axis has length ``dim``."""
    try:
        x = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name}: must be an array of numbers ({e})") from None
    if x.ndim != ndim or x.shape[-1] != dim:
        want = "(" + ", ".join(["n"] * (ndim - 1) + [str(dim)]) + ")" if ndim > 1 else f"({dim},)"
        raise InputError(f"{name}: must have shape {want}, got {x.shape}")
    if finite and not np.isfinite(x).all():
        bad = np.argwhere(~np.isfinite(x))[0]
        raise InputError(f"{name}: contains NaN or inf at index {tuple(int(i) for i in bad)}")
    return x


def _segments(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> tuple[np.ndarray, np.ndarray]:
    _check_obs(obs)
    a = _points(a, "a", obs.dim)
    b = _points(b, "b", obs.dim)
    if a.shape != b.shape:
        raise InputError(f"b: must have the shape of a {a.shape}, got {b.shape}")
    return a, b


def _bounds(lower: np.ndarray, upper: np.ndarray, dim: int) -> tuple[np.ndarray, np.ndarray]:
    lo = _points(lower, "lower", dim, ndim=1)
    hi = _points(upper, "upper", dim, ndim=1)
    return lo, hi


# ----------------------------------------------------------------------------------------------
# per-pair kernels, shapes (n, S) or (n, B). Coordinates are summed in a fixed order (k = 0..d-1)
# so that the numba kernels in fast.py reproduce the same floating-point results.


def _seg_mag(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(a).max(axis=-1, initial=0.0), np.abs(b).max(axis=-1, initial=0.0))


def _sphere_d2(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Squared closest-point distance from each segment to each sphere centre, ``(n, S)``."""
    d = obs.dim
    v = b - a
    vv = np.zeros(len(a))
    for k in range(d):
        vv = vv + v[:, k] * v[:, k]
    u = [a[:, None, k] - obs.sphere_centers[None, :, k] for k in range(d)]  # relative to c: less rounding
    uv = np.zeros((len(a), obs.n_spheres))
    for k in range(d):
        uv = uv + u[k] * v[:, None, k]
    pos = vv > 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = np.where(pos[:, None], -uv / np.where(pos, vv, 1.0)[:, None], 0.0)
    t = np.clip(t, 0.0, 1.0)
    d2 = np.zeros_like(uv)
    for k in range(d):
        w = u[k] + t * v[:, None, k]
        d2 = d2 + w * w
    return d2


def _sphere_hit(a: np.ndarray, b: np.ndarray, obs: Obstacles, d2: np.ndarray | None = None) -> np.ndarray:
    if d2 is None:
        d2 = _sphere_d2(a, b, obs)
    tol = REL_TOL * np.maximum(_seg_mag(a, b)[:, None], sphere_mag(obs)[None, :])
    rt = obs.sphere_radii[None, :] + tol
    return d2 < rt * rt


def _box_hit(a: np.ndarray, b: np.ndarray, obs: Obstacles, grow: bool = True) -> np.ndarray:
    """Slab test, strict inequalities: does the segment enter the open (grown) box? ``(n, B)``."""
    n, B = len(a), obs.n_boxes
    tol = REL_TOL * np.maximum(_seg_mag(a, b)[:, None], box_mag(obs)[None, :]) if grow else 0.0
    v = b - a
    lo_t = np.zeros((n, B))
    hi_t = np.ones((n, B))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(obs.dim):
            lo = obs.box_centers[None, :, k] - obs.box_half[None, :, k] - tol
            hi = obs.box_centers[None, :, k] + obs.box_half[None, :, k] + tol
            ak = a[:, None, k]
            vk = v[:, None, k]
            par = vk == 0.0
            t1 = (lo - ak) / vk
            t2 = (hi - ak) / vk
            inside = (lo < ak) & (ak < hi)
            lo_t = np.where(par, np.where(inside, lo_t, np.inf), np.maximum(lo_t, np.minimum(t1, t2)))
            hi_t = np.where(par, hi_t, np.minimum(hi_t, np.maximum(t1, t2)))
    return lo_t < hi_t


_PAIRS: dict[int, tuple[np.ndarray, np.ndarray]] = {
    d: tuple(np.array(x) for x in zip(*combinations(range(2 * d), 2))) for d in (1, 2, 3, 4)
}


def _box_gmin(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """``min_t max_k (|a_k + t v_k - c_k| - h_k)`` over ``t`` in [0, 1], ``(n, B)``.

    Lines are numbered ``i = 2 k + (0 for +, 1 for -)``: slope ``s v_k``, intercept ``s u_k - h_k``.
    """
    d = obs.dim
    v = b - a
    u = a[:, None, :] - obs.box_centers[None, :, :]  # (n, B, d)
    h = obs.box_half[None, :, :]
    n, B = len(a), obs.n_boxes
    lines = range(2 * d)
    sign = [1.0 if i % 2 == 0 else -1.0 for i in lines]
    slope = np.stack([np.broadcast_to(sign[i] * v[:, None, i // 2], (n, B)) for i in lines], -1)
    icpt = np.stack([sign[i] * u[:, :, i // 2] - h[:, :, i // 2] for i in lines], -1)
    pi, pj = _PAIRS[d] if d in _PAIRS else tuple(np.array(x) for x in zip(*combinations(lines, 2)))
    den = slope[..., pi] - slope[..., pj]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tp = np.where(den != 0.0, (icpt[..., pj] - icpt[..., pi]) / np.where(den != 0.0, den, 1.0), 0.0)
    # candidates outside [0, 1] are clipped to the ends, which are candidates anyway
    t = np.concatenate([np.zeros((n, B, 1)), np.ones((n, B, 1)), np.clip(tp, 0.0, 1.0)], axis=-1)
    g = np.full(t.shape, -np.inf)
    for k in range(d):
        g = np.maximum(g, np.abs(u[:, :, k, None] + t * v[:, None, k, None]) - h[:, :, k, None])
    return g.min(axis=-1)


def _box_outside(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Exact distance from each segment to each closed box, ``(n, B)`` (0 when they meet)."""
    d = obs.dim
    n, B = len(a), obs.n_boxes
    v = b - a
    lo = obs.box_lo[None, :, :]
    hi = obs.box_hi[None, :, :]
    A = a[:, None, :]
    V = np.broadcast_to(v[:, None, :], (n, B, d))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cross = np.concatenate([(lo - A) / V, (hi - A) / V], axis=-1)
    cross = np.where(np.isfinite(cross), np.clip(cross, 0.0, 1.0), 0.0)
    ts = np.sort(np.concatenate([np.zeros((n, B, 1)), cross, np.ones((n, B, 1))], axis=-1), axis=-1)
    t0, t1 = ts[..., :-1], ts[..., 1:]  # (n, B, 2d+1) pieces with a fixed projection pattern
    tm = 0.5 * (t0 + t1)
    num = np.zeros(t0.shape)
    den = np.zeros(t0.shape)
    alpha, slope = [], []
    for k in range(d):
        pk = A[..., k, None] + tm * V[..., k, None]
        below = pk < lo[..., k, None]
        above = pk > hi[..., k, None]
        al = np.where(below, A[..., k, None] - lo[..., k, None],
                      np.where(above, A[..., k, None] - hi[..., k, None], 0.0))
        sl = np.where(below | above, V[..., k, None], 0.0)
        num = num + al * sl
        den = den + sl * sl
        alpha.append(al)
        slope.append(sl)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ts_ = np.where(den > 0.0, -num / np.where(den > 0.0, den, 1.0), t0)
    ts_ = np.clip(ts_, t0, t1)
    d2 = np.zeros(t0.shape)
    for k in range(d):
        w = alpha[k] + ts_ * slope[k]
        d2 = d2 + w * w
    return np.sqrt(d2.min(axis=-1))


def _sphere_sd(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    return np.sqrt(_sphere_d2(a, b, obs)) - obs.sphere_radii[None, :]


def _box_sd(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    g = _box_gmin(a, b, obs)
    if not (g >= 0.0).any():
        return g
    return np.where(g < 0.0, g, _box_outside(a, b, obs))


# ----------------------------------------------------------------------------------------------
# public API


def points_in_bounds(p: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Is each point inside the closed box ``[lower, upper]``?

    Parameters
    ----------
    p : (..., d) array; NaN coordinates give False
    lower, upper : (d,) arrays

    Returns
    -------
    (...,) bool array, shape ``p.shape[:-1]``
    """
    p = np.asarray(p, dtype=float)
    if p.ndim < 1:
        raise InputError(f"p: must have a last axis of length d, got shape {p.shape}")
    lo, hi = _bounds(lower, upper, p.shape[-1])
    return ((p >= lo) & (p <= hi)).all(axis=-1)


def points_collide(p: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Is each point strictly inside some obstacle (conservative by ``REL_TOL``)?

    Parameters
    ----------
    p : (n, d) finite array
    obs : Obstacles of dimension d

    Returns
    -------
    (n,) bool
    """
    _check_obs(obs)
    p = _points(p, "p", obs.dim)
    return _collide_masks(p, p, obs).any(axis=1)


def _collide_masks(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """``(n, S + B)`` bool: segment i collides with sphere j (first S columns) or box j."""
    return np.concatenate([_sphere_hit(a, b, obs), _box_hit(a, b, obs)], axis=1)


def segments_collide(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Does each closed segment ``a[i] -> b[i]`` enter the interior of an obstacle?

    Exact closest-point test for spheres and strict slab test for boxes, conservative by
    ``REL_TOL`` (see the module docstring). ``a[i] == b[i]`` is a point test.

    Parameters
    ----------
    a, b : (n, d) finite arrays
    obs : Obstacles of dimension d

    Returns
    -------
    (n,) bool
    """
    a, b = _segments(a, b, obs)
    # RRT and A* call this per expansion with a handful of segments: skip empty obstacle kinds
    hit = np.zeros(len(a), dtype=bool)
    if obs.n_spheres:
        hit |= _sphere_hit(a, b, obs).any(axis=1)
    if obs.n_boxes:
        hit |= _box_hit(a, b, obs).any(axis=1)
    return hit


def segment_signed_distances(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Signed distance of each segment to each obstacle, ``(n, S + B)`` (spheres first)."""
    a, b = _segments(a, b, obs)
    return np.concatenate([_sphere_sd(a, b, obs), _box_sd(a, b, obs)], axis=1)


def segment_clearance(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Minimum signed distance ``(n,)`` from each segment ``a[i] -> b[i]`` to the obstacle set (the
    arguments as :func:`segments_collide`).

    Positive outside, negative inside (minus the deepest penetration), ``+inf`` without
    obstacles. Exact up to rounding (closed form; see the module docstring for boxes).
    """
    sd = segment_signed_distances(a, b, obs)
    return sd.min(axis=1, initial=np.inf)


def segment_penetration(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    """Sum over obstacles of ``max(0, -signed distance)`` for each segment, ``(n,)``."""
    a, b = _segments(a, b, obs)
    return _penetration(a, b, obs)


def _penetration(a: np.ndarray, b: np.ndarray, obs: Obstacles) -> np.ndarray:
    d2 = _sphere_d2(a, b, obs)
    r = obs.sphere_radii[None, :]
    # same branch as the numba kernel: a sphere contributes only where d2 < r^2
    ps = np.where(d2 < r * r, r - np.sqrt(d2), 0.0).sum(axis=1)
    pb = np.maximum(0.0, -_box_gmin(a, b, obs)).sum(axis=1)
    return ps + pb


def path_costs(paths: np.ndarray, obs: Obstacles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Numpy reference of :func:`armplan.geometry.path_costs` (arguments already checked)."""
    P, M, d = paths.shape
    if M < 2:
        return np.zeros(P), np.zeros(P), np.zeros(P, dtype=np.int64)
    a = paths[:, :-1].reshape(-1, d)
    b = paths[:, 1:].reshape(-1, d)
    okp = np.isfinite(paths).all(axis=-1)
    ok = (okp[:, :-1] & okp[:, 1:]).reshape(-1)
    a = np.where(ok[:, None], a, 0.0)  # keep NaN out of the kernels; flagged below
    b = np.where(ok[:, None], b, 0.0)
    v = b - a
    vv = np.zeros(len(a))
    for k in range(d):
        vv = vv + v[:, k] * v[:, k]
    seg_len = np.where(ok, np.sqrt(vv), np.inf)
    hit = _collide_masks(a, b, obs).any(axis=1) | ~ok
    pen = np.where(ok, _penetration(a, b, obs), np.inf)
    shape = (P, M - 1)
    # sequential sums (cumsum) follow the left-to-right order of the numba loop; the per-segment
    # sums over obstacles may still differ from it in the last ulp
    length = np.cumsum(seg_len.reshape(shape), axis=1)[:, -1]
    penetration = np.cumsum(pen.reshape(shape), axis=1)[:, -1]
    return length, penetration, hit.reshape(shape).sum(axis=1).astype(np.int64)


def push_out_points(q: np.ndarray, obs: Obstacles, lo: np.ndarray, hi: np.ndarray, passes: int,
                    margin: float) -> np.ndarray:
    """Numpy reference of :func:`armplan.geometry.push_out` on points ``q (n, d)`` (checked; may be
    edited in place); returns the repaired, clipped points."""
    q = np.array(q, dtype=float)
    smag, bmag = sphere_mag(obs), box_mag(obs)
    for _ in range(passes):
        moved = False
        for s in range(obs.n_spheres):
            c, r = obs.sphere_centers[s], obs.sphere_radii[s]
            mag = np.maximum(np.abs(q).max(axis=1), smag[s])
            diff = q - c
            dist = np.sqrt((diff * diff).sum(axis=1))
            inside = dist < r + REL_TOL * mag  # the collision predicate, so the result tests free
            if not inside.any():
                continue
            moved = True
            dd, di = diff[inside], dist[inside]
            unit = np.zeros_like(dd)
            unit[:, 0] = 1.0
            nz = di > 0.0
            unit[nz] = dd[nz] / di[nz, None]
            q[inside] = c + unit * (r + margin * mag[inside])[:, None]
        for j in range(obs.n_boxes):
            c, h = obs.box_centers[j], obs.box_half[j]
            mag = np.maximum(np.abs(q).max(axis=1), bmag[j])
            diff = q - c
            inside = (np.abs(diff) < h + (REL_TOL * mag)[:, None]).all(axis=1)
            if not inside.any():
                continue
            moved = True
            idx = np.flatnonzero(inside)
            depth = h - np.abs(diff[idx])
            k = depth.argmin(axis=1)  # nearest face
            sign = np.where(diff[idx, k] >= 0.0, 1.0, -1.0)
            q[idx, k] = c[k] + sign * (h[k] + margin * mag[idx])
        if not moved:
            break
    return np.clip(q, lo, hi)
