"""path_costs: numba and numpy backends agree; the numbers are the per-segment functions summed."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.geometry import (
    Obstacles,
    path_costs,
    segment_penetration,
    segments_collide,
)
from armplan.world import load_world

from ._helpers import SIZE, random_obstacles


def _population(rng, P, M, d, lo=0.0, hi=50.0):
    paths = rng.uniform(lo, hi, (P, M, d))
    # mix in short segments, as a converging population has
    near = rng.random(P) < 0.5
    paths[near] = paths[near][:, :1] + np.cumsum(rng.normal(0, 1.0, (near.sum(), M, d)), axis=1)
    return paths


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("ns, nb", [(14, 0), (0, 6), (5, 5), (0, 0)])
def test_backends_agree(d, ns, nb):
    rng = np.random.default_rng(100 * d + ns + nb)
    for _ in range(3 * SIZE):
        obs = random_obstacles(rng, d, ns, nb)
        paths = _population(rng, 30, 12, d)
        ln, pn, cn = path_costs(paths, obs, backend="numba")
        lp, pp, cp = path_costs(paths, obs, backend="numpy")
        assert cn.dtype == np.int64 and cp.dtype == np.int64
        assert ln.shape == pn.shape == cn.shape == (30,)
        np.testing.assert_allclose(ln, lp, rtol=1e-12)
        np.testing.assert_allclose(pn, pp, rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(cn, cp)


@pytest.mark.parametrize("backend", ["numba", "numpy", "auto"])
def test_matches_per_segment_functions(backend):
    rng = np.random.default_rng(5)
    obs = random_obstacles(rng, 2, 6, 3)
    paths = _population(rng, 8, 7, 2)
    length, pen, ncol = path_costs(paths, obs, backend=backend)
    for i, p in enumerate(paths):
        a, b = p[:-1], p[1:]
        assert length[i] == pytest.approx(np.linalg.norm(b - a, axis=1).sum(), rel=1e-12)
        assert pen[i] == pytest.approx(segment_penetration(a, b, obs).sum(), rel=1e-10, abs=1e-12)
        assert ncol[i] == segments_collide(a, b, obs).sum()


def test_dense_world_straight_line():
    w = load_world("2d-dense")
    line = np.linspace(w.start, w.goal, 5)[None]
    for backend in ("numba", "numpy"):
        length, pen, ncol = path_costs(line, w.obstacles, backend=backend)
        assert length[0] == pytest.approx(50 * np.sqrt(2))
        assert pen[0] > 0 and ncol[0] >= 1


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_non_finite_paths_rank_last(backend):
    w = load_world("2d-dense")
    paths = np.tile(np.linspace(w.start, w.goal, 6), (3, 1, 1))
    paths[1, 2, 0] = np.nan
    paths[2, 4, 1] = np.inf
    length, pen, ncol = path_costs(paths, w.obstacles, backend=backend)
    assert np.isfinite(length[0]) and np.isfinite(pen[0])
    assert length[1] == np.inf and pen[1] == np.inf and length[2] == np.inf and pen[2] == np.inf
    assert ncol[1] >= 2 and ncol[2] >= 2  # both segments touching the bad point count


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_degenerate_sizes(backend):
    obs = Obstacles.empty(2)
    for shape in [(0, 5, 2), (3, 1, 2), (3, 0, 2)]:
        length, pen, ncol = path_costs(np.zeros(shape), obs, backend=backend)
        assert length.shape == (shape[0],) and not length.any() and not pen.any() and not ncol.any()
    same = np.zeros((2, 4, 2))  # zero-length segments
    assert path_costs(same, obs, backend=backend)[0].tolist() == [0.0, 0.0]


def test_bad_arguments():
    obs = Obstacles.empty(2)
    with pytest.raises(InputError, match="paths"):
        path_costs(np.zeros((3, 4, 3)), obs)
    with pytest.raises(InputError, match="paths"):
        path_costs(np.zeros((4, 2)), obs)
    with pytest.raises(InputError, match="backend"):
        path_costs(np.zeros((1, 4, 2)), obs, backend="cuda")
    with pytest.raises(InputError, match="obs"):
        path_costs(np.zeros((1, 4, 2)), None)


def test_non_contiguous_input():
    rng = np.random.default_rng(2)
    obs = random_obstacles(rng, 2, 5, 2)
    big = _population(rng, 20, 30, 2)
    view = big[::2, ::3]
    a = path_costs(view, obs, backend="numba")
    b = path_costs(np.ascontiguousarray(view), obs, backend="numpy")
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-10)


def test_read_only_input():
    rng = np.random.default_rng(9)
    obs = random_obstacles(rng, 3, 4, 2)
    paths = _population(rng, 5, 6, 3)
    want = path_costs(paths, obs, backend="numba")
    paths.setflags(write=False)
    for x, y in zip(path_costs(paths, obs, backend="numba"), want):
        np.testing.assert_array_equal(x, y)
