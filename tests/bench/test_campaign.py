import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from armplan.bench import Store, run_campaign
from armplan.errors import ArmplanError

PY = sys.executable
WORLDS = ["2d-sparse", "2d-dense"]


def _cmd(*args):
    return [PY, "-c", "import toyplanner, sys; from armplan.bench.cli import main; sys.exit(main())", *args]


def _comparable(rows):
    return sorted((r["world"], r["label"], r["seed"], r["success"], r["length"], r["nodes"], r["path"])
                  for r in rows)


def test_campaign_rows_and_summary(tmp_path):
    camp = run_campaign(WORLDS, ["test-toy"], runs=5, seed=3, jobs=1, store=tmp_path / "a.sqlite")
    rows = camp.rows()
    assert len(rows) == 10 and sorted({r["seed"] for r in rows}) == [3, 4, 5, 6, 7]
    assert all(r["success"] and r["gap_pct"] > 0 for r in rows)  # a via-point path is never optimal
    summ = camp.summary()
    assert [(s["world"], s["planner"], s["runs"]) for s in summ] == [("2d-dense", "test-toy", 5),
                                                                      ("2d-sparse", "test-toy", 5)]
    # same seeds, same results, in a process pool too
    camp2 = run_campaign(WORLDS, ["test-toy"], runs=5, seed=3, jobs=2)
    assert _comparable(camp2.rows()) == _comparable(rows)


def test_store_refuses_double_runs_and_resume_finishes(tmp_path):
    db = tmp_path / "r.sqlite"
    run_campaign(["2d-sparse"], ["test-toy"], runs=3, jobs=1, store=db)
    with pytest.raises(ArmplanError, match="resume"):
        run_campaign(["2d-sparse"], ["test-toy"], runs=5, jobs=1, store=db)
    camp = run_campaign(["2d-sparse"], ["test-toy"], runs=5, jobs=1, store=db, resume=True)
    assert camp.ran == 2 and len(camp.rows()) == 5
    # other parameters are other runs (different params hash)
    camp3 = run_campaign(["2d-sparse"], ["test-toy"], runs=2, jobs=1, store=db,
                         planner_params={"test-toy": {"tries": 50}})
    assert camp3.ran == 2 and Store(db).count() == 7


def test_kill_mid_campaign_then_resume(tmp_path):
    db = tmp_path / "kill.sqlite"
    n = 40
    args = ["2d-sparse", "--planners", "test-toy", "--runs", str(n), "--jobs", "2", "--store", str(db),
            "--quiet", "--set", "test-toy.sleep_s=0.05", "--format", "json"]
    proc = subprocess.Popen(_cmd(*args), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    t0 = time.time()
    stored = 0
    while time.time() - t0 < 60:
        time.sleep(0.1)
        if db.exists():
            try:
                stored = sqlite3.connect(db).execute("SELECT COUNT(*) FROM runs").fetchone()[0]
            except sqlite3.OperationalError:
                continue
            if stored >= 5:
                break
    assert proc.poll() is None, proc.stderr.read().decode()
    os.killpg(proc.pid, signal.SIGKILL)  # the campaign and its worker processes
    proc.wait()
    before = sqlite3.connect(db).execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert 5 <= before < n
    out = subprocess.run(_cmd(*args, "--resume"), capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    seeds = [r[0] for r in sqlite3.connect(db).execute("SELECT seed FROM runs ORDER BY seed")]
    assert seeds == list(range(n))  # none lost, none doubled
    rows = json.loads(out.stdout)["rows"]
    assert rows[0]["runs"] == n


def test_json_output_is_one_object(tmp_path):
    out = subprocess.run(_cmd("2d-sparse", "2d-dense", "--planners", "test-toy", "--runs", "3", "--jobs", "1",
                              "--format", "json"), capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    obj = json.loads(out.stdout)  # the whole of stdout is one JSON object
    assert list(obj) == ["rows"] and len(obj["rows"]) == 2
    r = obj["rows"][0]
    for k in ("world", "planner", "runs", "success_rate", "success_ci_low", "success_ci_high", "length_mean",
              "length_median", "length_std", "gap_median_pct", "nodes_mean", "raw_nodes_mean", "time_median_s",
              "time_mean_s", "evaluations_mean"):
        assert k in r
    assert out.stderr == ""  # not a TTY: no progress bar


def test_cli_errors_are_one_line():
    out = subprocess.run(_cmd("2d-sparse", "--planners", "test-toyy", "--runs", "1"), capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 2 and "did you mean 'test-toy'" in out.stderr


@pytest.mark.parametrize("processes", [False, True])
def test_dask_equals_local(processes):
    distributed = pytest.importorskip("dask.distributed")
    local = run_campaign(["2d-sparse"], ["test-toy"], runs=4, seed=11, jobs=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=processes,
                                  dashboard_address=None) as cluster:
        remote = run_campaign(["2d-sparse"], ["test-toy"], runs=4, seed=11, executor="dask",
                              scheduler=cluster.scheduler_address)
    assert _comparable(remote.rows()) == _comparable(local.rows())
