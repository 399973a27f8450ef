"""Compiled joint-space RRT-Connect with shortcutting: one serial numba call per problem.

The algorithm is that of :mod:`armplan.planners.rrt_connect_joint` (its Python reference) followed by the
post-processing of :mod:`armplan.problems.shortcut` with the ``length`` objective, fused into one compiled
loop so that no Python runs between two motion checks:

1. the straight line start -> goal; else RRT-Connect (Kuffner & LaValle 2000): two trees, each iteration
   extends one tree by at most ``step`` rad (Euclidean) towards a uniform sample of the joint limits (box and
   coupled limits, rejection sampling) and greedily connects the other tree to the new node, then the trees
   swap roles;
2. node removal, linear: node ``k + 1`` is dropped while node ``k`` sees node ``k + 2`` (one check per node,
   instead of the ``n (n - 1) / 2`` checks of the optimal visibility pruning in ``planners/base.prune``);
3. corner cuts and random shortcuts exactly as :func:`~armplan.problems.shortcut.shortcut_joint_path` draws
   them (its draw order differs: our own generator), a candidate accepted only when it is shorter and its new
   joint line is proven free.

Every motion is the joint line between two configurations, checked by
:func:`~armplan.robot.fastcheck.fast_motion_kernel` in verdict mode (the same conservative continuous check as
``JointProblem.segments_free``: both ends within the limits, the flange of both ends inside the world's
bounds, the whole arm and the self pairs keeping the margin along the line). Configurations are in the
robot's public convention (``RobotModel.to_urdf`` is the linear ``joint_map``, applied here before each
check), so a line here is a line of the chain and the check's proof applies. Any robot that
:class:`~armplan.robot.collision.ArmCollision` models (URDF spheres or capsules, the FANUC's capsules) goes
through the same kernel; nothing here knows the robot.

Randomness: xoshiro256** on a 4-word state passed in (the planner seeds it from the solve's generator), so a
seed gives the same path on every machine. Budgets inside the loop: ``max_iterations``, ``max_nodes`` (the
trees grow by doubling, never beyond), ``max_checks`` (motion checks: the work budget) and a wall-clock
deadline (``time.perf_counter`` seconds; read through numba's object mode every ``CLOCK_EVERY`` checks, about
a microsecond each). A budget that runs out during shortcutting keeps the valid path found so far.
"""
from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from ..robot.fastcheck import fast_motion_kernel, fast_workspace

#: status codes of :func:`rrtc_plan`
FOUND, MAX_ITERATIONS, MAX_NODES, TIME_LIMIT, WORK_LIMIT = 0, 1, 2, 3, 4
STATUS_TEXT = ("found", "max_iterations reached", "max_nodes reached", "time limit reached",
               "max_checks reached")
CLOCK_EVERY = 4  #: motion checks between two reads of the wall clock (a read costs about 1 us)
CORNER_FRACTIONS = (0.5, 0.8, 0.95)  #: as :data:`armplan.problems.shortcut.CORNER_FRACTIONS`
INITIAL_CAPACITY = 256  #: tree rows allocated up front per tree (doubling beyond)
FLOOR_CAP = 0.01  #: m, largest end clearance the shortcut floor scales (motion_free's ``floor``)


@nb.njit(cache=True)
def _now() -> float:
    with nb.objmode(t="float64"):
        t = time.perf_counter()
    return t


@nb.njit(cache=True)
def _rotl(x: np.uint64, k: int) -> np.uint64:
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@nb.njit(cache=True)
def next_u64(s: np.ndarray) -> np.uint64:
    """xoshiro256** (Blackman & Vigna): the next 64-bit word of state ``s`` (4 uint64, not all zero)."""
    r = _rotl(s[1] * np.uint64(5), 7) * np.uint64(9)
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], 45)
    return r


@nb.njit(cache=True)
def uniform(s: np.ndarray) -> float:
    """A double uniform in [0, 1) (the top 53 bits)."""
    return float(next_u64(s) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@nb.njit(cache=True)
def _below(s: np.ndarray, n: int) -> int:
    """An integer uniform in ``0 .. n - 1`` (``n`` small: the bias of the multiply is below 2^-40)."""
    k = int(uniform(s) * n)
    return k if k < n else n - 1


@nb.njit(cache=True)
def within(q: np.ndarray, lo: np.ndarray, hi: np.ndarray, cpl: np.ndarray, clo: np.ndarray, chi: np.ndarray
           ) -> bool:
    """``RobotModel.within_limits`` of one configuration (tolerance 1e-12)."""
    n = q.shape[0]
    for j in range(n):
        if q[j] < lo[j] - 1e-12 or q[j] > hi[j] + 1e-12:
            return False
    for c in range(cpl.shape[0]):
        v = 0.0
        for j in range(n):
            v += cpl[c, j] * q[j]
        if v < clo[c] - 1e-12 or v > chi[c] + 1e-12:
            return False
    return True


@nb.njit(cache=True)
def _to_chain(q: np.ndarray, jmap: np.ndarray, ident: bool, out: np.ndarray) -> None:
    n = q.shape[0]
    for r in range(n):
        if ident:
            out[r] = q[r]
        else:
            v = 0.0
            for j in range(n):
                v += jmap[r, j] * q[j]
            out[r] = v


@nb.njit(cache=True)
def motion_free(qa: np.ndarray, qb: np.ndarray, lim, chk, work: np.ndarray, floor: float = 0.0,
                coarse: bool = False, prune: bool = False, ws: tuple | None = None) -> bool:
    """``JointProblem.segments_free`` of one joint line (module docstring); ``lim = (lower, upper, coupled,
    coupled_lower, coupled_upper, joint_map, map_identity)``, ``chk`` = the verdict kernel's arrays
    ``(chain, caps, groups, obstacles, reach, margin, near, flange_lo, flange_hi)``. ``floor`` > 0: a line that comes closer to an obstacle than ``floor`` times its ends' clearance
    (capped at :data:`FLOOR_CAP`) is refused early (``fast_motion_kernel``'s ``floor_ratio``; only for lines
    that replace a part of a valid path). ``coarse``: the kernel's ``coarse_axes`` (cheaper samples, a looser
    but still rigorous speed bound). ``prune``: the kernel's ``prune`` (an entry proven on an interval is not
    measured inside it again). ``ws``: the kernel's work arrays (:func:`~armplan.robot.fastcheck.fast_workspace`,
    allocated once per plan). ``work[1]`` counts the configuration samples."""
    lo, hi, cpl, clo, chi, jmap, ident = lim
    if not (within(qa, lo, hi, cpl, clo, chi) and within(qb, lo, hi, cpl, clo, chi)):
        return False
    chain, caps, grp, obs, reach, margin, near, fl_lo, fl_hi = chk
    ua = np.empty(qa.shape[0])
    ub = np.empty(qa.shape[0])
    _to_chain(qa, jmap, ident, ua)
    _to_chain(qb, jmap, ident, ub)
    # ``qa`` is always a free configuration here (a tree node, a node or point of a valid path): the new end
    # first, so that a colliding one costs a single sample
    r = fast_motion_kernel(ua, ub, chain, caps, grp, obs, reach, margin, near, False, 1e-4, fl_lo, fl_hi, True,
                           floor, FLOOR_CAP, coarse, prune, ws)
    work[1] += r[4]
    return r[0]


@nb.njit(cache=True)
def _append(nodes: np.ndarray, parent: np.ndarray, n: int, limit: int, x: np.ndarray, up: int
            ) -> tuple[np.ndarray, np.ndarray]:
    """Node ``n`` = ``x`` with parent ``up``; the arrays double (never beyond ``limit`` rows) when full."""
    if n == nodes.shape[0]:
        cap = min(limit, 2 * nodes.shape[0])
        g = np.empty((cap, nodes.shape[1]))
        p = np.full(cap, -1, np.int64)
        g[:n] = nodes[:n]
        p[:n] = parent[:n]
        nodes, parent = g, p
    nodes[n] = x
    parent[n] = up
    return nodes, parent


@nb.njit(cache=True)
def _nearest(nodes: np.ndarray, n: int, x: np.ndarray) -> int:
    best, bi = 1e300, 0
    dim = x.shape[0]
    for i in range(n):
        d = 0.0
        for j in range(dim):
            t = nodes[i, j] - x[j]
            d += t * t
        if d < best:
            best, bi = d, i
    return bi


@nb.njit(cache=True)
def _steer(a: np.ndarray, b: np.ndarray, step: float, out: np.ndarray) -> bool:
    """``out`` = ``b``, or the point ``step`` from ``a`` towards it; True when ``out`` is ``b`` itself."""
    d = 0.0
    for j in range(a.shape[0]):
        d += (b[j] - a[j]) ** 2
    d = math.sqrt(d)
    if d <= step:
        out[:] = b
        return True
    f = step / d
    for j in range(a.shape[0]):
        out[j] = a[j] + (b[j] - a[j]) * f
    return False


@nb.njit(cache=True)
def _branch(nodes: np.ndarray, parent: np.ndarray, leaf: int) -> np.ndarray:
    """The nodes root .. leaf."""
    k, i = 1, leaf
    while parent[i] >= 0:
        i = parent[i]
        k += 1
    out = np.empty((k, nodes.shape[1]))
    i = leaf
    for r in range(k - 1, -1, -1):
        out[r] = nodes[i]
        i = parent[i]
    return out


@nb.njit(cache=True)
def _dist(a: np.ndarray, b: np.ndarray) -> float:
    d = 0.0
    for j in range(a.shape[0]):
        d += (a[j] - b[j]) ** 2
    return math.sqrt(d)


@nb.njit(cache=True)
def _spend(work: np.ndarray, max_checks: int, deadline: float) -> int:
    """Count one motion check in ``work[0]``; the status that stops the search (or -1 to go on)."""
    work[0] += 1
    if work[0] > max_checks:
        return WORK_LIMIT
    if deadline > 0.0 and work[0] % CLOCK_EVERY == 0 and _now() >= deadline:
        return TIME_LIMIT
    return -1


@nb.njit(cache=True)
def _drop_nodes(q: np.ndarray, lim, chk, work: np.ndarray, max_checks: int, deadline: float, floor: float = 0.0,
                coarse: bool = False, prune: bool = False, ws: tuple | None = None) -> tuple[np.ndarray, int]:
    """Linear node removal (module docstring, step 2); the status that stopped it or -1.

    ``k`` is the last kept node; interior node ``j`` goes when ``q[k]`` sees ``q[j + 1]``. Consecutive kept
    nodes always see each other: by that check, or by the raw path's own segment."""
    keep = np.ones(q.shape[0], np.bool_)
    k = 0
    stop = -1
    for j in range(1, q.shape[0] - 1):
        stop = _spend(work, max_checks, deadline)
        if stop >= 0:
            break
        if motion_free(q[k], q[j + 1], lim, chk, work, floor, coarse, prune, ws):
            keep[j] = False
        else:
            k = j
    m = 0
    for i in range(q.shape[0]):
        if keep[i]:
            m += 1
    out = np.empty((m, q.shape[1]))
    m = 0
    for i in range(q.shape[0]):
        if keep[i]:
            out[m] = q[i]
            m += 1
    return out, stop


@nb.njit(cache=True)
def edge_witnesses(q: np.ndarray) -> np.ndarray:
    """``(n - 1, 2, dim)``: each segment of ``q`` as its own witness (a path whose every segment was proven)."""
    w = np.empty((q.shape[0] - 1, 2, q.shape[1]))
    for e in range(q.shape[0] - 1):
        w[e, 0] = q[e]
        w[e, 1] = q[e + 1]
    return w


@nb.njit(cache=True)
def shortcut(q: np.ndarray, lim, chk, rs: np.ndarray, iterations: int, work: np.ndarray, max_checks: int,
             deadline: float, floor: float = 0.0, patience: int = 0, coarse: bool = False,
             wit: np.ndarray | None = None, prune: bool = False, ws: tuple | None = None) -> tuple[np.ndarray, int, int, int, np.ndarray]:
    """Corner cuts then ``iterations`` random shortcuts of a valid joint path ``q`` (module docstring, step 3;
    the length objective). Returns ``(path, accepted, checked, stop status or -1, witnesses)``.

    The proof log: ``wit (n - 1, 2, dim)`` (default: every segment its own) gives, per segment of ``q``, a joint
    line that :func:`motion_free` proved and that contains the segment; it is carried along, so that each
    segment of the returned path has one too: an accepted line is its own witness, and the two pieces it
    leaves of the segments it cuts into (``q[i] .. a``, ``b .. q[j + 1]``) keep theirs (a piece of a free line
    is free). The caller checks the containment (:func:`witnesses_hold`). ``floor``: see
    :func:`motion_free`. ``patience`` > 0: the random shortcuts stop after that many candidates in a row that
    did not shorten the path (a path where most random cuts fail is near a local optimum: each further
    accepted cut would be paid with many proofs of nearly the same length)."""
    nf = len(CORNER_FRACTIONS)
    fr = np.empty(nf)
    for k in range(nf):
        fr[k] = CORNER_FRACTIONS[k]
    n0 = q.shape[0]
    ncorner = max(n0 - 2, 0) * nf
    accepted = checked = 0
    stop = -1
    idle = 0
    a = np.empty(q.shape[1])
    b = np.empty(q.shape[1])
    w = edge_witnesses(q) if wit is None else wit
    for it in range(ncorner + iterations):
        n = q.shape[0]
        if n < 3:
            break
        if it < ncorner:
            # node k (from the last interior node down) replaced by a point of the segment before it
            k = n0 - 2 - it // nf
            i, ta, j, tb = k - 1, fr[it % nf], k, 1.0
            if j >= n - 1:
                continue
        else:
            if patience > 0 and idle >= patience:
                break
            idle += 1
            i = _below(rs, n - 1)
            j = _below(rs, n - 2)
            if j >= i:
                j += 1
            if j < i:
                i, j = j, i
            ta = uniform(rs)
            tb = uniform(rs)
        for d in range(q.shape[1]):
            a[d] = q[i, d] + ta * (q[i + 1, d] - q[i, d])
            b[d] = q[j, d] + tb * (q[j + 1, d] - q[j, d])
        # the length of the piece a .. b along the path against the straight line
        if j == i:
            old = _dist(a, b)
        else:
            old = _dist(a, q[i + 1]) + _dist(q[j], b)
            for m in range(i + 1, j):
                old += _dist(q[m], q[m + 1])
        if not _dist(a, b) < old - 1e-12:
            continue
        stop = _spend(work, max_checks, deadline)
        if stop >= 0:
            break
        checked += 1
        if motion_free(a, b, lim, chk, work, floor, coarse, prune, ws):
            ins_a = ta > 0.0
            ins_b = tb < 1.0
            m = (i + 1) + (1 if ins_a else 0) + (1 if ins_b else 0) + (n - j - 1)
            out = np.empty((m, q.shape[1]))
            ow = np.empty((m - 1, 2, q.shape[1]))
            r = 0
            for t in range(i + 1):
                out[r] = q[t]
                if t < i:
                    ow[r] = w[t]
                r += 1
            if ins_a:  # q[i] .. a lies on segment i
                ow[r - 1] = w[i]
                out[r] = a
                r += 1
            # the accepted line (ends a .. b; a node q[i] or q[j + 1] stands for a or b when t is 0 or 1)
            ow[r - 1, 0] = a
            ow[r - 1, 1] = b
            if ins_b:  # b .. q[j + 1] lies on segment j
                out[r] = b
                ow[r] = w[j]
                r += 1
            for t in range(j + 1, n):
                out[r] = q[t]
                if t < n - 1:
                    ow[r] = w[t]
                r += 1
            q = out
            w = ow
            accepted += 1
            idle = 0
    return q, accepted, checked, stop, w


@nb.njit(cache=True)
def witnesses_hold(q: np.ndarray, wit: np.ndarray, tol: float = 1e-12) -> bool:
    """Does every segment of ``q`` lie on its witness line (both ends within ``tol`` rad of the line's
    points, at parameters in ``[0, 1]`` within ``tol``)? The rounding of a cut point is about 1e-16 rad per
    cut; ``tol`` leaves room for thousands of nested cuts and is far below any geometric tolerance."""
    if wit.shape[0] != q.shape[0] - 1:
        return False
    dim = q.shape[1]
    for e in range(q.shape[0] - 1):
        uu = 0.0
        for d in range(dim):
            uu += (wit[e, 1, d] - wit[e, 0, d]) ** 2
        for k in range(2):
            p = q[e + k]
            t = 0.0
            if uu > 0.0:
                for d in range(dim):
                    t += (p[d] - wit[e, 0, d]) * (wit[e, 1, d] - wit[e, 0, d])
                t /= uu
            if t < -tol or t > 1.0 + tol:
                return False
            t = min(max(t, 0.0), 1.0)
            for d in range(dim):
                if abs(p[d] - (wit[e, 0, d] + t * (wit[e, 1, d] - wit[e, 0, d]))) > tol:
                    return False
    return True


@nb.njit(cache=True)
def rrtc_plan(start: np.ndarray, goal: np.ndarray, lim, chk, rs: np.ndarray, step: float, max_iterations: int,
              max_nodes: int, max_checks: int, deadline: float, shortcut_iterations: int, floor: float = 0.0,
              patience: int = 0, coarse: bool = False, prune: bool = False
              ) -> tuple[int, np.ndarray, np.ndarray, int, int, int, int, int, np.ndarray, np.ndarray]:
    """Plan ``start -> goal`` (module docstring) in one call.

    Parameters
    ----------
    start, goal : (n,) configurations (public convention, rad / m), both valid states
    lim, chk : the limit and checker tuples of :func:`motion_free`
    rs : (4,) uint64 generator state (advanced in place)
    step : largest tree edge (rad, Euclidean)
    max_iterations, max_nodes, max_checks : budgets (extensions, nodes of both trees, motion checks)
    deadline : ``time.perf_counter()`` value at which to stop (<= 0: none)
    shortcut_iterations : random shortcut candidates after the corner cuts (0: no shortcutting)
    floor : > 0: node removal and shortcuts refuse lines that come closer to an obstacle than ``floor`` times
        their ends' clearance (capped at :data:`FLOOR_CAP`; :func:`motion_free`)
    patience : > 0: the random shortcuts stop after that many candidates in a row without a shorter path
    coarse : every motion check with the kernel's ``coarse_axes`` (:func:`motion_free`)
    prune : every motion check with the kernel's ``prune`` (:func:`motion_free`)

    Returns
    -------
    (status, raw path (k, n), final path (m, n), iterations, checks, tree nodes, shortcuts accepted, shortcut
    checks, stats): ``status`` is :data:`FOUND` (both paths valid) or why the search stopped (paths empty);
    ``stats`` (int64) = motion checks and configuration samples of the search, the node removal and the
    shortcut pass (6 values); ``witnesses (m - 1, 2, dim)``: the proof log, per segment of the final path a
    joint line that :func:`motion_free` proved and that contains it (:func:`shortcut`).
    """
    dim = start.shape[0]
    work = np.zeros(2, np.int64)  # motion checks, configuration samples
    stats = np.zeros(6, np.int64)
    empty = np.empty((0, dim))
    cap = max(2, min(max_nodes, INITIAL_CAPACITY))
    na, pa = np.empty((cap, dim)), np.full(cap, -1, np.int64)
    nb_, pb = np.empty((cap, dim)), np.full(cap, -1, np.int64)
    na[0] = start
    nb_[0] = goal
    sa, sb = 1, 1  # sizes; tree 0 = start tree
    raw = empty
    status = MAX_ITERATIONS
    it = 0
    stop = _spend(work, max_checks, deadline)
    if stop >= 0:
        return stop, empty, empty, 0, work[0], 2, 0, 0, stats, np.empty((0, 2, dim))
    chain, caps, grp = chk[0], chk[1], chk[2]
    ng = grp.body.shape[0]
    ws = fast_workspace(chain.origins.shape[0], caps.link.shape[0], ng, ng + grp.pair_a.shape[0])
    if motion_free(start, goal, lim, chk, work, 0.0, coarse, prune, ws):
        raw = np.empty((2, dim))
        raw[0] = start
        raw[1] = goal
        status = FOUND
    else:
        x = np.empty(dim)
        new = np.empty(dim)
        nxt = np.empty(dim)
        a = 0  # the tree that extends
        lo, hi, cpl, clo, chi = lim[0], lim[1], lim[2], lim[3], lim[4]
        for it in range(1, max_iterations + 1):
            while True:  # uniform inside every limit (rejection on the coupled ones)
                for j in range(dim):
                    x[j] = lo[j] + uniform(rs) * (hi[j] - lo[j])
                if within(x, lo, hi, cpl, clo, chi):
                    break
            if a == 0:
                ta, tpa, n_a, tb_, tpb, n_b = na, pa, sa, nb_, pb, sb
            else:
                ta, tpa, n_a, tb_, tpb, n_b = nb_, pb, sb, na, pa, sa
            i = _nearest(ta, n_a, x)
            _steer(ta[i], x, step, new)
            stop = _spend(work, max_checks, deadline)
            if stop >= 0:
                status = stop
                break
            joined = -1
            if motion_free(ta[i], new, lim, chk, work, 0.0, coarse, prune, ws):
                ta, tpa = _append(ta, tpa, n_a, max_nodes, new, i)
                ia = n_a
                n_a += 1
                # connect: the other tree extends towards the new node until blocked or joined
                j = _nearest(tb_, n_b, new)
                while n_b < max_nodes:
                    reached = _steer(tb_[j], new, step, nxt)
                    stop = _spend(work, max_checks, deadline)
                    if stop >= 0:
                        break
                    if not motion_free(tb_[j], nxt, lim, chk, work, 0.0, coarse, prune, ws):
                        break
                    tb_, tpb = _append(tb_, tpb, n_b, max_nodes, nxt, j)
                    j = n_b
                    n_b += 1
                    if reached:
                        joined = j
                        break
            # write the (possibly grown) trees back
            if a == 0:
                na, pa, sa, nb_, pb, sb = ta, tpa, n_a, tb_, tpb, n_b
            else:
                nb_, pb, sb, na, pa, sa = ta, tpa, n_a, tb_, tpb, n_b
            if joined >= 0:
                p1 = _branch(ta, tpa, ia)   # root_a .. new
                p2 = _branch(tb_, tpb, joined)  # root_b .. new (again)
                raw = np.empty((p1.shape[0] + p2.shape[0] - 1, dim))
                if a == 0:  # start tree extended: start .. new, then goal's branch reversed without new
                    raw[:p1.shape[0]] = p1
                    for r in range(p2.shape[0] - 1):
                        raw[p1.shape[0] + r] = p2[p2.shape[0] - 2 - r]
                else:
                    raw[:p2.shape[0]] = p2
                    for r in range(p1.shape[0] - 1):
                        raw[p2.shape[0] + r] = p1[p1.shape[0] - 2 - r]
                status = FOUND
                break
            if stop >= 0:
                status = stop
                break
            if sa + sb >= max_nodes - 1:
                status = MAX_NODES
                break
            a = 1 - a
    if status != FOUND:
        stats[0], stats[1] = work[0], work[1]
        return status, empty, empty, it, work[0], sa + sb, 0, 0, stats, np.empty((0, 2, dim))
    # consecutive duplicates (a connect step that landed on a node) would make zero-length segments
    m = 1
    for r in range(1, raw.shape[0]):
        if _dist(raw[r], raw[m - 1]) > 0.0:
            raw[m] = raw[r]
            m += 1
    raw = raw[:m].copy()
    stats[0], stats[1] = work[0], work[1]
    q, stop = _drop_nodes(raw, lim, chk, work, max_checks, deadline, floor, coarse, prune, ws)
    stats[2], stats[3] = work[0] - stats[0], work[1] - stats[1]
    acc = chk_n = 0
    wit = edge_witnesses(q)  # every kept segment is a raw tree edge or a line node removal proved
    if stop < 0 and shortcut_iterations > 0:
        q, acc, chk_n, stop, wit = shortcut(q, lim, chk, rs, shortcut_iterations, work, max_checks, deadline,
                                            floor, patience, coarse, wit, prune, ws)
    stats[4], stats[5] = work[0] - stats[0] - stats[2], work[1] - stats[1] - stats[3]
    return FOUND, raw, q, it, work[0], sa + sb, acc, chk_n, stats, wit
