"""One backend convention: a numpy reference and a numba implementation of the same signatures
behind one dispatch, raw terms from the fused kernels, the weights applied by the problem alone."""
from __future__ import annotations

import inspect
import json
import pathlib

import numpy as np
import pytest

import armplan
import armplan.backend as B
from armplan import geometry as geo
from armplan.geometry import dispatch, distance
from armplan.problems import PointProblem

numba_only = pytest.mark.skipif(not B.NUMBA_AVAILABLE, reason="numba not importable")


def _same_signature(f, g) -> bool:
    return list(inspect.signature(f).parameters) == list(inspect.signature(g).parameters)


@numba_only
def test_geometry_implementations_have_the_same_signatures():
    from armplan.geometry import fast

    assert dispatch.implementation("numpy") is distance and dispatch.implementation("auto") is fast
    for name in ("path_costs", "push_out_points"):
        assert _same_signature(getattr(distance, name), getattr(fast, name)), name


def test_no_dispatch_inside_the_reference_and_no_id_caches():
    src = pathlib.Path(geo.__file__).parent
    assert "resolve(" not in (src / "distance.py").read_text() and "import fast" not in (src / "distance.py").read_text()
    for f in ("distance.py", "fast.py", "obstacles.py", "dispatch.py"):
        assert "id(" not in (src / f).read_text(), f
    obs = armplan.load_world("2d-dense").obstacles
    assert obs.kernel_arrays is obs.kernel_arrays  # built once, kept on the immutable object
    assert all(a.flags.writeable and a.flags.c_contiguous for a in obs.kernel_arrays)


def test_the_fitness_formula_is_written_once():
    src = pathlib.Path(geo.__file__).parent / "fast.py"
    text = src.read_text()
    assert "alpha" not in text and "beta" not in text and "big_m" not in text


@numba_only
@pytest.mark.parametrize("world", ["2d-dense", "3d-moderate"])
@pytest.mark.parametrize("penalty", ["graded", "binary"])
def test_fused_raw_terms_and_weights(world, penalty):
    from armplan.geometry import fast

    prob = PointProblem(world, penalty=penalty, alpha=1.5, big_m=3.0)
    k, d = 7, prob.dim
    rng = np.random.default_rng(5)
    X = rng.uniform(np.tile(prob.lower, k), np.tile(prob.upper, k), size=(40, k * d))
    lo, hi = np.array(prob.lower, float), np.array(prob.upper, float)
    length, pen, ncol, oob = fast.fused_costs(X.copy(), k, np.array(prob.start, float), np.array(prob.goal, float),
                                              prob.obstacles, lo, hi, False, 3, geo.PUSH_MARGIN)
    ref_len, ref_pen, ref_ncol = geo.path_costs(prob.decode(X, k), prob.obstacles, backend="numpy")
    np.testing.assert_allclose(length, ref_len, rtol=1e-12)
    np.testing.assert_allclose(pen, ref_pen, rtol=1e-9, atol=1e-12)
    assert (ncol == ref_ncol).all() and not oob.any()
    # the population objective is the problem's weigh() of those terms, bit for bit
    f = prob.population_objective(k, repair=False)(X.copy())
    assert np.array_equal(f, prob.weigh(prob._costs(length, pen, ncol, oob)))
    np.testing.assert_allclose(f, PointProblem(world, penalty=penalty, alpha=1.5, big_m=3.0, backend="numpy")
                               .fitness(prob.decode(X, k)), rtol=1e-9)


def test_explicit_numba_without_numba_is_an_error(monkeypatch):
    monkeypatch.setattr(B, "NUMBA_AVAILABLE", False)
    with pytest.raises(armplan.errors.InputError, match="^backend: 'numba' was asked for"):
        geo.path_costs(np.zeros((1, 2, 2)), armplan.load_world("2d-dense").obstacles, backend="numba")
    from armplan.robot import dynamics
    from armplan.trajectory import quintic

    assert dispatch.implementation("auto") is distance  # auto falls back to the reference
    with pytest.raises(armplan.errors.InputError, match="numba"):
        quintic.sample_batch(np.ones((1, 1)), np.zeros((1, 1, 6, 6)), 3, backend="numba")
    assert "resolve(backend)" in inspect.getsource(dynamics)  # no silent numpy fallback in dynamics


@numba_only
def test_avoa_operators_have_the_same_signatures():
    from armplan.planners import _avoa_ops

    ref, nb = _avoa_ops.implementation("numpy"), _avoa_ops.implementation("numba")
    assert _avoa_ops.implementation("auto") is nb and ref is not nb
    for name in _avoa_ops.Ops._fields:
        assert _same_signature(getattr(ref, name), getattr(nb, name)), name


def test_planners_do_not_branch_on_the_backend():
    src = pathlib.Path(armplan.__file__).parent / "planners"
    for f in ("avoa.py", "ccavoa.py"):
        code = (src / f).read_text()
        assert "r.numba" not in code and "_K." not in code and "import _avoa_kernels" not in code, f
        assert "if resolve(" not in code, f


@numba_only
@pytest.mark.parametrize("penalty", ["graded", "binary"])
def test_fused_loop_applies_the_problems_weights(penalty, monkeypatch):
    """The compiled loop weighs the raw terms with the problem's own formula: same numbers as the
    reference loop (which calls Problem.weigh) for weights other than the defaults."""
    from armplan.planners.avoa import AVOA
    from armplan.planners.base import PopulationPlanner

    prob = PointProblem("2d-dense", penalty=penalty, alpha=1.5, beta=40.0, big_m=3.0)
    pl = armplan.planners.get("ccavoa", iterations=40, init="chaotic")
    a = pl.solve(prob, rng=3)
    monkeypatch.setattr(AVOA, "_iterate", PopulationPlanner._iterate)
    b = pl.solve(prob, rng=3)
    assert np.array_equal(a.history, b.history) and a.extras["best_fitness"] == b.extras["best_fitness"]
    assert a.length == b.length


def test_kernels_never_start_a_thread_pool_and_workers_run_one_thread():
    """The threading policy, observed: after arm and point plans numba's pool was never started (every kernel
    serial); a campaign worker runs with numba and OpenBLAS at one thread (fresh processes, so that nothing
    else in the test session has touched the pools)."""
    import subprocess
    import sys

    code = ("import json, numpy as np\n"
            "from armplan import planners\n"
            "from armplan.problems import make_problem\n"
            "from armplan.backend import thread_report\n"
            "planners.get('rrt_connect_joint').solve(make_problem('arm-seed'), 0)\n"
            "planners.get('ccavoa', iterations=3).solve(make_problem('2d-dense'), 0)\n"
            "before = thread_report()\n"
            "from concurrent.futures import ProcessPoolExecutor\n"
            "import os\n"
            "from armplan.bench.campaign import _worker_init\n"
            "with ProcessPoolExecutor(1, initializer=_worker_init, initargs=(os.getpid(),)) as ex:\n"
            "    worker = ex.submit(thread_report).result()\n"
            "print(json.dumps([before, worker]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, check=True)
    before, worker = json.loads(out.stdout.strip().splitlines()[-1])
    assert before["numba_pool"] == "not started" and worker["numba_pool"] == "not started"
    assert worker["numba_threads"] == 1 and worker["blas_threads"] and set(worker["blas_threads"]) == {1}
