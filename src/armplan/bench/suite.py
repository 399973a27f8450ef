"""A seeded generalisation suite: point worlds that no planner was tuned on.

Every world is a pure function of ``(kind, dim, seed)`` (and :data:`VERSION`), so a seed range
names a fixed set of worlds. Bounds are ``[0, 50]^dim`` in the dimensionless unit of the paper's
worlds; start and goal are drawn anywhere in the free space (clearance >= 0.3 from every obstacle,
at least 40 % of the bounds diagonal apart), not only at the corners.

Kinds (:data:`KINDS`):

``random``  10-60 spheres and boxes of varied size (radius 1-6, box edges 1-10), overlaps allowed.
``dense``   100-300 small spheres and boxes (radius 0.4-2.2, edges 0.8-4).
``narrow``  a wall across the world with 1-3 gaps 0.6-1.5 wide (2-D slots, 3-D square holes), start
            on one side and goal on the other, plus 10-40 clutter obstacles.
``maze``    a perfect maze (recursive backtracker) of 6x6 to 10x10 cells in 2-D, 3x3x3 to 4x4x4 in
            3-D; walls are boxes 0.6-1.2 thick that overlap at the junctions and run past the bounds
            (no zero-width gaps anywhere); start and goal in random cells.
``trap``    a bug trap: a cup of boxes around the start, opening away from the goal, plus 10-40
            clutter obstacles.
``nopath``  the goal sealed inside a closed shell of boxes (4 in 2-D, 6 in 3-D) plus clutter: no
            path exists, by construction.

Randomly cluttered worlds may have no path by chance; :func:`reference` decides it exactly in 2-D
(:mod:`armplan.optimum`), and in 3-D a world is counted as solvable only if a long reference run
found a path (``benchmarks/generalisation.py`` documents how the best-known lengths were made).

The seed ranges used in this repository: **tuning** seeds ``0-99`` (``TUNE_SEEDS``; every default
chosen for issue 11 was tuned on these), **report** seeds ``1000-1099`` (``REPORT_SEEDS``; only
measured, never tuned on).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from ..world import World, world_from_dict

#: bump when a generator changes (it renames every world, so cached reference lengths never mix)
VERSION = 1
KINDS = ("random", "dense", "narrow", "maze", "trap", "nopath")
TUNE_SEEDS = range(0, 100)
REPORT_SEEDS = range(1000, 1100)
SIZE = 50.0
_CLEAR = 0.3


@dataclass(frozen=True)
class Case:
    """One suite world: ``world`` and what the generator knows about it (``has_path`` is ``False``
    only when no path exists by construction; ``None`` when the generator does not know)."""

    kind: str
    dim: int
    seed: int
    world: World
    has_path: bool | None

    @property
    def name(self) -> str:
        return self.world.name


def _sphere(c: Iterable[float], r: float) -> dict[str, Any]:
    return {"type": "sphere", "center": [float(x) for x in c], "radius": float(r)}


def _box(c: Iterable[float], size: Iterable[float]) -> dict[str, Any]:
    return {"type": "box", "center": [float(x) for x in c], "size": [float(x) for x in size]}


def _box_lohi(lo: np.ndarray, hi: np.ndarray) -> dict[str, Any]:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return _box((lo + hi) / 2, hi - lo)


def _clutter(rng: np.random.Generator, dim: int, n: int, r: tuple[float, float], e: tuple[float, float],
             p_box: float = 0.4) -> list[dict[str, Any]]:
    out = []
    for _ in range(n):
        c = rng.uniform(0, SIZE, dim)
        if rng.random() < p_box:
            out.append(_box(c, rng.uniform(*e, dim)))
        else:
            out.append(_sphere(c, rng.uniform(*r)))
    return out


def _clearance(p: np.ndarray, obs: list[dict[str, Any]]) -> float:
    """Distance from ``p`` to the nearest obstacle surface (negative inside)."""
    best = math.inf
    for o in obs:
        c = np.asarray(o["center"], float)
        if o["type"] == "sphere":
            d = float(np.linalg.norm(p - c)) - o["radius"]
        else:
            q = np.abs(p - c) - np.asarray(o["size"], float) / 2
            d = float(np.linalg.norm(np.maximum(q, 0))) + min(float(q.max()), 0.0)
        best = min(best, d)
    return best


def _free_point(rng: np.random.Generator, dim: int, obs: list[dict[str, Any]], region: tuple | None = None,
                tries: int = 4000) -> np.ndarray | None:
    lo, hi = (np.zeros(dim) + 0.5, np.full(dim, SIZE - 0.5)) if region is None else region
    for _ in range(tries):
        p = rng.uniform(lo, hi)
        if _clearance(p, obs) >= _CLEAR:
            return p
    return None


def _endpoints(rng: np.random.Generator, dim: int, obs: list[dict[str, Any]], rs: tuple | None = None,
               rg: tuple | None = None, sep: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    diag = SIZE * math.sqrt(dim)
    for _ in range(200):
        s = _free_point(rng, dim, obs, rs)
        g = _free_point(rng, dim, obs, rg)
        if s is not None and g is not None and np.linalg.norm(g - s) >= sep * diag:
            return s, g
    raise RuntimeError("suite generator: no free start/goal pair")  # pragma: no cover - never seen


# -- generators: each returns (obstacles, start, goal, has_path) ---------------------------------


def _gen_random(rng, dim):
    obs = _clutter(rng, dim, int(rng.integers(10, 61)), (1.0, 6.0), (1.0, 10.0))
    return obs, *_endpoints(rng, dim, obs), None


def _gen_dense(rng, dim):
    n = int(rng.integers(100, 301))
    obs = _clutter(rng, dim, n, (0.4, 2.2 if dim == 2 else 2.6), (0.8, 4.0 if dim == 2 else 4.5))
    return obs, *_endpoints(rng, dim, obs), None


def _gen_narrow(rng, dim):
    axis = int(rng.integers(dim))
    x = rng.uniform(18, 32)
    t = rng.uniform(0.8, 2.0)
    others = [k for k in range(dim) if k != axis]
    obs: list[dict[str, Any]] = []
    ngap = int(rng.integers(1, 4))
    if dim == 2:
        k = others[0]
        widths = rng.uniform(0.6, 1.5, ngap)
        centers = np.sort(rng.uniform(3, SIZE - 3, ngap))
        edges = [-1.0]
        for c, w in zip(centers, widths):
            edges += [c - w / 2, c + w / 2]
        edges.append(SIZE + 1)
        for a, b in zip(edges[0::2], edges[1::2]):
            if b > a:
                lo, hi = np.zeros(2), np.zeros(2)
                lo[axis], hi[axis] = x - t / 2, x + t / 2
                lo[k], hi[k] = a, b
                obs.append(_box_lohi(lo, hi))
    else:
        # a wall of four boxes around one square hole, the others closed off: ngap = 1 in 3-D
        k1, k2 = others
        w = rng.uniform(0.6, 1.5)
        hc = rng.uniform(5, SIZE - 5, 2)
        spans = [((-1, hc[0] - w / 2), (-1, SIZE + 1)), ((hc[0] + w / 2, SIZE + 1), (-1, SIZE + 1)),
                 ((hc[0] - w / 2, hc[0] + w / 2), (-1, hc[1] - w / 2)),
                 ((hc[0] - w / 2, hc[0] + w / 2), (hc[1] + w / 2, SIZE + 1))]
        for (a1, b1), (a2, b2) in spans:
            lo, hi = np.zeros(3), np.zeros(3)
            lo[axis], hi[axis] = x - t / 2, x + t / 2
            lo[k1], hi[k1], lo[k2], hi[k2] = a1, b1, a2, b2
            obs.append(_box_lohi(lo, hi))
    wall = list(obs)
    clutter = _clutter(rng, dim, int(rng.integers(10, 41)), (1.0, 4.0), (1.0, 6.0))
    # clutter must not plug the gaps: drop pieces within 2 of the wall plane
    clutter = [o for o in clutter if abs(o["center"][axis] - x) > 2 + (o.get("radius") or max(o["size"]) / 2)]
    obs = wall + clutter
    lo_s, hi_s = np.full(dim, 0.5), np.full(dim, SIZE - 0.5)
    lo_g, hi_g = lo_s.copy(), hi_s.copy()
    hi_s[axis] = x - t / 2 - 1
    lo_g[axis] = x + t / 2 + 1
    if rng.random() < 0.5:
        (lo_s, hi_s), (lo_g, hi_g) = (lo_g, hi_g), (lo_s, hi_s)
    s, g = _endpoints(rng, dim, obs, (lo_s, hi_s), (lo_g, hi_g), sep=0.2)
    return obs, s, g, None


def _maze_walls(rng: np.random.Generator, dim: int, n: int, t: float) -> list[dict[str, Any]]:
    cell = SIZE / n
    shape = (n,) * dim
    seen = np.zeros(shape, dtype=bool)
    open_: set[tuple] = set()  # (cell, axis) with the wall on the + side of cell along axis removed
    start = tuple(int(v) for v in rng.integers(0, n, dim))
    stack = [start]
    seen[start] = True
    while stack:
        c = stack[-1]
        nb = []
        for ax in range(dim):
            for s in (-1, 1):
                q = list(c)
                q[ax] += s
                if 0 <= q[ax] < n and not seen[tuple(q)]:
                    nb.append((ax, s, tuple(q)))
        if not nb:
            stack.pop()
            continue
        ax, s, q = nb[int(rng.integers(len(nb)))]
        open_.add((c if s > 0 else q, ax))
        seen[q] = True
        stack.append(q)
    walls = []
    for c in np.ndindex(*shape):
        for ax in range(dim):
            if c[ax] == n - 1 or (c, ax) in open_:
                continue
            lo = np.array(c, float) * cell - t / 2
            hi = (np.array(c, float) + 1) * cell + t / 2
            lo[ax] = (c[ax] + 1) * cell - t / 2
            hi[ax] = (c[ax] + 1) * cell + t / 2
            # walls on the border run past the bounds: no zero-width gap between a wall and a bound
            lo = np.where(lo < t, -1.0, lo)
            hi = np.where(hi > SIZE - t, SIZE + 1.0, hi)
            walls.append(_box_lohi(lo, hi))
    return walls


def _gen_maze(rng, dim):
    n = int(rng.integers(6, 11)) if dim == 2 else int(rng.integers(3, 5))
    t = rng.uniform(0.6, 1.2)
    obs = _maze_walls(rng, dim, n, t)
    if len(obs) < 10:  # pragma: no cover - a 3x3x3 maze has 27 walls
        obs += _clutter(rng, dim, 10 - len(obs), (0.5, 1.0), (0.5, 1.0))
    cell = SIZE / n
    while True:
        a, b = (tuple(int(v) for v in rng.integers(0, n, dim)) for _ in range(2))
        if sum(abs(x - y) for x, y in zip(a, b)) >= n // 2 + 1:
            break
    regions = [(np.array(c) * cell + t / 2 + 0.4, (np.array(c) + 1) * cell - t / 2 - 0.4) for c in (a, b)]
    s, g = _endpoints(rng, dim, obs, regions[0], regions[1], sep=0.0)
    return obs, s, g, True


def _cup(center: np.ndarray, half: float, t: float, opening_axis: int, opening_sign: int, dim: int,
         closed: bool = False) -> list[dict[str, Any]]:
    """Box walls of a hollow cube ``center +- half`` (thickness t), the face at ``opening_sign``
    along ``opening_axis`` left open unless ``closed``."""
    out = []
    for ax in range(dim):
        for s in (-1, 1):
            if not closed and ax == opening_axis and s == opening_sign:
                continue
            lo = center - half - t
            hi = center + half + t
            if s < 0:
                hi = hi.copy()
                hi[ax] = center[ax] - half
            else:
                lo = lo.copy()
                lo[ax] = center[ax] + half
            out.append(_box_lohi(lo, hi))
    return out


def _gen_trap(rng, dim):
    half = rng.uniform(3, 7)
    t = rng.uniform(0.6, 1.5)
    c = rng.uniform(half + t + 2, SIZE - half - t - 2, dim)
    # the goal far from the cup; the opening on the side away from it
    for _ in range(1000):
        g = rng.uniform(0.5, SIZE - 0.5, dim)
        if np.linalg.norm(g - c) > 0.4 * SIZE * math.sqrt(dim):
            break
    ax = int(np.argmax(np.abs(g - c)))
    sign = -1 if g[ax] > c[ax] else 1
    cup = _cup(c, half, t, ax, sign, dim)
    clutter = _clutter(rng, dim, int(rng.integers(10, 41)), (1.0, 4.0), (1.0, 6.0))
    clutter = [o for o in clutter if np.max(np.abs(np.asarray(o["center"]) - c)) > half + t + 3 + 4]
    obs = cup + clutter
    s = _free_point(rng, dim, obs, (c - half + 0.5, c + half - 0.5))
    if _clearance(g, obs) < _CLEAR:
        g = _free_point(rng, dim, obs)
    return obs, s, g, None


def _gen_nopath(rng, dim):
    half = rng.uniform(2, 6)
    t = rng.uniform(0.6, 1.5)
    c = rng.uniform(half + t + 1, SIZE - half - t - 1, dim)
    shell = _cup(c, half, t, 0, 1, dim, closed=True)
    clutter = _clutter(rng, dim, int(rng.integers(10, 41)), (1.0, 4.0), (1.0, 6.0))
    clutter = [o for o in clutter if np.max(np.abs(np.asarray(o["center"]) - c)) > half + t + 8]
    obs = shell + clutter
    g = _free_point(rng, dim, obs, (c - half + 0.4, c + half - 0.4))
    inside = (c - half - t - 0.5, c + half + t + 0.5)
    while True:
        s = _free_point(rng, dim, obs)
        if np.any(s < inside[0]) or np.any(s > inside[1]):
            break
    return obs, s, g, False


_GEN = {"random": _gen_random, "dense": _gen_dense, "narrow": _gen_narrow, "maze": _gen_maze,
        "trap": _gen_trap, "nopath": _gen_nopath}


def world_dict(kind: str, dim: int, seed: int) -> tuple[dict[str, Any], bool | None]:
    """The ``armplan-world/1`` object of one suite world and its known ``has_path``."""
    if kind not in _GEN:
        raise ValueError(f"kind: one of {', '.join(KINDS)}, got {kind!r}")
    if dim not in (2, 3):
        raise ValueError(f"dim: 2 or 3, got {dim!r}")
    # one independent stream per (kind, dim, seed)
    rng = np.random.default_rng([VERSION, KINDS.index(kind), dim, int(seed)])
    obs, s, g, has = _GEN[kind](rng, dim)
    name = f"suite{VERSION}-{kind}-{dim}d-{seed}"
    d = {"format": "armplan-world/1", "name": name, "units": "unit",
         "description": f"generalisation suite v{VERSION}: {kind}, {dim}-D, seed {seed} (armplan.bench.suite)",
         "bounds": {"lower": [0.0] * dim, "upper": [SIZE] * dim},
         "start": [round(float(x), 6) for x in s], "goal": [round(float(x), 6) for x in g],
         "obstacles": obs}
    return d, has


def make_case(kind: str, dim: int, seed: int) -> Case:
    """One suite world (see :func:`world_dict`)."""
    d, has = world_dict(kind, dim, seed)
    return Case(kind, dim, int(seed), world_from_dict(d, f"suite:{d['name']}"), has)


def cases(seeds: Iterable[int], dims: Iterable[int] = (2, 3), kinds: Iterable[str] = KINDS) -> list[Case]:
    """Every ``(kind, dim, seed)`` combination, in that nesting order."""
    return [make_case(k, d, s) for d in dims for k in kinds for s in seeds]


def reference(case: Case) -> float | None:
    """The exact optimum (2-D; ``inf`` when no path exists), ``inf`` for ``nopath`` worlds, else ``None``
    (3-D: use a best-known length from long runs)."""
    if case.has_path is False:
        return math.inf
    if case.dim == 2:
        from ..optimum import shortest_path_length

        return shortest_path_length(case.world)
    return None


__all__ = ["Case", "KINDS", "REPORT_SEEDS", "TUNE_SEEDS", "VERSION", "cases", "make_case", "reference",
           "world_dict"]
