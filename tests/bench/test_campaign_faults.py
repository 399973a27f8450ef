"""Campaigns survive planners that do not apply, raise or kill their worker; workers die with the campaign."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

import faultyplanner  # noqa: F401  registers "test-faulty"
from armplan.bench import run_campaign
from armplan.bench.campaign import ERROR
from armplan.cli import main
from armplan.errors import ArmplanError

PY = sys.executable


def test_non_applicable_pairs_are_skipped_with_a_note(capsys):
    code = main(["bench", "2d-sparse", "--planners", "rrt,rrt_connect_joint", "--runs", "2", "--jobs", "1",
                 "--format", "csv"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "rrt_connect_joint" not in out and "2d-sparse" in out
    assert ("note: skipped (world '2d-sparse', planner 'rrt_connect_joint'): planner 'rrt_connect_joint': plans "
            "in joint space and needs an arm world") in err and "Traceback" not in err


def test_campaign_object_lists_skipped_pairs():
    camp = run_campaign(["2d-sparse"], ["rrt", "rrt_connect_joint"], runs=1, jobs=1)
    [(w, p, why)] = camp.skipped
    assert (w, p) == ("2d-sparse", "rrt_connect_joint") and "needs an arm world" in why
    assert {r["label"] for r in camp.rows()} == {"rrt"}


def test_nothing_applicable_is_one_line_exit_2(capsys):
    code = main(["bench", "2d-sparse", "--planners", "rrt_connect_joint", "--runs", "1", "--jobs", "1"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "planners: none applies to any of the worlds" in err


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_raising_planner_is_a_row_and_the_campaign_goes_on(jobs):
    camp = run_campaign(["2d-sparse", "2d-dense"], ["test-faulty", "rrt"], runs=3, jobs=jobs)
    rows = camp.rows()
    assert len(rows) == 12
    bad = [r for r in rows if r["status"] == ERROR]
    assert sorted((r["world"], r["seed"]) for r in bad) == [("2d-dense", 1), ("2d-sparse", 1)]
    assert all(r["label"] == "test-faulty" and not r["success"] and
               r["message"] == "ZeroDivisionError: division by zero" for r in bad)
    assert all(r["success"] for r in rows if r["label"] == "rrt")
    assert camp.errors() == bad
    summ = {(s["world"], s["planner"]): s for s in camp.summary()}
    assert summ[("2d-sparse", "test-faulty")]["runs"] == 3  # errors count as failed runs


def test_cli_notes_errors_and_exits_0(capsys):
    code = main(["bench", "2d-sparse", "--planners", "test-faulty", "--runs", "2", "--jobs", "1"])
    out, err = capsys.readouterr()
    assert code == 0 and "Traceback" not in err
    assert ("note: 1 run(s) of 'test-faulty' on '2d-sparse' failed with an error, counted as failures "
            "(seed 1: ZeroDivisionError: division by zero)") in err


def test_a_worker_that_dies_costs_only_its_own_run():
    camp = run_campaign(["2d-sparse"], [("die", "test-faulty", {"mode": "die", "bad_seed": 2}), "rrt"], runs=4,
                        jobs=2)
    rows = camp.rows()
    assert len(rows) == 8
    bad = [(r["label"], r["seed"]) for r in rows if r["status"] == ERROR]
    assert bad == [("die", 2)]
    assert "worker process died" in next(r["message"] for r in rows if r["status"] == ERROR)
    assert all(r["success"] for r in rows if r["label"] == "rrt")  # the runs in flight were retried


def test_bad_planner_parameters_still_fail_before_any_run():
    with pytest.raises(ArmplanError, match="unknown parameter"):
        run_campaign(["2d-sparse"], [("x", "rrt", {"no_such": 1})], runs=1, jobs=1)


# ----------------------------------------------------------------------------------------------
# SIGKILL of the campaign: the workers must not outlive it


def _children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d))
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a zombie has exited; only its parent's wait() remains


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_exit_when_the_campaign_is_killed():
    cmd = [PY, "-c", "import toyplanner, sys; from armplan.bench.cli import main; sys.exit(main())",
           "2d-sparse", "--planners", "test-toy", "--runs", "20", "--jobs", "2", "--quiet",
           "--set", "test-toy.sleep_s=30"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    workers: list[int] = []
    try:
        t0 = time.time()
        while time.time() - t0 < 120 and len(workers) < 2:
            time.sleep(0.2)
            assert proc.poll() is None, proc.stderr.read().decode()
            workers = [c for c in _children(proc.pid) if _alive(c)]
        assert len(workers) >= 2, "the campaign never started its workers"
        time.sleep(1.0)  # let them get into their 30 s runs
        proc.send_signal(signal.SIGKILL)  # the campaign only, not its process group
        proc.wait()
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.1)
        left = [w for w in workers if _alive(w)]
        assert not left, f"workers {left} outlived the campaign"
    finally:
        for w in workers:
            try:
                os.kill(w, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if proc.poll() is None:
            proc.kill()
