import numpy as np
import pytest

import armplan
from armplan import planners
from armplan.errors import UnknownNameError
from armplan.optimum import shortest_path_length


def test_ompl_planner_valid_path_on_2d_sparse():
    pytest.importorskip("ompl")
    assert "ompl:RRTConnect" in planners.names() and "ompl:BITstar" in planners.names()
    prob = armplan.make_problem("2d-sparse")
    # the first exact solution, not a wall-time budget: the check must not depend on the machine's load
    res = planners.get("ompl:RRTstar", time_limit_s=60.0, stop_at_solution=True).solve(prob, rng=0)
    assert res.success and prob.validate(res.path).valid
    assert res.length >= shortest_path_length("2d-sparse") - 1e-9
    assert res.raw_nodes >= res.nodes >= 2
    assert res.time_s < 60.0
    with pytest.raises(UnknownNameError, match="did you mean 'ompl:RRTstar'"):
        planners.get("ompl:RRTstr")


def test_mealpy_wrapper_tiny_budget():
    pytest.importorskip("mealpy")
    prob = armplan.make_problem("2d-sparse")
    pl = planners.get("mealpy:OriginalGWO", population=10, iterations=15)
    a, b = pl.solve(prob, rng=3), pl.solve(prob, rng=3)
    assert a.evaluations == b.evaluations and a.iterations == 15
    assert (a.length == b.length) or (np.isinf(a.length) and np.isinf(b.length))  # seeded
    assert a.evaluations >= 10 * 15
    assert len(a.history) == 15 and np.all(np.diff(a.history) <= 1e-12)  # best-so-far
    if a.success:
        assert prob.validate(a.path).valid
    assert "p1" in planners.get("mealpy:OriginalAVOA").params
    with pytest.raises(UnknownNameError, match="did you mean 'mealpy:OriginalGWO'"):
        planners.get("mealpy:OriginalGWOO")


@pytest.mark.parametrize("world", ["2d-sparse", "2d-dense"])
def test_memetic_close_to_optimum(world):
    prob = armplan.make_problem(world)
    opt = shortest_path_length(world)
    res = planners.get("memetic").solve(prob, rng=1, time_limit_s=0.3)
    assert res.success and prob.validate(res.path).valid
    assert opt - 1e-9 <= res.length <= opt * 1.005
