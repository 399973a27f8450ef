"""Inputs for the report tests: real plan JSON (the CLI's), an arm trajectory, a campaign store."""
from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest


def cli_json(argv: list[str]) -> dict:
    """The JSON printed by ``armplan <argv> --json`` (run in this process)."""
    from armplan.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        main([*argv, "--json"])
    return json.loads(buf.getvalue())


@pytest.fixture(scope="session")
def plan_2d() -> dict:
    d = cli_json(["plan", "2d-dense", "--planner", "rrt", "--seed", "3"])
    assert d["success"]
    return d


@pytest.fixture(scope="session")
def plan_3d() -> dict:
    d = cli_json(["plan", "3d-moderate", "--planner", "rrt", "--seed", "1"])
    assert d["success"]
    return d


def arm_plan_dict() -> dict:
    """An arm plan in the layout of ``armplan plan --json`` on ``arm-seed``, without planning: a
    quintic trajectory through three joint configurations, torques from RNEA (real pipeline code,
    made up waypoints, so the test does not spend a minute planning)."""
    from armplan.robot import fk, load_robot
    from armplan.robot.dynamics import rnea_fanuc
    from armplan.trajectory import quintic_trajectory
    from armplan.world import load_world

    w = load_world("arm-seed")
    m = load_robot(w.robot)
    q0 = np.asarray(m.mid, dtype=float)
    qw = np.array([q0, q0 + [0.6, -0.3, 0.3, 0.4, 0.3, 0.2], q0 + [-1.2, 0.1, 0.1, 0.9, -0.2, 0.5]])
    tr = quintic_trajectory(qw, model=m, slowdown=2.0)  # about 2.5 s, so #t=1.5 is inside
    t = np.linspace(0.0, tr.duration, int(np.ceil(tr.duration / 0.01)) + 1)
    q, qd, qdd = tr.sample(t)
    tau = rnea_fanuc(m.chain, q, qd, qdd, payload=165.0)
    flange = fk(m, qw, w.frame)[:, 6, :3, 3] / w.scale
    return {"world": "arm-seed", "planner": "test-waypoints", "seed": 0, "success": True, "status": "exact",
            "message": "made-up waypoints", "path": flange.tolist(), "length": float(
                np.linalg.norm(np.diff(flange, axis=0), axis=1).sum()), "joint_path": qw.tolist(),
            "clearance_mm": None, "robot": m.name,
            "trajectory": {"t": t.tolist(), "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist(),
                           "jerk": tr.jerk(t).tolist(), "tau": tau.tolist(), "mode": "spline",
                           "duration_s": float(t[-1]), "payload_kg": 165.0}}


@pytest.fixture(scope="session")
def plan_arm() -> dict:
    return arm_plan_dict()


@pytest.fixture(scope="session")
def campaign_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real campaign: 2 worlds x 2 planners x 3 seeds, run by armplan bench's code."""
    from armplan.cli import main

    p = tmp_path_factory.mktemp("campaign") / "runs.sqlite"
    with contextlib.redirect_stdout(io.StringIO()):
        rc = main(["bench", "2d-sparse", "3d-moderate", "--planners", "rrt,ccavoa", "--runs", "3", "--jobs", "1",
                   "--store", str(p), "--quiet", "--set", "ccavoa.iterations=20", "--set", "ccavoa.population=10"])
    assert rc == 0
    return p
