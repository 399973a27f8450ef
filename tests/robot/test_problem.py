import numpy as np
import pytest

from armplan.planners import get
from armplan.result import Status
from armplan.robot.collision import dense_path_clearance
from armplan.problems import ArmProblem
from armplan.world import load_world, world_from_dict


def dense_check(pr, q):
    """Independent plain check (numpy, dense sampling of every joint motion): clearance >= margin - 1 mm."""
    best = dense_path_clearance(pr.robot, pr.world.obstacles, q, pr.frame)
    assert best >= pr.margin - 1e-3, f"dense check: clearance {best:.4f} m < margin {pr.margin}"


@pytest.fixture(scope="module")
def seed():
    return ArmProblem("arm-seed")


@pytest.fixture(scope="module")
def workcell():
    return ArmProblem("arm-workcell")


def test_endpoints_reachable_and_free(seed, workcell):
    for pr in (seed, workcell):
        assert pr.check_endpoints() is None
        assert pr.points_free(np.stack([pr.start, pr.goal])).all()
        q, code, _, clr = pr.configurations(np.stack([pr.start, pr.goal]))
        assert (code == 0).all() and (clr >= pr.margin).all() and pr.robot.within_limits(q).all()


def test_straight_line_of_arm_seed_collides(seed):
    assert not seed.segments_free(seed.start[None], seed.goal[None])[0]
    c = seed.path_costs(np.stack([seed.start, seed.goal])[None])
    assert c.colliding[0] and c.violation[0] > 0


def test_reference_path_of_workcell(workcell):
    ref = workcell.world.reference_path
    v = workcell.validate(ref)
    fin = workcell.finalize(ref)
    # reported in the docs: the published path (flange only) brings the arm into the margin / obstacles
    assert isinstance(fin["clearance_m"], float) and len(fin["joint_path"]) == len(ref)
    assert fin["margin_m"] == workcell.margin
    assert fin["clearance_beyond_margin_m"] == pytest.approx(fin["clearance_m"] - workcell.margin)
    e = workcell.evaluate_reference()
    assert set(e) >= {"length_m", "clearance_m", "valid", "reason"}
    assert e["length_m"] == pytest.approx(workcell.length(ref)) and e["valid"] == v.valid
    if e["valid"]:  # a valid reference keeps the margin along the whole motion
        assert e["clearance_m"] >= workcell.margin
    else:
        assert e["reason"]


def test_unreachable_goal_gives_invalid_goal():
    w = load_world("arm-seed")
    d = {"format": "armplan-world/1", "name": "far", "units": "m", "robot": "fanuc_r2000ic_165f",
         "bounds": {"lower": [-5, -5, -1], "upper": [5, 5, 5]}, "start": w.start.tolist(), "goal": [4.0, 0, 0.5],
         "obstacles": []}
    pr = ArmProblem(world_from_dict(d))
    status, msg = pr.check_endpoints()
    assert status == Status.INVALID_GOAL and "out of reach" in msg and "beyond the flange reach" in msg


def test_colliding_start_gives_invalid_start():
    d = {"format": "armplan-world/1", "name": "blocked", "units": "m", "robot": "fanuc_r2000ic_165f",
         "bounds": {"lower": [-3, -3, -1], "upper": [3, 3, 3]}, "start": [1.5, 0, 0.0], "goal": [1.5, 0.5, 0.0],
         "obstacles": [{"type": "box", "center": [1.5, 0, 1.0], "size": [4, 4, 1.6]}]}
    pr = ArmProblem(world_from_dict(d))
    status, msg = pr.check_endpoints()
    assert status == Status.INVALID_START and "collides" in msg


def test_boxed_in_goal_gives_failure_never_a_path():
    w = load_world("arm-seed")
    g = w.goal
    d = {"format": "armplan-world/1", "name": "boxed", "units": "m", "robot": "fanuc_r2000ic_165f",
         "bounds": {"lower": [-2.5, -2.5, 0], "upper": [2.5, 2.5, 3]}, "start": w.start.tolist(), "goal": g.tolist(),
         "obstacles": [{"type": "sphere", "center": (g + [0.15, 0, 0]).tolist(), "radius": 0.1},
                       {"type": "sphere", "center": (g - [0.15, 0, 0]).tolist(), "radius": 0.1},
                       {"type": "sphere", "center": (g + [0, 0.15, 0]).tolist(), "radius": 0.1},
                       {"type": "sphere", "center": (g - [0, 0.15, 0]).tolist(), "radius": 0.1},
                       {"type": "sphere", "center": (g + [0, 0, 0.15]).tolist(), "radius": 0.1},
                       {"type": "sphere", "center": (g - [0, 0, 0.15]).tolist(), "radius": 0.1}]}
    pr = ArmProblem(world_from_dict(d))
    for name, kw in (("ccavoa", {"population": 10, "iterations": 5, "waypoints": 3}), ("rrt_connect_joint", {})):
        r = get(name, **kw).solve(pr, rng=0)
        assert not r and r.status == Status.INVALID_GOAL and "collides" in r.message and r.path is None


@pytest.mark.parametrize("world", ["arm-seed", "arm-workcell"])
def test_ccavoa_plans_whole_arm(world):
    pr = ArmProblem(world)
    r = get("ccavoa", population=30, iterations=150, waypoints=pr.default_waypoints).solve(pr, rng=0)
    assert r, r.message
    q = np.array(r.joint_path)
    assert np.allclose(pr.flange_positions(q), r.path, atol=1e-9)
    assert r.extras["clearance_m"] >= pr.margin
    dense_check(pr, q)


def test_path_costs_zero_violation_implies_valid(seed):
    rng = np.random.default_rng(3)
    base = seed.start + (seed.goal - seed.start) * np.linspace(0, 1, 6)[None, :, None]
    mids = np.array([[-0.2, 1.3, 1.6], [0.3, 0.9, 2.4]])
    paths = np.concatenate([base + rng.normal(scale=0.3, size=(40, 6, 3)),
                            np.stack([seed.start, mids[0], mids[1], seed.goal])[None].repeat(20, 0)[:, [0, 1, 1, 2, 2, 3]]
                            + np.r_[0, 1, 1, 1, 1, 0][None, :, None] * rng.normal(scale=0.05, size=(20, 6, 3))])
    paths[:, 0], paths[:, -1] = seed.start, seed.goal
    c = seed.path_costs(paths)
    for p, col in zip(paths, c.colliding):
        if not col:
            assert seed.validate(p), "path_costs said valid, the exact check disagrees"


def test_path_costs_batch_and_consistency(seed):
    rng = np.random.default_rng(0)
    base = seed.start + (seed.goal - seed.start) * np.linspace(0, 1, 8)[None, :, None]
    paths = base + rng.normal(scale=0.2, size=(20, 8, 3))
    paths[:, 0], paths[:, -1] = seed.start, seed.goal
    c = seed.path_costs(paths)
    assert c.length.shape == c.violation.shape == c.colliding.shape == (20,)
    assert np.all((c.violation > 0) == c.colliding)
    # a path judged valid by the rigorous check must not be judged colliding at the waypoints
    for p in paths:
        if seed.validate(p):
            assert seed.points_free(p).all()


def test_ik_is_a_function_of_position(seed):
    rng = np.random.default_rng(1)
    p = rng.uniform(seed.lower, seed.upper, size=(200, 3))
    q1 = seed.configurations(p)[0]
    q2 = seed.configurations(p[::-1].copy())[0][::-1]
    assert np.array_equal(q1, q2)


def test_finalize_joint_path(workcell):
    # a simple valid detour through the waypoints' neighbourhood: start, high point, goal
    mid = np.array([1.9, 0.0, 0.6])
    path = np.stack([workcell.start, mid, workcell.goal])
    if workcell.validate(path):
        f = workcell.finalize(path)
        q = np.array(f["joint_path"])
        assert q.shape == (3, 6) and f["clearance_m"] >= workcell.margin - 1e-4
        assert f["robot"] == "fanuc_r2000ic_165f"



@pytest.mark.parametrize("world", ["arm-seed", "arm-workcell"])
def test_path_costs_valid_in_late_populations_is_valid(world):
    """Late CC-AVOA populations hold many paths proven free by the tight per-interval bound: every
    one scored valid must pass the exact check and an independent dense check."""
    pr = ArmProblem(world)
    seen = []
    orig = pr.path_costs

    def record(paths):
        seen.append(np.array(paths))
        return orig(paths)

    pr.path_costs = record
    assert get("ccavoa", population=30, iterations=150, waypoints=pr.default_waypoints).solve(pr, rng=1)
    paths = np.concatenate(seen[-20::4])
    c = orig(paths)
    ok = np.flatnonzero(~c.colliding)
    assert len(ok) >= 5
    for i in ok[:: max(1, len(ok) // 15)]:
        assert pr.validate(paths[i]), "path_costs said valid, the exact check disagrees"
        dense_check(pr, pr.configurations(paths[i])[0])
