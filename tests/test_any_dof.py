"""Plan -> execute -> exports for robots that are not the bundled 6-axis FANUC (issue 10 "any robot").

The robots: a UR5 from its URDF (tests/robot/data/ur5_dh.urdf, 6 joints, URDF joint convention) and the
7-joint Franka Panda of the MotionBenchMaker set (converted with ``armplan convert moveit``). The references
are independent of the code under test: the dense sampled clearance check of :mod:`armplan.bench.mbm`
(exact clearance every 2 mrad along every joint line) for the planner's paths.
"""
from __future__ import annotations

import json
import tarfile
from pathlib import Path

import numpy as np
import pytest

from armplan import planners
from armplan.bench.mbm import dense_check
from armplan.convert.moveit import convert
from armplan.problems import JointProblem, make_problem
from armplan.world import world_from_dict

UR5 = Path(__file__).parent / "robot" / "data" / "ur5_dh.urdf"
MBM = Path("/work/shared/benchmarks/mbm-panda")
URDF, SRDF, TAR = MBM / "panda_spherized.urdf", MBM / "panda.srdf", MBM / "problems.tar.bz2"
needs_panda = pytest.mark.skipif(not TAR.exists(), reason="MotionBenchMaker files not present")


def panda_world(scenario: str = "box", k: int = 1) -> dict:
    """The armplan-world/2 dict of one MotionBenchMaker problem (7-dof Panda, joint-space ends)."""
    with tarfile.open(TAR) as t:
        base = f"problems/{scenario}_panda"
        scene, request = (t.extractfile(f"{base}/{n}{k:04d}.yaml").read().decode() for n in ("scene", "request"))
    return convert(scene, request, URDF, SRDF)


def ur5_world() -> dict:
    """A UR5 on a table with a pillar and a ball, joint-space ends (mm, deg), as tests/test_world_urdf_robot.py."""
    return {"format": "armplan-world/2", "name": "ur5-table", "units": {"length": "mm", "angle": "deg"},
            "robot": {"urdf": str(UR5)},
            "bounds": {"lower": [-1000, -1000, -100], "upper": [1000, 1000, 1200]},
            "start": {"joints": [0, -90, 90, -90, -90, 0]},
            "goal": {"joints": [120, -60, 60, -90, -90, 0]},
            "obstacles": [{"type": "box", "id": "table", "center": [0, 0, -60], "size": [1500, 1500, 40]},
                          {"type": "cylinder", "pose": {"position": [300, 300, 300]}, "radius": 60, "height": 600},
                          {"type": "sphere", "center": [-200, 400, 400], "radius": 100}],
            "allowed_collisions": [["base_link", "table"]]}


def _cycle_time_plan(world: dict, seed: int = 0, **kw):
    problem = make_problem(world_from_dict(world), preset="cycle-time", **kw)
    result = planners.get("cycle_time").solve(problem, rng=seed)
    return problem, result


@pytest.mark.parametrize("which", ["ur5", pytest.param("panda", marks=needs_panda)])
def test_cycle_time_plans_any_dof_collision_free(which):
    # the default arm planner on a 6-joint URDF robot and on the 7-joint Panda: a path, joining the given
    # joint-space ends, that the independent dense check accepts
    world = ur5_world() if which == "ur5" else panda_world()
    kw = {} if which == "ur5" else {"margin": 0.0}
    problem, result = _cycle_time_plan(world, **kw)
    assert result.success, result.message
    q = np.asarray(result.joint_path)
    dof = 6 if which == "ur5" else 7
    assert q.shape[1] == dof == problem.robot.dof
    jp = problem if isinstance(problem, JointProblem) else JointProblem(problem)  # joint-space ends: already one
    ok, cmin, why = dense_check(jp, q)
    assert ok, why
