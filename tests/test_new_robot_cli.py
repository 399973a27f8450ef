"""The product on a robot and cells nobody tuned for (session 7, robot7), exactly as the README and docs/urdf.md
say: ``armplan convert moveit`` of the fixtures' MoveIt scenes (``tests/data/new_robot``), ``validate``,
``plan --json --plot --html``, ``export`` (csv, ros-json; ls refused), ``bench``. Every executed motion is checked
with python-fcl on the robot's real URDF geometry (meshes, primitives) against the scene's objects built from
the YAML on their own (``tests/new_robot_refs.py``), not against armplan's capsules or converted world."""
from __future__ import annotations

import json

import numpy as np
import pytest

from armplan.export import read_csv
from cli_helpers import one_error_line, run_cli, without_compile_notice
from new_robot_refs import SCENARIOS, SRDF, URDF, acm_allowed, link_geometry, problem_files, real_clearances, \
    scene_objects, yourdf

pytest.importorskip("fcl")
pytest.importorskip("yourdfpy")


def _convert(capsys, tmp_path, scenario: str, i: int) -> str:
    robot = SCENARIOS[scenario]
    scene, request = problem_files(scenario, i)
    out = tmp_path / f"{scenario}-{i}.json"
    code, so, se = run_cli(capsys, "convert", "moveit", str(scene), str(request), "--urdf", str(URDF[robot]),
                           "--srdf", str(SRDF[robot]), "-o", str(out))
    assert code == 0 and se == "", se
    return str(out)


def _fcl_free(scenario: str, i: int, q: np.ndarray, joint_names: list[str], checked_self: list) -> float:
    """Smallest real-geometry distance (m) along the samples ``q``; asserts every one is positive."""
    robot = SCENARIOS[scenario]
    scene, _ = problem_files(scenario, i)
    objs, root = scene_objects(scene)
    u = yourdf(robot)
    geos = link_geometry(u)
    allowed = acm_allowed(scene)
    low = np.inf
    for x in q:
        obs, selfd = real_clearances(u, geos, joint_names, x, objs, root, allowed, checked_self)
        worst = min(list(obs.values()) + list(selfd.values()))
        assert worst > 0.0, (x, min(obs, key=obs.get), min(selfd, key=selfd.get) if selfd else None)
        low = min(low, worst)
    return low


def _checked_self_pairs(world_file: str) -> list[tuple[str, str]]:
    from armplan.robot.selfcollision import link_pairs
    from armplan.robot.worldrobot import world_robot
    from armplan.world import load_world

    m = world_robot(load_world(world_file))
    names = m.link_names
    return [(names[a], names[b]) for a, b in link_pairs(m)
            if not names[a].startswith("tool:") and not names[b].startswith("tool:")]


def test_six_axis_cell_end_to_end(capsys, tmp_path):
    w = _convert(capsys, tmp_path, "rk6_cell", 1)
    code, out, err = run_cli(capsys, "validate", w)
    assert code == 0 and "mesh triangles" in out and "cylinders" in out, out  # the fixture mesh is counted
    plot, html = tmp_path / "p.png", tmp_path / "r.html"
    code, out, err = run_cli(capsys, "plan", w, "--json", "--plot", str(plot), "--html", str(html))
    assert code == 0, err
    assert "Traceback" not in err
    d = json.loads(out)
    assert d["success"] and d["joint_names"] == [f"joint_a{k}" for k in range(1, 7)] and d["margin_mm"] == 20.0
    assert plot.stat().st_size > 10_000 and html.stat().st_size > 10_000
    tr = d["trajectory"]
    q = np.asarray(tr["q"])
    assert tr["prismatic"] == [] and tr["units"]["q"] == "rad"
    # the executed motion (every 4th 10 ms sample and the last) is free for the real geometry
    low = _fcl_free("rk6_cell", 1, np.concatenate([q[::4], q[-1:]]), d["joint_names"], _checked_self_pairs(w))
    assert low >= 0.02 - 1e-6  # at least the planning margin: the capsules cover the real meshes
    plan = tmp_path / "plan.json"
    plan.write_text(out)
    code, _, err = run_cli(capsys, "export", str(plan), "--format", "csv", "-o", str(tmp_path / "p.csv"))
    assert code == 0, err
    back = read_csv((tmp_path / "p.csv").read_text())
    assert np.abs(back["q"] - q).max() < 1e-9
    code, _, err = run_cli(capsys, "export", str(plan), "--format", "ros-json", "-o", str(tmp_path / "p.ros.json"))
    ros = json.loads((tmp_path / "p.ros.json").read_text())
    assert code == 0 and ros["joint_names"] == d["joint_names"]
    assert np.abs(np.array([p["positions"] for p in ros["points"]]) - q).max() < 1e-12
    code, _, err = run_cli(capsys, "export", str(plan), "--format", "ls", "-o", str(tmp_path / "p.ls"))
    assert code == 2 and "--format ls" in one_error_line(err)


def test_track_robot_plan_and_exports_keep_metres(capsys, tmp_path):
    """The 7-joint robot on a linear track: ``armplan plan`` used to stop at the dynamics ('revolute joints
    only', exit 2), and the CSV wrote the track's metres as degrees (2.3 m as '131.99' in q1_deg)."""
    w = _convert(capsys, tmp_path, "track_line", 1)
    code, out, err = run_cli(capsys, "plan", w, "--json")
    assert code == 0, err
    d = json.loads(out)
    tr = d["trajectory"]
    q = np.asarray(tr["q"])
    assert d["joint_names"][0] == "track_joint" and tr["prismatic"] == [0] and "track_joint" in tr["units"]["prismatic"]
    assert 0.0 <= q[:, 0].min() and q[:, 0].max() <= 3.0
    _fcl_free("track_line", 1, np.concatenate([q[::6], q[-1:]]), d["joint_names"], _checked_self_pairs(w))
    plan = tmp_path / "plan.json"
    plan.write_text(out)
    assert run_cli(capsys, "export", str(plan), "--format", "csv", "-o", str(tmp_path / "t.csv"))[0] == 0
    text = (tmp_path / "t.csv").read_text()
    head = text.splitlines()[0].split(",")
    assert head[1] == "q1_mm" and head[2] == "q2_deg" and "qd1_mm_s" in head and "tau1_N" in head and "tau2_Nm" in head
    first = [float(x) for x in text.splitlines()[1].split(",")]
    assert first[1] == pytest.approx(1e3 * q[0, 0], abs=1e-6) and first[2] == pytest.approx(np.degrees(q[0, 1]))
    back = read_csv(text)
    assert np.abs(back["q"] - q).max() < 1e-9 and np.abs(back["qd"] - np.asarray(tr["qd"])).max() < 1e-9
    assert run_cli(capsys, "export", str(plan), "--format", "ros-json", "-o", str(tmp_path / "t.ros.json"))[0] == 0
    ros = json.loads((tmp_path / "t.ros.json").read_text())
    assert np.abs(np.array([p["positions"] for p in ros["points"]])[:, 0] - q[:, 0]).max() < 1e-12  # metres


def test_bench_over_the_new_worlds(capsys, tmp_path):
    worlds = [_convert(capsys, tmp_path, "rk6_cell", 2), _convert(capsys, tmp_path, "track_line", 1)]
    code, out, err = run_cli(capsys, "bench", *worlds, "--planners", "cycle_time,rrt_connect_compiled", "--runs", "1",
                             "--jobs", "1", "--quiet")
    assert code == 0, err
    assert "Traceback" not in err and without_compile_notice(err).strip() == "", err
    for name in ("cycle_time", "rrt_connect_compiled", "scene0002", "scene0001"):
        assert name in out, out


def test_a_continuous_joint_goal_beyond_pi_converts_to_a_world_that_validates(capsys, tmp_path):
    """MoveIt takes any angle for a continuous joint; the converter wrote 4.0 rad for J6 (range +-pi), and that
    world then failed ``armplan validate`` (exit 2): the same angle is now written as 4 - 2 pi (the lead's
    ``x-moveit.onto_limits``, ed8355e, landed while this was found; this test keeps it on the new robot)."""
    import yaml

    scene, request = problem_files("rk6_cell", 1)
    req = yaml.safe_load(request.read_text())
    for c in req["goal_constraints"][0]["joint_constraints"]:
        if c["joint_name"] == "joint_a6":
            c["position"] = 4.0
    (tmp_path / "req.yaml").write_text(yaml.safe_dump(req))
    out = tmp_path / "w.json"
    code, _, err = run_cli(capsys, "convert", "moveit", str(scene), str(tmp_path / "req.yaml"), "--urdf",
                           str(URDF["rk6"]), "--srdf", str(SRDF["rk6"]), "-o", str(out))
    assert code == 0, err
    w = json.loads(out.read_text())
    assert w["goal"]["joints"][5] == pytest.approx(4.0 - 2 * np.pi, abs=1e-12)
    assert [(c["end"], c["joint"]) for c in w["x-moveit"]["onto_limits"]] == [("goal", "joint_a6")]
    assert run_cli(capsys, "validate", str(out))[0] == 0
