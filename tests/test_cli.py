"""The command line: JSON shape, exit codes, one-line errors (never a traceback)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from armplan.cli import main

PLAN_KEYS = {"world", "planner", "seed", "success", "status", "message", "path", "length", "nodes",
             "raw_nodes", "time_s", "evaluations", "iterations"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_json_point_world(capsys, tmp_path):
    png = tmp_path / "p.png"
    code, out, err = run(capsys, "plan", "2d-sparse", "--iterations", "150", "--json", "--plot", str(png))
    assert code == 0, err
    d = json.loads(out)  # exactly one JSON object on stdout
    assert PLAN_KEYS <= set(d)
    assert d["success"] is True and d["status"] == "exact" and d["planner"] == "ccavoa" and d["seed"] == 0
    p = np.array(d["path"])
    np.testing.assert_allclose(p[0], [0, 0])
    np.testing.assert_allclose(p[-1], [50, 50])
    assert d["nodes"] == len(p) <= d["raw_nodes"]
    assert d["length"] == pytest.approx(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    assert png.stat().st_size > 10_000


def test_plan_is_reproducible(capsys):
    a = run(capsys, "plan", "2d-dense", "--iterations", "60", "--seed", "3", "--json")[1]
    b = run(capsys, "plan", "2d-dense", "--iterations", "60", "--seed", "3", "--json")[1]
    da, db = json.loads(a), json.loads(b)
    assert da["path"] == db["path"] and da["evaluations"] == db["evaluations"]


@pytest.mark.parametrize("planner", ["ccavoa", "avoa"])
@pytest.mark.parametrize("how", [("--preset", "paper"), ("--set", "preset=paper")])
def test_preset_paper_on_a_point_world_is_the_faithful_planner(capsys, planner, how):
    # the faithful algorithm of docs/reproduction.md must be one flag away on the command line too
    import armplan
    from armplan.problem import PointProblem

    code, out, err = run(capsys, "plan", "2d-dense", "--planner", planner, *how, "--iterations", "40", "--json")
    assert code == 0, err
    ref = armplan.planners.get(planner, preset="paper", iterations=40).solve(PointProblem("2d-dense"), rng=0)
    assert json.loads(out)["path"] == ref.path.tolist()
    if planner == "ccavoa":  # the product default seeds from a roadmap: another path
        default = armplan.planners.get(planner, iterations=40).solve(PointProblem("2d-dense"), rng=0)
        assert default.path.tolist() != ref.path.tolist()


def test_plan_human_summary(capsys):
    code, out, _ = run(capsys, "plan", "2d-sparse", "--planner", "rrt")
    assert code == 0 and "found a path" in out and "seed 0" in out


def test_no_path_exit_1(capsys):
    # one iteration of a tiny population cannot get around the dense obstacles
    code, out, _ = run(capsys, "plan", "2d-dense", "--planner", "avoa", "--iterations", "1", "--population", "2",
                       "--set", "repair=false", "--json")
    d = json.loads(out)
    assert code == 1 and d["success"] is False and d["path"] is None and d["length"] is None
    assert d["status"] in ("no-solution", "budget-exhausted") and d["message"]


@pytest.mark.parametrize("argv,needle", [
    (["plan", "2d-dens"], "did you mean '2d-dense'"),
    (["plan", "2d-dense", "--planner", "ccavao"], "unknown planner 'ccavao' (did you mean 'ccavoa'?)"),
    (["plan", "2d-dense", "--set", "iteratons=5"], "unknown parameter 'iteratons' (did you mean 'iterations'?)"),
    (["plan", "2d-dense", "--set", "oops"], "--set 'oops': must be key=value"),
    (["plan", "2d-dense", "--iterations", "0"], "iterations: must be an integer >= 1"),
    (["plan", "2d-dense", "--set", "penalty=soft"], "penalty: must be one of graded, binary"),
    (["validate", "nope/missing.json"], "file not found"),
    (["plan", "2d-dense", "--time-limit", "-1"], "time_limit_s: must be a finite number > 0"),
    (["plan", "2d-dense", "--seed", "-1"], "--seed: must be an integer >= 0, got -1"),
    (["plan", "2d-dense", "--planner", "nope"], "unknown planner 'nope'; valid: astar, avoa, ccavoa"),
    (["plan", "2d-dense", "--planner", "memetic", "--preset", "paper"],
     "--preset paper: planner 'memetic' has no paper preset on point worlds; planners with one: avoa, ccavoa"),
    (["plan", "2d-dense", "--preset", "cycle-time"], "'cycle-time' is only for arm worlds"),
])
def test_bad_input_exit_2_one_line(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert needle in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert out == ""


def test_malformed_file_via_subprocess(tmp_path):
    f = tmp_path / "w.json"
    f.write_text('{"format": "armplan-world/1", "name": "x", "bounds": {"lower": [0, 0], "upper": [1, 1]}, '
                 '"start": [0, 0], "goal": [1, 1], "obstacles": [{"type": "sphere", "center": [0.5, 0.5], '
                 '"radius": -1}]}')
    r = subprocess.run([sys.executable, "-m", "armplan.cli", "plan", str(f)], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == "armplan: error: world.obstacles[0].radius: must be a finite number > 0, got -1"


def test_validate_and_lists(capsys):
    code, out, _ = run(capsys, "validate", "arm-workcell")
    assert code == 0 and out.startswith("ok: arm-workcell")
    code, out, _ = run(capsys, "worlds", "--json")
    assert {w["name"] for w in json.loads(out)["worlds"]} >= {"2d-dense", "arm-seed"}
    code, out, _ = run(capsys, "planners", "--json")
    d = json.loads(out)
    names = {p["name"] for p in d["planners"]}
    assert {"avoa", "ccavoa", "rrt", "astar"} <= names
    cc = next(p for p in d["planners"] if p["name"] == "ccavoa")
    assert cc["params"]["population"]["default"] == 50 and cc["params"]["iterations"]["default"] == 500
    assert cc["description"]
