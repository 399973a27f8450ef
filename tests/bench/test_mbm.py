"""The joint-space benchmark (armplan.bench.mbm): dense check, invalid cases, summaries; a few
MotionBenchMaker problems per scenario (``ARMPLAN_TEST_SIZE=large``: 10 each; all 700: benchmarks/mbm.py --all)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from armplan.bench import mbm
from armplan.robot.urdf import load_urdf

ROOT = Path(__file__).resolve().parents[2]
MBM = Path("/work/shared/benchmarks/mbm-panda")
needs_panda = pytest.mark.skipif(not (MBM / "panda_spherized.urdf").exists(), reason="Panda files not present")


@pytest.fixture(scope="module")
def panda():
    return load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")


@needs_panda
def test_dense_check_accepts_free_and_rejects_colliding_paths(panda):
    cases = mbm.random_cases(panda, 6, seed=3)
    n_free = n_hit = 0
    for c in cases:
        jp = c.build()
        if mbm.endpoint_status(jp) is not None:
            continue
        q = np.stack([jp.start, jp.goal])
        ok, cmin, why = mbm.dense_check(jp, q)
        # the straight line: the rigorous verdict and the dense check agree on free lines
        if jp.segments_free(q[:1], q[1:])[0]:
            assert ok and cmin >= 0.0
            n_free += 1
        elif not ok:
            assert "segment 0" in why and cmin < 0.0
            n_hit += 1
        assert not mbm.dense_check(jp, q[::-1])[0]  # reversed: does not join start and goal
    assert n_free + n_hit >= 2


@needs_panda
def test_run_and_summarize_own_cases(panda):
    cases = mbm.random_cases(panda, 4, seed=0, scenario="panda-random")
    rows = mbm.run(cases, ["rrt_connect_joint", "ompl:RRTConnect"], 0,
                   {"ompl:RRTConnect": {"simplify": False, "time_limit_s": 10.0}})
    valid = [r for r in rows if r["valid"]]
    invalid = [r for r in rows if not r["valid"]]
    assert len(valid) + 2 * len(invalid) == 2 * len(cases) and valid
    assert all(r["invalid_reason"] for r in invalid)
    for r in valid:
        assert r["success"] and r["dense_ok"], r
    summ = {(s["planner"], s["scenario"]): s for s in mbm.summarize(rows)}
    s = summ[("rrt_connect_joint", "all")]
    assert s["valid"] == len(valid) // 2 and s["invalid"] == len(invalid) and s["dense_rejected"] == 0
    assert s["solved_pct"] == 100.0 and s["time_ms_median"] > 0
    assert "| rrt_connect_joint | all |" in mbm.format_table(mbm.summarize(rows))


def test_fanuc_worlds_through_the_same_code():
    rows = mbm.run(mbm.world_cases(["arm-seed"]), ["rrt_connect_joint"], 0)
    assert len(rows) == 1 and rows[0]["valid"] and rows[0]["success"] and rows[0]["dense_ok"]


def _bench_module():
    spec = importlib.util.spec_from_file_location("mbm_bench", ROOT / "benchmarks" / "mbm.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["mbm_bench"] = mod
    spec.loader.exec_module(mod)
    return mod


@needs_panda
def test_motionbenchmaker_problems(test_size):
    """The first problems of every scenario: every valid one solved by the compiled planner (and, small size, by
    its Python reference rrt_connect_joint), no dense rejection."""
    pytest.importorskip("armplan.convert.moveit")
    b = _bench_module()
    per = 10 if test_size == "large" else 1
    names = ["rrt_connect_compiled"] + (["rrt_connect_joint"] if per == 1 else [])
    rows = mbm.run(b.mbm_cases(b.SCENARIOS, per), names, 0, b.PLANNER_PARAMS)
    valid = [r for r in rows if r["valid"]]
    assert len(valid) >= len(b.SCENARIOS) * per // 2
    for r in valid:
        assert r["success"] and r["dense_ok"], r


@needs_panda
def test_another_robots_set_by_its_folder_layout(tmp_path):
    """``--robot-dir``: any robot's MotionBenchMaker folder (ROBOT.srdf, ROBOT_spherized.urdf, problems/ with
    <scenario>_ROBOT folders; KavrakiLab/vamp's layout) is read without a Panda name in the code. Also: a goal a
    few microradians beyond a limit written to 5 decimals is put onto it (and recorded), one far beyond it makes
    the case invalid with the loader's message instead of ending the run."""
    import shutil

    import yaml

    b = _bench_module()
    src = b.robot_set(MBM).folder("box")
    root = tmp_path / "arm7"
    (root / "problems" / "box_arm7").mkdir(parents=True)
    shutil.copy(MBM / "panda_spherized.urdf", root / "arm7_spherized.urdf")
    shutil.copy(MBM / "panda.srdf", root / "arm7.srdf")
    req = yaml.safe_load((src / "request0001.yaml").read_text())
    panda = load_urdf(MBM / "panda_spherized.urdf", MBM / "panda.srdf")
    gc = req["goal_constraints"][0]["joint_constraints"]
    k = next(i for i, c in enumerate(gc) if c["joint_name"] == panda.joint_names[0])
    for i, beyond in ((1, 5e-6), (2, 1e-2)):
        shutil.copy(src / "scene0001.yaml", root / "problems" / "box_arm7" / f"scene{i:04d}.yaml")
        gc[k]["position"] = float(panda.upper[0]) + beyond
        (root / "problems" / "box_arm7" / f"request{i:04d}.yaml").write_text(yaml.safe_dump(req))
    rs = b.robot_set(root)
    assert (rs.name, rs.urdf.name, rs.scenarios()) == ("arm7", "arm7_spherized.urdf", ("box",))
    assert b.write_worlds(tmp_path / "w", ("box",), None, rs) == 2
    import json

    w = json.loads((tmp_path / "w" / "box-0001.json").read_text())
    assert w["goal"]["joints"][0] == float(panda.upper[0])
    assert w["x-moveit"]["onto_limits"] == [{"end": "goal", "joint": panda.joint_names[0],
                                            "given": float(panda.upper[0]) + 5e-6, "used": float(panda.upper[0])}]
    rows = mbm.run(b.mbm_cases(("box",), None, rs), ["rrt_connect_compiled"], 0, b.PLANNER_PARAMS)
    assert [r["valid"] for r in rows] == [True, False]
    assert rows[0]["success"] and rows[0]["dense_ok"]
    assert "world.goal.joints" in rows[1]["invalid_reason"] and panda.joint_names[0] in rows[1]["invalid_reason"]
