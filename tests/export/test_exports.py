"""Exports: one checked motion in every file (read back and compared with the Execution), the .LS
layout byte-identical to the reference example, round trips, errors."""
from __future__ import annotations

import json
import math
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

import armplan
from armplan.errors import InputError, UnknownNameError
from armplan.export import export_file, ls_text, parse_ls, read_csv, read_ls, to_csv, to_ls, to_ros_json
from armplan.trajectory import Execution, execute

REF_LS = Path("/work/shared/reference/example-fanuc-program.LS")
P18 = np.deg2rad([[32.71, 18.70, -45.98, 0, -44.02, -32.71], [25.56, 25.22, -36.52, 0, -53.48, -25.56],
                  [22.87, 23.40, -31.67, 0, -58.33, -22.87], [5.59, 25.86, -20.73, 0, -69.27, -5.59],
                  [4.13, 26.68, -19.24, 0, -70.76, -4.13], [1.96, 27.37, -20.01, 0, -69.99, -1.96],
                  [-12.97, 32.68, -19.61, 0, -70.39, 12.97], [-21.07, 50.49, -29.24, 0, -60.76, 21.07]])
TS = datetime(2026, 1, 1, 12, 0, 0)


@pytest.fixture(scope="module")
def planned():
    problem = armplan.make_problem("arm-workcell")
    result = armplan.planners.get("ccavoa", iterations=100).solve(problem, rng=0)
    assert result, result.message
    return problem, result


@pytest.fixture(scope="module", params=["quintic", "time-optimal"])
def plan(planned, request):
    """The execution of one plan, with each timing method: every export property holds for both."""
    problem, result = planned
    return problem, result, execute(problem, result, timing=request.param)


def test_ls_layout_matches_reference_example():
    """The layout writer alone (no remarks) reproduces the reference program byte for byte."""
    if not REF_LS.exists():
        pytest.skip("reference example not available")
    text = ls_text(P18, "PATHP18", terms=["FINE"] + ["CNT100"] * 6 + ["FINE"], speeds=[100] * 7,
                   comment="paper P1-P8", timestamp=TS)
    assert text == REF_LS.read_text()
    np.testing.assert_allclose(read_ls(REF_LS.read_text()), P18, atol=np.radians(5e-4))
    prog = parse_ls(REF_LS.read_text())
    assert prog.terms == ["FINE"] + ["CNT100"] * 6 + ["FINE"] and prog.speeds == [50] + [100] * 7
    assert (prog.uframe, prog.utool, prog.comment, prog.remarks) == (0, 1, "paper P1-P8", [])


def _times_index(ex: Execution) -> np.ndarray:
    return np.clip(np.searchsorted(ex.samples.t, ex.waypoint_times - 1e-9), 0, len(ex.samples.t) - 1)


def test_execution_is_one_checked_motion(plan):
    problem, result, ex = plan
    assert ex.mode.startswith("spline") or ex.mode == "rest-to-rest"
    np.testing.assert_array_equal(ex.joint_path, result.joint_path)
    # the waypoints, their chords and the sampled motion all pass the rigorous whole-arm check
    assert problem.validate_joint_path(ex.waypoints) and problem.validate_joint_path(ex.samples.q)
    # the timed motion rests exactly at the stops, at its waypoint times; the quintic spline passes through
    # the blended waypoints too, the time-optimal timing cuts their corners (as a controller's CNT does)
    q, qd, qdd = ex.trajectory.sample(ex.waypoint_times)
    np.testing.assert_allclose(q[ex.stops], ex.waypoints[ex.stops], atol=1e-9)
    if ex.timing == "quintic":
        np.testing.assert_allclose(q, ex.waypoints, atol=1e-9)
    assert ex.stops[0] and ex.stops[-1]
    np.testing.assert_allclose(qd[ex.stops], 0.0, atol=1e-9)
    np.testing.assert_allclose(qdd[ex.stops], 0.0, atol=1e-9 if ex.timing == "quintic" else 1e-3)  # piece joins
    # ...and does not stop at a blended waypoint
    if (~ex.stops).any():
        assert np.abs(qd[~ex.stops]).max(axis=1).min() > 1e-3
    assert ex.samples.t[0] == 0 and ex.samples.t[-1] == pytest.approx(ex.trajectory.duration)
    assert np.diff(ex.samples.t).max() <= ex.dt_s + 1e-12
    assert ex.actuators.violations == ()
    assert np.abs(ex.samples.tau[:, 1]).max() > 500  # the 165 kg payload costs real torque on J2
    m = ex.metrics
    assert m.duration_s == pytest.approx(ex.duration)
    assert ex.margin_m <= m.clearance_m <= problem.robot_clearance(ex.samples.q).min() + 1e-9
    assert m.flange_travel_m >= np.linalg.norm(problem.goal - problem.start)


def test_all_three_files_hold_the_execution(plan, tmp_path):
    problem, result, ex = plan
    files = {fmt: export_file(ex, fmt, tmp_path / f"p.{fmt}", name="WCELL") for fmt in ("ls", "csv", "ros-json")}
    # .LS: the waypoints, FINE exactly at the stops, CNTn at the proven corners, frames and remarks
    text = files["ls"].read_text()
    prog = parse_ls(text)
    np.testing.assert_allclose(prog.points, ex.waypoints, atol=np.radians(5e-4) + 1e-12)
    assert prog.terms == ["FINE" if c == 0 else f"CNT{c}" for c in ex.cnt]
    assert (prog.uframe, prog.utool) == (0, 1)
    n = len(ex.waypoints)
    assert f"LINE_COUNT\t= {len(prog.remarks) + 2 + n};" in text and text.startswith("/PROG  WCELL\n")
    assert text.endswith("/END\n") and text.count("J P[") == n
    first = "\t" + ",\t".join(f"J{j + 1}= {math.degrees(ex.waypoints[0, j]) + 0:10.3f} deg" for j in range(3))
    assert first in text
    last = ",\t".join(f"J{j + 1}= {math.degrees(ex.waypoints[-1, j]):10.3f} deg" for j in range(3, 6))
    assert last.replace("-0.000", " 0.000") in text
    rem = " | ".join(prog.remarks)
    for part in ("armplan arm-workcell", f"seed {ex.seed} ccavoa", f"margin {ex.margin_m * 1e3:.1f} mm",
                 f"clearance {ex.clearance_m * 1e3:.1f} mm", "UT1 default, flange", "UF0 default, WORLD"):
        assert part in rem
    assert prog.speeds[0] == 50 and all(1 <= p <= 100 for p in prog.speeds)
    overall = (np.abs(ex.samples.qd) / problem.robot.velocity).max()
    assert max(prog.speeds[1:]) == math.ceil(100 * overall - 1e-9)  # the fastest move sets the top %
    # CSV: the samples themselves (degrees in the file, SI after reading)
    head = files["csv"].read_text().splitlines()[0].split(",")
    assert head[:2] == ["t_s", "q1_deg"] and "qd6_deg_s" in head and head[-1] == "tau6_Nm" and len(head) == 31
    back = read_csv(files["csv"].read_text())
    for k in ("t", "q", "qd", "qdd", "jerk", "tau"):
        np.testing.assert_allclose(back[k], getattr(ex.samples, k), rtol=1e-10, atol=1e-9)
    # ROS: the same samples in URDF convention, robot joint names
    msg = json.loads(files["ros-json"].read_text())
    assert msg["joint_names"] == list(problem.robot.joint_names)
    pos = np.array([p["positions"] for p in msg["points"]])
    np.testing.assert_allclose(problem.robot.from_urdf(pos), ex.samples.q, atol=1e-12)
    tfs = np.array([p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 for p in msg["points"]])
    np.testing.assert_allclose(tfs, ex.samples.t, atol=1e-9)
    vel = np.array([p["velocities"] for p in msg["points"]])
    eff = np.array([p["effort"] for p in msg["points"]])
    # power is convention independent: tau_u . qd_u = tau_f . qd_f
    np.testing.assert_allclose((eff * vel).sum(1), (ex.samples.tau * ex.samples.qd).sum(1), rtol=1e-9, atol=1e-6)
    # the files agree with each other where the motion rests (at every waypoint for the quintic spline)
    k = _times_index(ex)
    at = slice(None) if ex.timing == "quintic" else ex.stops
    np.testing.assert_allclose(back["q"][k][at], prog.points[at],
                               atol=np.radians(5e-4) + ex.dt_s * problem.robot.velocity.max())


def test_blend_none_stops_everywhere(planned):
    problem, result = planned
    ex = execute(problem, result, blend="none")
    assert ex.stops.all()
    _, qd, _ = ex.trajectory.sample(ex.waypoint_times)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)
    assert set(parse_ls(to_ls(ex, timestamp=TS)).terms) == {"FINE"}
    assert problem.validate_joint_path(ex.samples.q)


def test_world_tool_and_user_frame_reach_the_program(tmp_path):
    w = json.loads((Path(armplan.world.__file__).parent / "worlds" / "arm-seed.json").read_text())
    w["tool"] = {"number": 3, "xyz": [0, 0, 250], "wpr_deg": [0, 90, 0]}
    w["user_frame"] = {"number": 2, "xyz": [1000, 0, 0]}
    f = tmp_path / "tooled.json"
    f.write_text(json.dumps(w))
    problem = armplan.make_problem(str(f))
    result = armplan.planners.get("rrt_connect_joint").solve(problem, rng=1)
    assert result, result.message
    ex = execute(problem, result, smoothing=False)
    assert ex.tool.number == 3 and ex.tool_given and ex.user_frame.number == 2
    np.testing.assert_allclose(ex.tool.xyz, [0, 0, 0.25])
    prog = parse_ls(to_ls(ex, timestamp=TS))
    assert (prog.utool, prog.uframe) == (3, 2)
    assert "UT3 TCP 0.0,0.0,250.0 mm" in prog.remarks and "UT3 WPR 0.0,90.0,0.0 deg" in prog.remarks
    assert "UF2 XYZ 1000.0,0.0,0.0 mm" in prog.remarks and "UT3 from world file" in prog.remarks
    assert "UF : 2, UT : 3," in to_ls(ex, timestamp=TS)
    back = Execution.from_dict(json.loads(json.dumps(ex.to_dict())))
    assert back.tool.number == 3 and back.tool_given and np.allclose(back.tool.wpr, [0, math.pi / 2, 0])
    with pytest.raises(armplan.WorldError, match=r"tool.number: must be an integer 0..10"):
        armplan.load_world(str(_write(tmp_path, {**w, "tool": {"number": 11}})))
    pt = json.loads((Path(armplan.world.__file__).parent / "worlds" / "2d-dense.json").read_text())
    with pytest.raises(armplan.WorldError, match=r"tool: only arm worlds"):
        armplan.load_world(str(_write(tmp_path, {**pt, "tool": {"number": 1}})))


def _write(folder: Path, data: dict) -> Path:
    f = folder / "w.json"
    f.write_text(json.dumps(data))
    return f


def _assert_same(a, b, path="execution"):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert b == pytest.approx(a, rel=1e-15, abs=1e-300), path  # mm <-> m may round by one ulp
    else:
        assert a == b, path


def test_execution_round_trip(plan):
    _, _, ex = plan
    d = json.loads(json.dumps(ex.to_dict()))
    back = Execution.from_dict(d)
    _assert_same(d, back.to_dict())
    for k in ("waypoints", "waypoint_times", "cnt", "joint_path"):
        np.testing.assert_array_equal(getattr(back, k), getattr(ex, k))
    for k in ("t", "q", "qd", "qdd", "jerk", "tau"):
        np.testing.assert_array_equal(getattr(back.samples, k), getattr(ex.samples, k))
    assert type(back.trajectory) is type(ex.trajectory)
    np.testing.assert_array_equal(back.trajectory.sample(ex.waypoint_times)[0], ex.trajectory.sample(ex.waypoint_times)[0])
    assert back.actuators.D == ex.actuators.D and back.actuators.limits.status == ex.actuators.limits.status
    assert to_ls(back, timestamp=TS) == to_ls(ex, timestamp=TS) and to_csv(back) == to_csv(ex)
    d.pop("cnt")
    with pytest.raises(InputError, match=r"trajectory.cnt: missing"):
        Execution.from_dict(d)


def test_plan_result_round_trip(planned):
    _, result = planned
    assert isinstance(result.joint_path, np.ndarray) and result.joint_path.shape == (result.nodes, 6)
    assert "joint_path" not in result.extras
    d = json.loads(json.dumps(result.to_dict()))
    back = armplan.PlanResult.from_dict(d)
    for k in ("path", "raw_path", "joint_path", "history"):
        np.testing.assert_array_equal(getattr(back, k), getattr(result, k))
    assert (back.status, back.length, back.seed, back.params) == (result.status, result.length, result.seed,
                                                                 result.params)
    assert back.to_dict() == d
    point = armplan.planners.get("rrt").solve(armplan.make_problem("2d-sparse"), rng=0)
    assert point.joint_path is None and armplan.PlanResult.from_dict(point.to_dict()).joint_path is None
    failed = armplan.PlanResult(False, armplan.Status.NO_SOLUTION, "none", "x")
    assert armplan.PlanResult.from_dict(json.loads(json.dumps(failed.to_dict()))).length == float("inf")
    with pytest.raises(InputError, match="result.status: unknown status"):
        armplan.PlanResult.from_dict({**d, "status": "maybe"})


def test_timing_is_a_parameter(planned):
    problem, result = planned
    ex = execute(problem, result, timing="quintic")
    from armplan.trajectory import quintic_timing

    def slow(waypoints, model, slowdown, stops):
        return quintic_timing(waypoints, model, 2.0 * slowdown, stops)

    ex2 = execute(problem, result, timing=slow)
    assert ex2.timing == "slow" and ex2.duration == pytest.approx(2 * ex.duration, rel=1e-9)
    with pytest.raises(UnknownNameError, match="unknown timing 'fast'"):
        execute(problem, result, timing="fast")


def test_errors(planned, tmp_path):
    problem, result = planned
    ex = execute(problem, result, smoothing=False)
    for fn in (to_ls, to_csv, to_ros_json):
        with pytest.raises(InputError, match="exporters take an Execution"):
            fn({"joint_path": P18.tolist()})
    with pytest.raises(InputError, match="at most 8"):
        to_ls(ex, "ABCDEFGHIJ")
    with pytest.raises(InputError, match="name: must start with a letter"):
        to_ls(ex, "1ABC")
    with pytest.raises(InputError, match=r"joint_names: must be 6 distinct"):
        to_ros_json(ex, joint_names=["a"] * 6)
    with pytest.raises(InputError, match=r"terms\[1\]: must be FINE or CNT0..CNT100"):
        ls_text(P18[:2], "X", terms=["FINE", "CNT101"], speeds=[10])
    with pytest.raises(InputError, match="ls: no /POS"):
        read_ls("/PROG X\n/END\n")
    with pytest.raises(UnknownNameError, match="unknown export format 'xls'"):
        export_file(ex, "xls", tmp_path / "x")
    failed = armplan.PlanResult(False, armplan.Status.NO_SOLUTION, "none", "x")
    with pytest.raises(InputError, match="result: no joint path"):
        execute(armplan.make_problem("arm-seed"), failed)
