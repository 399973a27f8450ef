"""Self-collision: which link pairs are checked, their clearances, and sampled always/never-colliding pairs.

Unit of a pair: the **collision link** (:attr:`RobotModel.link_names`, ``Capsules.owner``). A pair of
collision links is checked unless it is in :attr:`RobotModel.allowed_pairs` (adjacent links, links of
one rigid body, SRDF ``disable_collisions``, an allowed-collision matrix, or pairs added by
:func:`sample_pairs`). Its clearance is the smallest ``d(segment_a, segment_b) - r_a - r_b`` over the
capsules of the two links (negative = overlap).

Continuous motions (used by :class:`~armplan.robot.collision.ArmCollision`): for capsules ``a`` on body
``k_a`` and ``b`` on body ``k_b > k_a`` the distance between them is invariant under the motion of body
``k_a``'s frame, so it changes only through joints ``k_a + 1 .. k_b``: per unit of the motion parameter
at most ``sum_{k_a < j <= k_b} |dq_j| r_jb`` (``r_jb`` any bound of the distance of ``b``'s segment
points from joint ``j``'s axis, as in the obstacle bound). See :func:`pair_rates`.

Sampling (as MoveIt's setup assistant does): :func:`sample_pairs` draws seeded random configurations
within the limits and reports the checked pairs in contact in **every** sample (``always``: e.g. a
sensor flange bolted to the wrist, missing from an SRDF) and in **no** sample (``never``), plus those in
contact at the model's reference configuration (``default``, reported, not added).
:func:`with_sampled_pairs` returns a model with the chosen categories added to ``allowed_pairs``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..geometry.primitives import seg_seg_dist
from .model import RobotModel

__all__ = ["SampledPairs", "link_clearances", "link_pairs", "sample_pairs", "seg_seg_dist", "self_pairs",
           "with_sampled_pairs"]


def self_pairs(model: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    """Capsule index pairs ``(ia, ib)`` checked for self-collision (``link[ia] <= link[ib]``, different
    bodies, owner pair not allowed); empty when ``model.self_collision`` is False."""
    c = model.capsules
    if not model.self_collision or len(c) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    ia, ib = np.triu_indices(len(c), k=1)
    la, lb = c.link[ia], c.link[ib]
    oa, ob = c.owner[ia], c.owner[ib]
    keep = (la != lb) & (oa != ob)
    allowed = model.allowed_pairs
    keep &= np.array([(min(x, y), max(x, y)) not in allowed for x, y in zip(oa, ob)], dtype=bool)
    ia, ib = ia[keep], ib[keep]
    swap = c.link[ia] > c.link[ib]
    return np.where(swap, ib, ia).astype(np.int64), np.where(swap, ia, ib).astype(np.int64)


def link_pairs(model: RobotModel, checked_only: bool = True) -> list[tuple[int, int]]:
    """Collision-link pairs ``(i, j)``, ``i < j``, on different bodies (only the checked ones by default)."""
    c = model.capsules
    body = {int(o): int(k) for o, k in zip(c.owner, c.link)}
    out = []
    for i in range(len(model.link_names)):
        for j in range(i + 1, len(model.link_names)):
            if i in body and j in body and body[i] != body[j]:
                if not checked_only or (i, j) not in model.allowed_pairs:
                    out.append((i, j))
    return out


@nb.njit(cache=True)
def _pair_clearances(w0: np.ndarray, w1: np.ndarray, rad: np.ndarray, ia: np.ndarray, ib: np.ndarray,
                     out: np.ndarray) -> None:
    """``out[p]`` = capsule-capsule clearance of pair ``p`` from world end points ``w0, w1 (C, 3)``."""
    for p in range(ia.shape[0]):
        a, b = ia[p], ib[p]
        out[p] = seg_seg_dist(w0[a], w1[a], w0[b], w1[b]) - rad[a] - rad[b]


def capsule_clearances_self(model: RobotModel, q: np.ndarray, ia: np.ndarray, ib: np.ndarray) -> np.ndarray:
    """``(n, P)`` clearances of capsule pairs ``(ia, ib)`` at configurations ``(n, dof)`` (m, bare capsules)."""
    from .collision import capsule_segments

    a, b = capsule_segments(model, np.atleast_2d(q), "base_link" if "base_link" in model.frames else None)
    out = np.empty((len(a), len(ia)))
    rad = np.ascontiguousarray(model.capsules.radius)
    for i in range(len(a)):
        _pair_clearances(np.ascontiguousarray(a[i]), np.ascontiguousarray(b[i]), rad, ia, ib, out[i])
    return out


def link_clearances(model: RobotModel, q: np.ndarray, pairs: list[tuple[int, int]]) -> np.ndarray:
    """``(n, len(pairs))`` clearance of each collision-link pair: min over their capsules' pairs (m)."""
    c = model.capsules
    ia, ib, col = [], [], []
    for k, (i, j) in enumerate(pairs):
        ci, cj = np.flatnonzero(c.owner == i), np.flatnonzero(c.owner == j)
        for x in ci:
            for y in cj:
                ia.append(x)
                ib.append(y)
                col.append(k)
    q = np.atleast_2d(q)
    if not ia:
        return np.full((len(q), len(pairs)), np.inf)
    cl = capsule_clearances_self(model, q, np.array(ia, np.int64), np.array(ib, np.int64))
    out = np.full((len(q), len(pairs)), np.inf)
    colv = np.array(col)
    for k in range(len(pairs)):
        out[:, k] = cl[:, colv == k].min(axis=1)
    return out


@dataclass(frozen=True)
class SampledPairs:
    """Outcome of :func:`sample_pairs` (pairs as collision-link name tuples)."""

    samples: int
    seed: int
    always: tuple[tuple[str, str], ...]
    never: tuple[tuple[str, str], ...]
    default: tuple[tuple[str, str], ...]
    contact_fraction: dict[tuple[str, str], float]

    def to_dict(self) -> dict:
        """JSON form."""
        return {"samples": self.samples, "seed": self.seed, "always": [list(p) for p in self.always],
                "never": [list(p) for p in self.never], "default": [list(p) for p in self.default]}


def sample_pairs(model: RobotModel, samples: int = 10000, seed: int = 0, q_default: np.ndarray | None = None,
                 chunk: int = 2000) -> SampledPairs:
    """Contact statistics of every checked collision-link pair over seeded random configurations.

    ``q_default``: reference configuration for the ``default`` category (default: mid-range).
    """
    pairs = link_pairs(model)
    names = model.link_names
    g = np.random.default_rng(seed)
    hits = np.zeros(len(pairs), dtype=np.int64)
    done = 0
    while done < samples:
        k = min(chunk, samples - done)
        q = model.random_configurations(k, g)
        hits += (link_clearances(model, q, pairs) < 0.0).sum(axis=0)
        done += k
    qd = model.mid if q_default is None else np.asarray(q_default, dtype=float)
    at_default = link_clearances(model, qd[None], pairs)[0] < 0.0
    nm = [(names[i], names[j]) for i, j in pairs]
    return SampledPairs(samples=samples, seed=seed,
                        always=tuple(p for p, h in zip(nm, hits) if h == samples),
                        never=tuple(p for p, h in zip(nm, hits) if h == 0),
                        default=tuple(p for p, d in zip(nm, at_default) if d),
                        contact_fraction={p: float(h) / samples for p, h in zip(nm, hits)})


def with_sampled_pairs(model: RobotModel, report: SampledPairs, categories: tuple[str, ...] = ("always", "never")
                       ) -> RobotModel:
    """A copy of ``model`` whose ``allowed_pairs`` also hold the pairs of ``categories`` of ``report``."""
    idx = {n: i for i, n in enumerate(model.link_names)}
    add = set(model.allowed_pairs)
    for cat in categories:
        for a, b in getattr(report, cat):
            add.add((min(idx[a], idx[b]), max(idx[a], idx[b])))
    return dataclasses.replace(model, allowed_pairs=frozenset(add))
