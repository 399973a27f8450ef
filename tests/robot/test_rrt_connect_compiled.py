"""The compiled joint-space RRT-Connect + shortcutting (``rrt_connect_compiled``, planners/_rrtc_kernel.py).

References: the Python planner ``rrt_connect_joint`` (success on the same seeded problems), an independent dense
sampling of the exact clearance kernel (``armplan.bench.mbm.dense_check``: every joint line at <= 2 mrad steps,
no bounds, no bisection) on the Panda, the UR5 fixture, the 4-dof chain and the FANUC, python integers for the
generator (xoshiro256** written out in plain Python), and the budgets' statuses.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from armplan import planners
from armplan.bench import mbm
from armplan.planners import _rrtc_kernel as K
from armplan.planners.rrt_connect_compiled import seed_state
from armplan.problems import ArmProblem, JointProblem, make_problem
from armplan.result import Status
from armplan.robot.urdf import load_urdf

from .test_fastcheck import FOUR_DOF

MBM = Path("/work/shared/benchmarks/mbm-panda")
DATA = Path(__file__).resolve().parent / "data"
M64 = (1 << 64) - 1


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    p = tmp_path_factory.mktemp("robots") / "four_dof.urdf"
    p.write_text(FOUR_DOF)
    out = {"four": load_urdf(p), "ur5": dataclasses.replace(load_urdf(DATA / "ur5_dh.urdf"), self_collision=False)}
    if (MBM / "panda_spherized.urdf").exists():
        out["panda"] = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    return out


def _cases(robots, test_size):
    n = 12 if test_size == "large" else 3
    cases = []
    for k, (name, m) in enumerate(sorted(robots.items())):
        cases += mbm.random_cases(m, n, seed=10 + k, scenario=name, margin=0.01)
    return cases


def _xoshiro(s: list[int]) -> int:
    """xoshiro256** in python integers (Blackman & Vigna's reference code)."""
    def rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & M64

    r = (rotl((s[1] * 5) & M64, 7) * 9) & M64
    t = (s[1] << 17) & M64
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = rotl(s[3], 45)
    return r


def test_generator_matches_the_reference_code():
    st = seed_state(np.random.default_rng(7))
    ref = [int(x) for x in st]
    got = [int(K.next_u64(st)) for _ in range(50)]
    assert got == [_xoshiro(ref) for _ in range(50)]
    u = np.array([K.uniform(st) for _ in range(2000)])
    assert u.min() >= 0.0 and u.max() < 1.0 and abs(u.mean() - 0.5) < 0.03


def test_dense_valid_and_agrees_in_success_with_the_python_planner(robots, test_size):
    """Every returned path passes the independent dense check; where the Python reference solves a case, so
    does the compiled planner (and vice versa), on the same seeded worlds of three robots."""
    fast = planners.get("rrt_connect_compiled", max_iterations=3000)
    ref = planners.get("rrt_connect_joint", max_iterations=3000)
    n_valid = 0
    for c in _cases(robots, test_size):
        jp = c.build()
        if mbm.endpoint_status(jp) is not None:
            continue
        n_valid += 1
        r = fast.solve(jp, 1)
        r0 = ref.solve(jp, 1)
        assert r.success == r0.success, (c.scenario, c.index, r.message, r0.message)
        if r.success:
            ok, cmin, why = mbm.dense_check(jp, np.asarray(r.path))
            assert ok, (c.scenario, c.index, why)
            assert r.extras["shortcut"]["compiled"] and r.extras["shortcut"]["after"] <= \
                r.extras["shortcut"]["before"] + 1e-12
            np.testing.assert_allclose(r.length, jp.length(np.asarray(r.path)))
    assert n_valid >= 4


def test_fanuc_worlds_through_the_same_kernel():
    for w in ("arm-seed", "arm-workcell"):
        jp = make_problem(w, space="joint", shortcut=True)
        r = planners.get("rrt_connect_compiled").solve(jp, 0)
        assert r.success, r.message
        ok, _, why = mbm.dense_check(jp, np.asarray(r.path))
        assert ok, why
    # an ArmProblem comes back in the arm's form (flange path + joint path), as rrt_connect_joint's
    r = planners.get("rrt_connect_compiled").solve(ArmProblem("arm-seed"), 0)
    assert r.success and r.path.shape[1] == 3 and np.asarray(r.joint_path).shape[1] == 6


def test_same_seed_same_path_and_the_seed_matters(robots):
    m = robots["four"]
    c = next(c for c in mbm.random_cases(m, 8, seed=4, margin=0.01)
             if mbm.endpoint_status(c.build()) is None)
    jp = c.build()
    pl = planners.get("rrt_connect_compiled", shortcut_iterations=0)
    a, b = pl.solve(jp, 3), pl.solve(jp, 3)
    assert a.success and np.array_equal(a.path, b.path) and np.array_equal(a.raw_path, b.raw_path)
    raws = {pl.solve(jp, s).raw_path.tobytes() for s in range(6)}
    hard = len(a.raw_path) > 2  # the straight line is the same for every seed
    assert len(raws) > 1 or not hard


def _blocked(robots):
    """A problem whose straight line collides (so the search has to run)."""
    m = robots["four"]
    for c in mbm.random_cases(m, 30, seed=5, margin=0.01):
        jp = c.build()
        if mbm.endpoint_status(jp) is None and not jp.segments_free(jp.start[None], jp.goal[None])[0]:
            return jp
    pytest.skip("no blocked case")


def test_budgets_stop_inside_the_compiled_loop(robots):
    jp = _blocked(robots)
    r = planners.get("rrt_connect_compiled", max_checks=2).solve(jp, 0)
    assert not r.success and r.status == Status.BUDGET_EXHAUSTED and "max_checks" in r.message
    assert r.evaluations <= 3
    r = planners.get("rrt_connect_compiled", max_iterations=1, max_checks=10**6).solve(jp, 0)
    assert r.success or "max_iterations" in r.message
    r = planners.get("rrt_connect_compiled", max_nodes=3).solve(jp, 0)
    assert r.success or "max_nodes" in r.message
    # a deadline already past when the loop starts: stopped at the clock's first reading (every few checks)
    r = planners.get("rrt_connect_compiled").solve(jp, 0, time_limit_s=1e-9)
    assert r.success or ("time limit" in r.message and r.evaluations <= K.CLOCK_EVERY + 1)


def test_shortcut_kernel_keeps_ends_and_never_lengthens(robots):
    jp = _blocked(robots)
    lim, chk = jp.checker_arrays()
    st, raw, q, *_ = K.rrtc_plan(jp.start, jp.goal, lim, chk, seed_state(np.random.default_rng(0)), 0.3, 3000,
                                 10000, 10**6, -1.0, 0)
    assert st == K.FOUND
    assert jp.validate(raw) and jp.validate(q) and len(q) <= len(raw)
    for it in (0, 5, 60):
        work = np.zeros(2, np.int64)
        s, acc, checked, stop, w = K.shortcut(q.copy(), lim, chk, seed_state(np.random.default_rng(it)), it, work,
                                              10**6, -1.0)
        assert stop == -1 and checked == work[0] and acc <= checked
        # the proof log: every segment lies on a line that is proven free again here, independently of the log
        assert K.witnesses_hold(s, w) and len(w) == len(s) - 1
        assert all(jp.motion_free(a, b) for a, b in w)
        np.testing.assert_array_equal(s[0], jp.start)
        np.testing.assert_array_equal(s[-1], jp.goal)
        assert jp.length(s) <= jp.length(q) + 1e-12 and jp.validate(s)
        ok, _, why = mbm.dense_check(jp, s)
        assert ok, why


def test_another_objective_keeps_the_problems_own_shortcut_pass():
    jp = JointProblem(ArmProblem("arm-seed", shortcut=True), objective="time")
    r = planners.get("rrt_connect_compiled").solve(jp, 0)
    assert r.success and "compiled" not in r.extras["shortcut"]


def test_patience_stops_the_random_shortcuts_and_the_floor_keeps_proofs(robots):
    """``patience``: after the last accepted cut at most ``patience`` random candidates; the floor and the
    patience only drop candidates, so every path stays valid (dense check) and never grows."""
    jp = _blocked(robots)
    lim, chk = jp.checker_arrays()
    st, raw, q, *_ = K.rrtc_plan(jp.start, jp.goal, lim, chk, seed_state(np.random.default_rng(0)), 0.3, 3000,
                                 10000, 10**6, -1.0, 0)
    assert st == K.FOUND
    ncorner = 3 * max(len(q) - 2, 0)
    for patience in (1, 3, 10):
        work = np.zeros(2, np.int64)
        s, acc, checked, stop, w = K.shortcut(q.copy(), lim, chk, seed_state(np.random.default_rng(1)), 500, work,
                                              10**6, -1.0, 0.5, patience)
        assert K.witnesses_hold(s, w)
        assert stop == -1 and checked <= ncorner + (acc + 1) * patience
        if patience == 1:  # stops at the first candidate after the last accepted one that does not shorten
            assert checked < ncorner + 500
        assert jp.length(s) <= jp.length(q) + 1e-12 and jp.validate(s)
        ok, _, why = mbm.dense_check(jp, s)
        assert ok, why


def test_session4_pass_and_the_default_both_dense_valid():
    """``shortcut_floor=0, shortcut_patience=0`` is the session-4 pass; both settings give dense-valid paths on
    the FANUC worlds, and the figures of the phases are reported."""
    for w in ("arm-seed", "arm-workcell"):
        jp = make_problem(w, space="joint", shortcut=True)
        for kw in ({}, {"shortcut_floor": 0.0, "shortcut_patience": 0}):
            r = planners.get("rrt_connect_compiled", **kw).solve(jp, 0)
            assert r.success, r.message
            ok, _, why = mbm.dense_check(jp, np.asarray(r.path))
            assert ok, why
            smp = r.extras["samples"]
            assert smp["search_checks"] + smp["removal_checks"] + smp["shortcut_checks"] == r.extras["motion_checks"]
            assert smp["search_samples"] >= smp["search_checks"]


def test_witnesses_hold_checks_containment():
    """The proof log's check against hand-made lines: a piece of a line, the line itself, a point off it, a
    point beyond its end, a wrong count."""
    w = np.array([[[0.0, 0.0], [2.0, 4.0]]])
    assert K.witnesses_hold(np.array([[0.5, 1.0], [1.5, 3.0]]), w)
    assert K.witnesses_hold(np.array([[0.0, 0.0], [2.0, 4.0]]), w)
    assert not K.witnesses_hold(np.array([[0.5, 1.0], [1.5, 3.0 + 1e-9]]), w)
    assert not K.witnesses_hold(np.array([[0.5, 1.0], [2.5, 5.0]]), w)
    assert not K.witnesses_hold(np.array([[0.5, 1.0], [1.0, 2.0], [1.5, 3.0]]), w)


def test_proof_log_replaces_the_second_proof_and_reprove_restores_it(robots):
    """Default: the base class trusts the kernel's proof log (``extras["proof"] == "kernel"``) and checks only
    ends, limits and nodes; the path still passes the full rigorous check and the dense check. ``reprove``: the
    base class proves it again. Same seed, same path either way."""
    jp = _blocked(robots)
    a = planners.get("rrt_connect_compiled").solve(jp, 3)
    b = planners.get("rrt_connect_compiled", reprove=True).solve(jp, 3)
    assert a.success and b.success
    assert a.extras["proof"] == "kernel" and b.extras["proof"] == "base class"
    np.testing.assert_array_equal(a.path, b.path)
    assert jp.validate(np.asarray(a.path))
    ok, _, why = mbm.dense_check(jp, np.asarray(a.path))
    assert ok, why
    # the cheap check still refuses a colliding node or a path that misses the goal
    p = np.asarray(a.path)
    assert not jp.validate(p[:-1], motions=False)
    qs = jp.robot.random_configurations(400, 0)
    bad = next(q for q in qs if not jp.points_free(q[None])[0])
    assert not jp.validate(np.vstack([p[:1], bad, p[1:]]), motions=False)
