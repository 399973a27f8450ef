"""Free end configurations of an arm problem: every way the arm can stand at its start and goal.

Units: rad (FANUC joint values), m. A world gives the start and goal **flange positions** only; the
flange orientation at each is free (the obstacle-free duration bound of
:mod:`armplan.trajectory.bounds` assumes the same). :func:`end_configurations` lists, for each end,
configurations that put the flange exactly there and are usable as a path's first or last node:

* flange orientations: ``n_orientations`` seeded uniform random rotations, plus the problem's own
  fixed-wrist IK configuration (so the set never loses the paper's choice);
* every analytic IK branch (shoulder, elbow, wrist flip: 8) of each orientation;
* every turn of the joints whose range exceeds 2 pi (J1 near +-180 deg, J4, J6: ``q +- 2 pi`` where
  that is within the limits) -- they are different configurations with different joint motions;
* kept when within every joint limit (box and coupled), the flange within ``1e-7`` m of the point, and
  the whole arm at least ``margin`` from every obstacle (the problem's own clearance check).

Duplicates (all joints within ``1e-6`` rad) are removed; the order is deterministic for a seed.
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

TWO_PI = 2.0 * np.pi
POSITION_TOL = 1e-7  #: m, how far the flange of an end configuration may be from its point


class EndSets(NamedTuple):
    """Free configurations ``(n, 6)`` (FANUC, rad) at the start and at the goal."""

    start: np.ndarray
    goal: np.ndarray


def _turns(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``q`` and its other turns (``+- 2 pi`` on each joint whose range allows it)."""
    out = [q]
    for j in np.flatnonzero(upper - lower > np.pi):
        more = []
        for x in out:
            for k in (-1.0, 1.0):
                y = x.copy()
                y[:, j] += k * TWO_PI
                more.append(y[(y[:, j] >= lower[j]) & (y[:, j] <= upper[j])])
        out += more
    return np.concatenate(out)


def _dedupe(q: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    key = np.round(q / tol).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return q[np.sort(idx)]


def free_configurations(arm: Any, point: np.ndarray, rotations: np.ndarray, extra: np.ndarray | None = None
                        ) -> np.ndarray:
    """Free configurations ``(n, 6)`` of ``arm`` (an :class:`~armplan.problems.arm.ArmProblem`) with the flange at
    ``point`` (m, planning frame) for flange rotations ``(k, 3, 3)`` (module docstring); ``extra``: more
    candidate configurations ``(e, 6)`` put through the same filters."""
    from ..robot.ik import _analytic  # the 8 branches in one vectorised call
    from ..robot.kinematics import fk

    m = arm.robot
    if getattr(arm, "analytic", True):
        T = np.broadcast_to(np.eye(4), (len(rotations), 4, 4)).copy()
        T[:, :3, :3] = rotations
        T[:, :3, 3] = point
        sols, reach = _analytic(m, T, np.zeros((len(T), 6)), arm.frame)
        q = sols[reach]
    else:
        # no closed-form branches for this chain (a UR5, a 7-axis arm): only the problem's own numeric-IK
        # configuration is a candidate, i.e. the end is as with ends="ik" (a numeric IK per random orientation
        # would cost 30-60 ms each)
        q = np.zeros((0, m.dof))
    if extra is not None:
        q = np.concatenate([np.asarray(extra, float).reshape(-1, m.dof), q])
    q = q[np.all(np.isfinite(q), axis=1)]
    lo, hi = np.asarray(m.lower, float), np.asarray(m.upper, float)
    q = _dedupe(_turns(q, lo, hi))
    q = q[m.within_limits(q)]
    if not len(q):
        return q
    err = np.linalg.norm(fk(m, q, arm.frame)[:, m.dof, :3, 3] - point, axis=1)
    q = q[err <= POSITION_TOL]
    if not len(q):
        return q
    return q[arm.robot_clearance(q) >= arm.margin]


def end_configurations(arm: Any, n_orientations: int = 128, rng: np.random.Generator | int = 0) -> EndSets:
    """The free start and goal configurations of an arm problem (module docstring).

    Parameters
    ----------
    arm : ArmProblem
    n_orientations : random flange orientations per end
    rng : seed or generator of the orientations
    """
    from scipy.spatial.transform import Rotation

    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    # the arm problem's flange points (a world may give its ends as joints: then their flange positions)
    own = arm.configurations(np.stack([arm.start, arm.goal]))
    sets = []
    for k, p in enumerate((np.asarray(arm.start, float), np.asarray(arm.goal, float))):
        R = Rotation.random(n_orientations, random_state=gen).as_matrix() if n_orientations else np.zeros((0, 3, 3))
        extra = own[0][k:k + 1] if own[1][k] == 0 else None
        sets.append(free_configurations(arm, p, R, extra))
    return EndSets(sets[0], sets[1])
