"""Command-line robustness (issue 11): outputs checked before any work, parents created the same way
everywhere, memory independent of the iteration budget, the numba compile notice and timing."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

from armplan import _io, _jit, planners
from armplan.errors import InputError
from armplan.problem import PointProblem
from armplan.world import load_world
from cli_helpers import one_error_line, run_cli


@pytest.fixture
def no_planning(monkeypatch):
    """Fail the test if a command gets as far as loading a world (the output check must come first)."""
    import armplan.world

    def boom(*a, **k):
        raise AssertionError("the world was loaded before the output path was checked")

    monkeypatch.setattr(armplan.world, "load_world", boom)


def unwritable_paths(tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    yield "under a file", str(f / "plot.png"), "is a file, not a folder"
    yield "a folder", str(tmp_path), "is a folder, not a file"
    yield "in /proc", "/proc/armplan-no-such/plot.png", "cannot write"
    yield "empty", "", "the path is empty"


def test_plot_path_is_checked_before_planning(tmp_path, capsys, no_planning):
    for label, path, why in unwritable_paths(tmp_path):
        code, out, err = run_cli(capsys, "plan", "2d-dense", "--plot", path)
        line = one_error_line(err)
        assert code == 2 and line.startswith("armplan: error: --plot: ") and why in line, label
        assert out == ""


def test_export_output_is_checked_first(tmp_path, capsys):
    for label, path, why in unwritable_paths(tmp_path):
        code, _, err = run_cli(capsys, "export", str(tmp_path / "missing.json"), "--format", "csv", "-o", path)
        line = one_error_line(err)
        assert code == 2 and "-o/--output: " in line and why in line, label


def test_bench_outputs_are_checked_before_any_run(tmp_path, capsys, monkeypatch):
    import armplan.bench.campaign as C

    monkeypatch.setattr(C, "run_campaign", lambda *a, **k: pytest.fail("the campaign started"))
    f = tmp_path / "file"
    f.write_text("x")
    for opt, path, why in (("--plot", str(f), "exists and is not a folder"),
                           ("--store", str(f / "runs.sqlite"), "is a file, not a folder"),
                           ("--store", str(tmp_path), "is a folder")):
        code, _, err = run_cli(capsys, "bench", "2d-sparse", "--planners", "rrt", "--runs", "1", opt, path)
        assert code == 2 and f"{opt}: " in one_error_line(err) and why in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder(tmp_path, capsys):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        code, _, err = run_cli(capsys, "plan", "2d-sparse", "--planner", "rrt", "--plot", str(d / "p.png"))
        assert code == 2 and "--plot: cannot write" in one_error_line(err)
    finally:
        d.chmod(0o700)


def test_parent_folders_are_created_everywhere(tmp_path, capsys):
    png = tmp_path / "a" / "b" / "plan.png"
    code, out, err = run_cli(capsys, "plan", "2d-sparse", "--planner", "rrt", "--plot", str(png))
    assert code == 0 and png.stat().st_size > 0, err
    # the library writers use the same rule
    from armplan.viz.world import plot_paths

    w = load_world("2d-sparse")
    assert plot_paths(w, {}, tmp_path / "c" / "d" / "w.png").exists()
    assert _io.prepare_output(tmp_path / "e" / "f", "dir", directory=True).is_dir()


def test_prepare_output_keeps_existing_files(tmp_path):
    p = tmp_path / "keep.txt"
    p.write_text("data")
    assert _io.prepare_output(p, "-o") == p and p.read_text() == "data"
    q = tmp_path / "new.txt"
    _io.prepare_output(q, "-o")
    assert not q.exists()  # the check leaves nothing behind
    with pytest.raises(InputError, match="^-o: "):
        _io.prepare_output(tmp_path, "-o")


# ----------------------------------------------------------------------------------------------
# memory must not grow with the iteration budget


@pytest.mark.parametrize("name", ["ccavoa", "avoa"])
def test_huge_iteration_budget_allocates_nothing_extra(name):
    prob = PointProblem(load_world("2d-dense"))
    small = planners.get(name, iterations=10, population=10)
    small.solve(prob, rng=0, time_limit_s=0.2)  # imports and compiles outside the measurement

    def peak(iterations: int) -> int:
        p = planners.get(name, iterations=iterations, population=10)
        tracemalloc.start()
        try:
            p.solve(prob, rng=0, time_limit_s=0.2)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    ref, huge = peak(1000), peak(100_000_000)
    # 1e8 iterations used to allocate 3.3 GB before the first one; now the same as 1000, give or take
    assert huge < ref + 20 * 2**20, (ref, huge)


def test_iterations_cli_bounded(capsys):
    tracemalloc.start()
    try:
        code, out, err = run_cli(capsys, "plan", "2d-dense", "--iterations", "100000000", "--time-limit", "0.2",
                                 "--json")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert code in (0, 1) and json.loads(out)["iterations"] < 100_000_000, err
    assert peak < 200 * 2**20


# ----------------------------------------------------------------------------------------------
# numba compilation: said on stderr, not counted in time_s


def test_elapsed_leaves_out_compile_seconds(monkeypatch):
    t0 = _jit.start_clock()
    base = _jit.compile_seconds()
    monkeypatch.setattr(_jit, "compile_seconds", lambda: base + 1000.0)  # as if a 1000 s compile happened
    t, comp = _jit.elapsed(t0)
    assert comp == pytest.approx(1000.0) and t == 0.0
    t_plain, comp_plain = _jit.elapsed(float(t0))  # a plain float: no correction
    assert comp_plain == 0.0 and t_plain >= 0.0


@pytest.mark.slow
def test_first_run_after_install_says_it_compiles_and_does_not_count_it(tmp_path):
    """A fresh numba cache is what a first run after install sees (slow: compiles every kernel)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    code = ("import json, sys, time; from armplan import planners; from armplan.problem import PointProblem;"
            "from armplan import _jit; _jit.enable_notice();"
            "p = PointProblem('2d-sparse'); t = time.perf_counter(); c = _jit.compile_seconds();"
            "r = planners.get('ccavoa', iterations=5, population=4).solve(p, rng=0, time_limit_s=600);"
            "wall = time.perf_counter() - t;"
            "print(json.dumps({'time_s': r.time_s, 'compile_s': _jit.compile_seconds() - c, 'wall': wall,"
            " 'iterations': r.iterations}))")
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=900)
    assert first.returncode == 0, first.stderr
    assert first.stderr.splitlines() == [_jit.NOTICE]
    f = json.loads(first.stdout)
    # every second of compilation happened during the call, none of it is in time_s
    assert f["compile_s"] > 0 and f["time_s"] <= f["wall"] - f["compile_s"] + 1e-3 and f["iterations"] == 5
    second = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=900)
    s = json.loads(second.stdout)
    assert second.stderr == "" and s["compile_s"] == 0.0  # cached: nothing compiled, nothing said


def test_one_compile_notice_for_every_kernel_family(monkeypatch, capsys):
    """Several compilations in one process (point, arm, trajectory kernels) say so once, through ``_jit``;
    library code (e.g. building an ArmProblem) prints nothing itself."""
    import io

    import numba

    from armplan.problems import ArmProblem

    ArmProblem("arm-seed")
    assert capsys.readouterr().err == ""
    monkeypatch.setitem(_jit._state, "noticed", False)
    stream = io.StringIO()
    _jit.enable_notice(stream)
    try:
        for k in range(3):  # three fresh (uncached) kernels: three compilations
            numba.njit(lambda x, k=k: x + k)(1.0)
    finally:
        _jit.disable_notice()
    assert stream.getvalue().splitlines() == [_jit.NOTICE]


def test_compilation_happens_before_the_clock(monkeypatch):
    """The problem's and the planner's kernels are warmed up before ``solve`` starts timing."""
    calls = []
    prob = PointProblem(load_world("2d-sparse"))
    real = _jit.start_clock

    def clock():
        calls.append(("clock", set(_jit._warm)))
        return real()

    monkeypatch.setattr(_jit, "start_clock", clock)
    monkeypatch.setattr(_jit, "_warm", set())
    planners.get("ccavoa", iterations=3, population=4).solve(prob, rng=0)
    [(_, warmed)] = calls
    kinds = {k[0] for k in warmed}
    assert kinds == {"problem", "planner"}


# argparse usage errors: one line naming the option, exit 2 (argparse itself prints usage + error)
@pytest.mark.parametrize("argv,field", [
    (["plan", "2d-dense", "--seed", "x"], "--seed: invalid int value: 'x'"),
    (["plan"], "the following arguments are required: world"),
    (["plan", "2d-dense", "--iterations"], "--iterations: expected one argument"),
    (["plan", "2d-dense", "--bogus", "3"], "unrecognized arguments: --bogus 3"),
    (["plna"], "command: invalid choice: 'plna'"),
    (["export", "p.json", "--format", "xls", "-o", "a.ls"], "--format: invalid choice: 'xls'"),
    (["export", "p.json", "--format", "ls", "-o"], "--output: expected one argument"),
    (["bench", "2d-dense", "--runs", "x"], "--runs: invalid int value: 'x'"),
    (["plan", "2d-dense", "--time-limit", "a\nb"], "--time-limit: invalid float value: 'a\\nb'"),
])
def test_usage_errors_are_one_line_naming_the_option(capsys, argv, field):
    code, out, err = run_cli(capsys, *argv)
    line = one_error_line(err)
    assert code == 2 and out == "" and line.startswith(f"armplan: error: {field}") and "--help')" in line, line


def test_bench_entry_point_usage_error_is_one_line(capsys):
    from armplan.bench.cli import main as bench_main

    assert bench_main(["--runs", "x"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == ["armplan bench: error: --runs: invalid int value: 'x' (see 'armplan bench --help')"]


def test_help_still_prints_usage(capsys):
    with pytest.raises(SystemExit) as e:
        run_cli(capsys, "plan", "--help")
    assert e.value.code == 0 and capsys.readouterr().out.startswith("usage: armplan plan")


# mealpy's own limits: declared in our ranges (one line naming our field), our budget kept by us
@pytest.mark.parametrize("argv,msg", [
    (["--iterations", "100001"], "iterations: must be an integer in [2, 100000], got 100001"),
    (["--population", "3"], "population: must be an integer in [5, 10000], got 3"),
    (["--set", "max_evaluations=5"], "max_evaluations: must be an integer in [10, 1e+09] or null, got 5"),
])
def test_mealpy_limits_are_one_line_errors(capsys, argv, msg):
    pytest.importorskip("mealpy")
    code, out, err = run_cli(capsys, "plan", "2d-dense", "--planner", "mealpy:OriginalGWO", *argv)
    assert code == 2 and one_error_line(err) == f"armplan: error: {msg}"


def test_mealpy_keeps_a_time_budget_under_its_floor():
    """mealpy's max_time refuses budgets < 0.1 s and is checked once per epoch; ours stops at the first
    evaluation past the deadline, with the best of the completed epochs."""
    pytest.importorskip("mealpy")
    prob = PointProblem(load_world("2d-sparse"))
    pl = planners.get("mealpy:OriginalGWO", population=10)
    pl.with_params(iterations=2).solve(prob, rng=0)  # compile outside the budget
    for budget in (0.02, 0.2):
        r = pl.solve(prob, rng=0, time_limit_s=budget)
        assert r.status.value in ("exact", "budget-exhausted"), r.message
        # the slack is the conformance suite's (a loaded machine); what matters: not refused, not 500 epochs
        assert r.extras["stop"] == "budget" and r.time_s < budget + 1.0, (budget, r.time_s)
        assert r.iterations < 500 and (not r.success or prob.validate(r.path).valid)


# tree planners: memory follows the nodes added, not max_nodes (np.full of 1e8 parents was 0.8 GB)
@pytest.mark.parametrize("name,world", [("rrt", "2d-dense"), ("rrt_connect_joint", "arm-seed")])
def test_tree_memory_does_not_grow_with_max_nodes(name, world):
    from armplan.problems import make_problem

    prob = make_problem(world)
    planners.get(name, max_nodes=1000).solve(prob, rng=0)  # imports and compiles outside the measurement

    def peak(max_nodes: int) -> tuple[int, str]:
        tracemalloc.start()
        try:
            r = planners.get(name, max_nodes=max_nodes, max_iterations=2000).solve(prob, rng=0)
            return tracemalloc.get_traced_memory()[1], r.status.value
        finally:
            tracemalloc.stop()

    (ref, s_ref), (huge, s_huge) = peak(1000), peak(100_000_000)
    # before: 2.3 GB (rrt, 2-D) and 10.7 GB (rrt_connect_joint) traced at 1e8; now both as at 1000
    assert s_ref == s_huge and huge < ref + 4 * 2**20, (ref, huge)


def test_growing_tree_capacity_and_limit():
    from armplan.planners._tree import INITIAL_CAPACITY, Tree

    t = Tree(np.zeros(2), limit=3 * INITIAL_CAPACITY)
    for k in range(1, 3 * INITIAL_CAPACITY):
        assert t.add(np.array([k, -k], float), k - 1) == k
        assert len(t.nodes) <= max(INITIAL_CAPACITY, 2 * len(t))  # at most twice what is used
    assert t.full and len(t.nodes) == 3 * INITIAL_CAPACITY  # the limit caps the last doubling
    with pytest.raises(IndexError):
        t.add(np.ones(2), 0)
    path = t.path_to(5)
    np.testing.assert_array_equal(path, [[k, -k] for k in range(6)])
    small = Tree(np.ones(3), limit=2)
    assert len(small.nodes) == 2 and small.add(np.zeros(3), 0) == 1 and small.full
