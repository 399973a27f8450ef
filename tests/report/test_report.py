"""The HTML reports without a browser: inputs, figures, figures' numbers, the CLI."""
from __future__ import annotations

import json
import re
import sqlite3

import numpy as np
import pytest

from armplan.cli import main
from armplan.errors import InputError
from armplan.bench.html import write_html_report as write_campaign_report
from armplan.report import input_kind, plan_view, read_plan_json, write_plan_report


def _data(html: str) -> dict:
    m = re.search(r'<script id="armplan-data" type="application/json">(.*?)</script>', html, re.S)
    assert m, "no data block"
    return json.loads(m.group(1).replace("<\\/", "</"))


def _self_contained(html: str) -> None:
    # every script inline, no stylesheet or image links, a policy that forbids fetching anything
    assert not re.search(r"<script[^>]*\bsrc=", html)
    assert not re.search(r"<link\b", html)
    assert not re.search(r"<img[^>]*\bsrc=[\"']?https?:", html)
    assert "default-src 'none'" in html
    assert "Plotly" in html and len(html) > 3_000_000  # plotly.js is inlined


def test_point_2d_report_has_optimum_and_gap(plan_2d, tmp_path):
    from armplan.optimum import shortest_path_length

    out = write_plan_report(plan_2d, tmp_path / "r.html")
    html = out.read_text()
    _self_contained(html)
    d = _data(html)
    names = [tr.get("name") for tr in d["figures"]["scene"]["data"]]
    assert "exact optimum" in names and "rrt path" in names
    opt = shortest_path_length("2d-dense")
    gap = 100 * (plan_2d["length"] / opt - 1)
    assert f"{gap:.3f} %" in html
    # every start/goal marker inside the drawn range (the static picture cut them in half)
    lay = d["figures"]["scene"]["layout"]
    for tr in d["figures"]["scene"]["data"]:
        if tr.get("name") in ("start", "goal"):
            assert lay["xaxis"]["range"][0] < tr["x"][0] < lay["xaxis"]["range"][1]
            assert lay["yaxis"]["range"][0] < tr["y"][0] < lay["yaxis"]["range"][1]
    # obstacles: one circle shape per sphere, with the world's centres and radii
    circles = [s for s in lay["shapes"] if s["type"] == "circle"]
    from armplan.world import load_world

    w = load_world("2d-dense")
    assert len(circles) == len(w.obstacles.sphere_radii)
    c0 = circles[0]
    assert np.isclose((c0["x1"] - c0["x0"]) / 2, w.obstacles.sphere_radii[0])


def test_point_3d_report_and_convergence(plan_3d, tmp_path):
    d = dict(plan_3d, history=list(np.geomspace(200.0, 90.0, 30)))
    html = write_plan_report(d, tmp_path / "r.html").read_text()
    figs = _data(html)["figures"]
    assert figs["scene"]["data"][0]["type"] == "mesh3d"  # shaded spheres
    assert figs["scene"]["data"][0]["lighting"]["diffuse"] > 0
    assert "convergence" in figs and len(figs["convergence"]["data"][0]["y"]) == 30
    assert "best-known length" in html


def test_arm_report_frames_and_limits(plan_arm, tmp_path):
    from armplan.robot import load_robot
    from armplan.robot.collision import capsule_segments
    from armplan.trajectory.limits import model_limits

    html = write_plan_report(plan_arm, tmp_path / "arm.html").read_text()
    _self_contained(html)
    d = _data(html)
    m = load_robot("fanuc_r2000ic_165f")
    t = np.asarray(plan_arm["trajectory"]["t"])
    assert np.isclose(d["duration"], t[-1])
    # the capsule end points of a frame are the model's at that time (mm, rounded to 0.1)
    k = len(d["t"]) // 2
    i = int(np.argmin(np.abs(t - d["t"][k])))
    a, b = capsule_segments(m, np.asarray(plan_arm["trajectory"]["q"][i]), "fanuc_world")
    assert np.allclose(np.asarray(d["A"][k]), a * 1e3, atol=0.06)
    assert np.allclose(np.asarray(d["B"][k]), b * 1e3, atol=0.06)
    # joint curves: 5 quantities x 6 joints, each with its two limit lines
    curves = d["figures"]["curves"]["data"]
    lim = model_limits(m)
    vel_upper = [tr for tr in curves if tr["name"] == "J1 upper limit" and tr["yaxis"] == "y7"]
    assert vel_upper and np.isclose(vel_upper[0]["y"][0], np.degrees(lim.vel[0]))
    assert sum(tr["name"].endswith("limit") for tr in curves) == 5 * 6 * 2
    assert len(d["figures"]["curves"]["layout"]["shapes"]) == 6  # the time cursor, one per column


def test_min_clearance_witness_points_match_the_checker(plan_arm):
    from armplan.report.arm import min_clearance
    from armplan.robot import ArmCollision, load_robot
    from armplan.world import load_world

    w = load_world("arm-seed")
    m = load_robot(w.robot)
    q = np.asarray(plan_arm["trajectory"]["q"])
    mc = min_clearance(m, w.obstacles, q, w.frame)
    ref = ArmCollision(m, w.obstacles, margin=0.0, frame=w.frame).clearance(q)
    assert np.isclose(mc["clearance_m"], ref.min()) and mc["index"] == int(np.argmin(ref))
    # the two points found with numpy are that far apart (spheres: exact up to the 401-point sampling)
    assert mc["clearance_m"] > 0.01  # these waypoints clear the spheres
    gap = float(np.linalg.norm(mc["arm_point"] - mc["obstacle_point"]))
    assert abs(gap - mc["clearance_m"]) < 2e-3


def test_arm_report_without_trajectory_steps_through_waypoints(plan_arm, tmp_path):
    d = {k: v for k, v in plan_arm.items() if k != "trajectory"}
    html = write_plan_report(d, tmp_path / "a.html").read_text()
    data = _data(html)
    assert data["timed"] is False and len(data["t"]) == len(plan_arm["joint_path"])
    assert "none in this JSON" in html


def test_campaign_report_tables_match_stats(campaign_store, tmp_path):
    from armplan.bench.stats import summarize
    from armplan.bench.store import Store

    html = write_campaign_report(campaign_store, tmp_path / "c.html").read_text()
    _self_contained(html)
    d = _data(html)
    with Store(campaign_store) as st:
        rows = st.rows()
    assert len(d["runs"]) == len(rows) == 12
    ref = {(s["world"], s["planner"]): s for s in summarize(rows)}
    for s in d["summary"]:
        r = ref[(s["world"], s["planner"])]
        assert s["successes"] == r["successes"] and s["success_ci_low"] == pytest.approx(r["success_ci_low"])
    assert html.count('class="f-world"') == 2 and html.count('class="f-planner"') == 2
    assert "Mann-Whitney" in html and '<table id="tests">' in html


def test_input_errors_name_the_input(tmp_path):
    with pytest.raises(InputError, match="not found"):
        input_kind(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{nope")
    with pytest.raises(InputError, match="bad.json: not valid JSON"):
        read_plan_json(bad)
    db = tmp_path / "other.sqlite"
    sqlite3.connect(db).execute("CREATE TABLE x (a)").connection.commit()
    assert input_kind(db) == "campaign"
    with pytest.raises(InputError, match="without a 'runs' table"):
        write_campaign_report(db, tmp_path / "o.html")
    with pytest.raises(InputError, match="world"):
        plan_view({"planner": "x"})
    with pytest.raises(InputError, match="pass --world"):
        plan_view({"world": "no-such-world"})
    with pytest.raises(InputError, match="path: points of dimension 3"):
        plan_view({"world": "2d-dense", "path": [[0, 0, 0], [1, 1, 1]]})


def test_cli_report_and_plan_html(tmp_path, capsys, plan_2d):
    j = tmp_path / "p.json"
    j.write_text(json.dumps(plan_2d))
    assert main(["report", str(j), "-o", str(tmp_path / "r.html")]) == 0
    assert "point" not in capsys.readouterr().out  # the note goes to stderr
    assert (tmp_path / "r.html").stat().st_size > 3_000_000
    assert main(["report", str(tmp_path / "nothing.json"), "-o", str(tmp_path / "x.html")]) == 2
    assert "armplan: error: " in capsys.readouterr().err
    rc = main(["plan", "2d-sparse", "--planner", "ccavoa", "--iterations", "20", "--population", "10",
               "--html", str(tmp_path / "plan.html")])
    assert rc in (0, 1)
    d = _data((tmp_path / "plan.html").read_text())
    assert "convergence" in d["figures"]  # the shortcut carries the history the JSON has not


def test_run_duration_reads_a_column_or_extras():
    from armplan.bench.html import run_duration

    assert run_duration({"duration_s": 2.5}) == 2.5
    assert run_duration({"extras": {"trajectory_duration_s": 1.25}}) == 1.25
    assert run_duration({"extras": {"clearance_m": 0.1}}) is None
    assert run_duration({"duration_s": None, "extras": None}) is None


def test_cli_report_of_a_campaign(campaign_store, tmp_path, capsys):
    assert main(["report", str(campaign_store), "-o", str(tmp_path / "c.html")]) == 0
    assert "campaign report" in capsys.readouterr().err


def test_box_world_gets_the_exact_optimum_too(tmp_path):
    from armplan.optimum import shortest_path_length
    from armplan.world import load_world

    f = tmp_path / "boxes.json"
    f.write_text(json.dumps({"format": "armplan-world/1", "name": "boxes", "bounds": {"lower": [0, 0], "upper": [10, 10]},
                             "start": [0.5, 0.5], "goal": [9.5, 9.5],
                             "obstacles": [{"type": "box", "center": [5, 5], "size": [3, 3]}]}))
    w = load_world(str(f))
    d = {"world": str(f), "planner": "x", "success": True, "path": [[0.5, 0.5], [3.4, 6.6], [9.5, 9.5]],
         "length": 12.0}
    html = write_plan_report(d, tmp_path / "b.html").read_text()
    names = [tr.get("name") for tr in _data(html)["figures"]["scene"]["data"]]
    assert "exact optimum" in names
    assert f"{shortest_path_length(w):.6g}" in html


def test_chromium_lookup_honours_the_environment(monkeypatch, tmp_path):
    from armplan.report.browser import find_chromium

    monkeypatch.setenv("ARMPLAN_CHROMIUM", str(tmp_path / "no-browser"))
    assert find_chromium() is None  # then the browser tests skip, saying why


def test_arm_report_draws_every_obstacle_kind(plan_arm, tmp_path):
    """arm-cell (sphere, oriented box, cylinder, capsule) plus a mesh: every drawn vertex lies on the surface of
    the obstacle it draws (exact point distances of armplan.geometry), and every obstacle is drawn."""
    import json as _json

    from armplan.geometry.shapes import point_obstacle_sd
    from armplan.world import load_world

    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.icosphere(1, radius=0.2).export(tmp_path / "ball.stl")
    from importlib import resources

    src = _json.loads(resources.files("armplan").joinpath("worlds/arm-cell.json").read_text())
    src["obstacles"].append({"type": "mesh", "id": "ball", "file": "ball.stl", "scale": 1000,
                             "pose": {"position": [2200, 1500, 300]}})
    (tmp_path / "cell.json").write_text(_json.dumps(src))
    w = load_world(tmp_path / "cell.json")
    d = dict(plan_arm, world=str(tmp_path / "cell.json"))
    html = write_plan_report(d, tmp_path / "cell.html").read_text()
    scene = _data(html)["figures"]["scene"]["data"]
    solid = [tr for tr in scene if tr.get("name", "").startswith("obstacles (")]
    mesh = [tr for tr in scene if tr.get("name", "").startswith("mesh triangles (")]
    assert len(solid) == 1 and solid[0]["name"] == "obstacles (4)" and len(mesh) == 1
    arr = w.obstacles.shape_arrays()
    v = np.column_stack([solid[0]["x"], solid[0]["y"], solid[0]["z"]]) * w.scale  # mm -> m
    n_kinds = len(w.obstacles) - w.obstacles.n_triangles
    sd = np.array([[point_obstacle_sd(*p, arr, i) for i in range(n_kinds)] for p in v])
    on = np.abs(sd) < 1e-4  # on the surface of some obstacle (0.1 mm; the file's mm rounding is finer)
    assert on.any(axis=1).all()
    assert on.any(axis=0).all()  # and every obstacle has vertices drawn
    tri = np.column_stack([mesh[0]["x"], mesh[0]["y"], mesh[0]["z"]]) * w.scale
    expect = np.stack([w.obstacles.tri_a, w.obstacles.tri_b, w.obstacles.tri_c], axis=1).reshape(-1, 3)
    assert np.allclose(tri, expect, atol=1e-6)
