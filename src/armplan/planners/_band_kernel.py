"""The elastic-band sweeps of memetic's refinement, compiled (point worlds of spheres and boxes).

One call runs several sweeps of the band (:func:`armplan.planners.memetic.band_sweeps` is the
reference in numpy; the same moves, the same acceptance rule, the same floating-point operations in
the same order, so the same points bit for bit: ``tests/planners/test_memetic_band.py``). Why it
exists: the numpy band asks ``problem.segments_free`` twice per sweep for a handful of segments, and
the ~0.1 ms of Python around each of those calls was 90 % of a refinement round (a 3-D round took
~12 ms, so at a 0.1 s budget the chosen path was barely refined and only 2-3 classes were probed).

Every acceptance test is the collision predicate of ``PointProblem.segments_free``: the bounds test
of :func:`armplan.geometry.points_in_bounds` and the compiled segment test
:func:`armplan.geometry.fast._segments_collide_kernel` itself (same tolerance, same booleans).
"""
from __future__ import annotations

import numba
import numpy as np

from ..geometry.fast import _segments_collide_kernel


@numba.njit(cache=True, fastmath=False, inline="always")
def _rowsum(u):  # pragma: no cover - compiled
    # numpy's add.reduce over a short contiguous row is sequential, ((u0 + u1) + u2) (checked in the test)
    s = u[0]
    for k in range(1, u.shape[0]):
        s += u[k]
    return s


@numba.njit(cache=True, fastmath=False)
def band_sweeps_kernel(q, step, sweeps, tiny, lo, hi, sx, sy, sz, sr, smag, bc, bh, bmag, rel):  # pragma: no cover
    """Up to ``sweeps`` band sweeps on ``q (n, d)`` and the per-point ``step`` (both in place).

    Returns ``(sweeps run, stopped)``: ``stopped`` when a sweep moved the points by less than
    ``tiny`` in total (the band has converged at this resolution).
    """
    n, d = q.shape
    # scratch rows: the tested segment's two ends, the chord, x - a, products, the candidate point
    w = np.empty((6, d))
    A, Bq = w[0:1], w[1:2]
    ab, xa, sq, cand = w[2], w[3], w[4], w[5]
    out = np.empty(1, dtype=np.bool_)
    for sw in range(sweeps):
        moved = 0.0
        for parity in (1, 2):
            for i in range(parity, n - 1, 2):
                for k in range(d):
                    ab[k] = q[i + 1, k] - q[i - 1, k]
                    xa[k] = q[i, k] - q[i - 1, k]
                for k in range(d):
                    sq[k] = ab[k] * ab[k]
                L2 = max(_rowsum(sq), 1e-300)
                for k in range(d):
                    sq[k] = xa[k] * ab[k]
                t = min(max(_rowsum(sq) / L2, 0.0), 1.0)
                ok = True
                for k in range(d):
                    # the bounds test of segments_free on all three points (closed box)
                    if not (lo[k] <= q[i - 1, k] and q[i - 1, k] <= hi[k] and lo[k] <= q[i + 1, k]
                            and q[i + 1, k] <= hi[k]):
                        ok = False
                for k in range(d):
                    proj = q[i - 1, k] + t * ab[k]
                    target = 0.5 * proj + 0.25 * (q[i - 1, k] + q[i + 1, k])
                    cand[k] = q[i, k] + step[i] * (target - q[i, k])
                    if not (lo[k] <= cand[k] and cand[k] <= hi[k]):
                        ok = False
                if ok:
                    for k in range(d):
                        A[0, k] = q[i - 1, k]
                        Bq[0, k] = cand[k]
                    _segments_collide_kernel(A, Bq, sx, sy, sz, sr, smag, bc, bh, bmag, rel, out)
                    ok = not out[0]
                if ok:
                    for k in range(d):
                        A[0, k] = cand[k]
                        Bq[0, k] = q[i + 1, k]
                    _segments_collide_kernel(A, Bq, sx, sy, sz, sr, smag, bc, bh, bmag, rel, out)
                    ok = not out[0]
                if ok:
                    for k in range(d):
                        moved += abs(cand[k] - q[i, k])
                        q[i, k] = cand[k]
                    step[i] = min(1.0, 2.0 * step[i])
                else:
                    step[i] *= 0.5
        if moved < tiny:
            return sw + 1, True
    return sweeps, False


def band_sweeps_compiled(q: np.ndarray, step: np.ndarray, sweeps: int, tiny: float, lower: np.ndarray,
                         upper: np.ndarray, obs) -> tuple[int, bool]:
    """:func:`band_sweeps_kernel` on ``q``/``step`` (float64, C order, modified in place) among ``obs``
    (:class:`~armplan.geometry.Obstacles` of spheres and boxes); returns ``(sweeps run, stopped)``."""
    from ..geometry.distance import REL_TOL

    ka = obs.kernel_arrays
    # fresh writeable bounds: a read-only array is another numba type (one more specialisation to load)
    return band_sweeps_kernel(q, step, int(sweeps), float(tiny), np.array(lower, np.float64),
                              np.array(upper, np.float64), ka.sx, ka.sy, ka.sz, ka.sr, ka.smag, ka.bc, ka.bh,
                              ka.bmag, REL_TOL)
