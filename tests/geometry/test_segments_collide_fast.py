"""The compiled free-space predicates (``dispatch.segments_collide`` / ``points_collide`` with
``backend="numba"``) give exactly the booleans of the numpy reference, including segments and
points within a few ulps of a surface (where the tolerance decides)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, strategies as st

from armplan.geometry import dispatch, points_collide, segments_collide

from ._helpers import SIZE, obstacles, random_obstacles


def _grazing(rng: np.random.Generator, obs, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Segments whose closest point to a sphere or a box face lies within ~1e-12 relative of it."""
    d = obs.dim
    a, b = [], []
    for _ in range(n):
        if obs.n_spheres and (not obs.n_boxes or rng.random() < 0.5):
            s = rng.integers(obs.n_spheres)
            nrm = rng.normal(size=d)
            nrm /= np.linalg.norm(nrm)
            tan = rng.normal(size=d)
            tan -= tan.dot(nrm) * nrm
            tan /= np.linalg.norm(tan)
            r = obs.sphere_radii[s] * (1 + rng.choice([-1, 1]) * 10.0 ** rng.uniform(-16, -10))
            p = obs.sphere_centers[s] + r * nrm
        else:
            k = rng.integers(obs.n_boxes)
            ax = rng.integers(d)
            p = obs.box_centers[k] + rng.uniform(-1, 1, d) * obs.box_half[k]
            p[ax] = obs.box_centers[k, ax] + rng.choice([-1, 1]) * obs.box_half[k, ax] * \
                (1 + rng.choice([-1, 1]) * 10.0 ** rng.uniform(-16, -10))
            tan = np.zeros(d)
            tan[(ax + 1) % d] = 1.0
        L = rng.uniform(0.0, 5.0)
        a.append(p - L * rng.random() * tan)
        b.append(p + L * rng.random() * tan)
    return np.array(a), np.array(b)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("ns, nb", [(14, 0), (0, 9), (40, 30), (0, 0)])
def test_random_and_grazing_segments_agree(d, ns, nb):
    rng = np.random.default_rng(10 * d + ns + nb)
    for _ in range(3 * SIZE):
        obs = random_obstacles(rng, d, ns, nb)
        a = rng.uniform(0, 50, (300, d))
        b = np.where(rng.random((300, 1)) < 0.5, a + rng.normal(0, 2.0, (300, d)), rng.uniform(0, 50, (300, d)))
        b[:20] = a[:20]  # degenerate segments are point tests
        if ns or nb:
            ga, gb = _grazing(rng, obs, 300)
            a, b = np.concatenate([a, ga]), np.concatenate([b, gb])
        ref = segments_collide(a, b, obs)
        np.testing.assert_array_equal(dispatch.segments_collide(a, b, obs, backend="numba"), ref)
        np.testing.assert_array_equal(dispatch.segments_collide(a, b, obs, backend="numpy"), ref)
        np.testing.assert_array_equal(dispatch.points_collide(a, obs, backend="numba"), points_collide(a, obs))
        if ns or nb:
            assert 0 < ref.sum() < len(ref)  # both answers occur


@given(st.lists(st.floats(-3, 3, allow_nan=False), min_size=6, max_size=6),
       st.floats(0.1, 2.0), st.floats(-1e-11, 1e-11))
def test_tangent_segments_agree(coords, r, eps):
    """A segment tangent to a circle (and to a box face) up to a relative ``eps``."""
    obs = obstacles(2, spheres=[((coords[0], coords[1]), r)], boxes=[((coords[2], coords[3]), (r, 0.5 * r))])
    y = coords[1] + r * (1 + eps)
    yb = coords[3] + 0.5 * r * (1 + eps)
    a = np.array([[coords[0] - 1.0, y], [coords[2] + coords[4], yb], [coords[0], y]])
    b = np.array([[coords[0] + 1.0 + coords[5], y], [coords[2] - 3.0, yb], [coords[0], y]])
    np.testing.assert_array_equal(dispatch.segments_collide(a, b, obs, backend="numba"), segments_collide(a, b, obs))


def test_non_finite_input_goes_to_the_reference_rules():
    obs = obstacles(2, spheres=[((0.0, 0.0), 1.0)])
    with pytest.raises(Exception) as e:
        dispatch.segments_collide(np.array([[np.nan, 0.0]]), np.array([[1.0, 1.0]]), obs, backend="numba")
    with pytest.raises(type(e.value)):
        segments_collide(np.array([[np.nan, 0.0]]), np.array([[1.0, 1.0]]), obs)
