"""validate_path, dense_check, push_out, input errors; the bundled point worlds."""
from __future__ import annotations

import numpy as np
import pytest

from armplan.errors import InputError
from armplan.geometry import (
    PathCheck,
    dense_check,
    points_collide,
    push_out,
    segment_clearance,
    segments_collide,
    validate_path,
)
from armplan.world import load_world

from ._helpers import obstacles

POINT_WORLDS = ["2d-sparse", "2d-dense", "3d-moderate"]


def test_straight_line_in_dense_world_collides():
    w = load_world("2d-dense")
    chk = validate_path(np.stack([w.start, w.goal]), w.lower, w.upper, w.obstacles)
    assert isinstance(chk, PathCheck) and not chk and chk.segment == 0
    assert chk.reason.startswith("segment 0 (from (0, 0) to (50, 50)) enters obstacle sphere 0 "
                                 "(center (8, 6), radius 3)")
    assert "\n" not in chk.reason
    assert not dense_check(np.stack([w.start, w.goal]), w.lower, w.upper, w.obstacles, 0.05)


@pytest.mark.parametrize("name", POINT_WORLDS)
def test_worlds_straight_line_agrees_with_dense(name):
    w = load_world(name)
    path = np.linspace(w.start, w.goal, 7)
    chk = validate_path(path, w.lower, w.upper, w.obstacles)
    dense = dense_check(path, w.lower, w.upper, w.obstacles, 0.01)
    if chk.valid:
        assert dense
    if not dense:
        assert not chk.valid


@pytest.mark.parametrize("name", POINT_WORLDS)
def test_worlds_detour_through_free_corner(name):
    """Along the lower bound then up the far side: check validate and dense agree."""
    w = load_world(name)
    corner = w.start.copy()
    corner[0] = w.goal[0]
    path = np.stack([w.start, corner, w.goal])
    chk = validate_path(path, w.lower, w.upper, w.obstacles)
    if chk.valid:
        assert dense_check(path, w.lower, w.upper, w.obstacles, 0.01)


def test_valid_path_and_segment_index():
    obs = obstacles(2, spheres=[((5.0, 5.0), 2.0)], boxes=[((5.0, 15.0), (1.0, 1.0))])
    lo, hi = np.zeros(2), np.full(2, 20.0)
    ok = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    assert validate_path(ok, lo, hi, obs) == PathCheck(True, "", None)
    assert bool(validate_path(ok, lo, hi, obs))
    bad = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 15.0], [0.0, 15.0]])
    chk = validate_path(bad, lo, hi, obs)
    assert chk.segment == 2
    assert chk.reason == ("segment 2 (from (10, 15) to (0, 15)) enters obstacle box 0 "
                          "(center (5, 15), size (2, 2)), penetration depth 1")


def test_contact_is_reported_as_within_tolerance():
    obs = obstacles(2, spheres=[((5.0, 0.0), 3.0)])
    chk = validate_path(np.array([[0.0, 3.0], [10.0, 3.0]]), [-10, -10], [20, 20], obs)
    assert not chk and "touches obstacle sphere 0" in chk.reason and "tolerance" in chk.reason


def test_out_of_bounds_and_nan_and_shape():
    obs = obstacles(2, spheres=[((5.0, 5.0), 1.0)])
    lo, hi = np.zeros(2), np.full(2, 10.0)
    chk = validate_path(np.array([[0.0, 0.0], [11.0, 0.0], [10.0, 10.0]]), lo, hi, obs)
    assert not chk and chk.segment == 0 and chk.reason == "point 1 (11, 0) is outside the bounds [(0, 0), (10, 10)]"
    chk = validate_path(np.array([[0.0, 0.0], [1.0, np.nan]]), lo, hi, obs)
    assert not chk and "NaN" in chk.reason and "point 1" in chk.reason
    chk = validate_path(np.zeros((3, 3)), lo, hi, obs)
    assert not chk and chk.reason == "path: must have shape (n, 2), got (3, 3)"
    assert not validate_path(np.zeros((0, 2)), lo, hi, obs)
    assert validate_path(np.array([[1.0, 1.0]]), lo, hi, obs)
    assert not validate_path(np.array([[5.0, 5.0]]), lo, hi, obs)
    # the first problem along the path wins: a collision before an out-of-bounds point
    chk = validate_path(np.array([[0.0, 5.0], [10.0, 5.0], [10.0, 11.0]]), lo, hi, obs)
    assert chk.segment == 0 and "enters obstacle sphere 0" in chk.reason
    with pytest.raises(InputError, match="lower"):
        validate_path(np.zeros((2, 2)), [0, 0, 0], hi, obs)


def test_input_errors_name_the_argument():
    obs = obstacles(2, spheres=[((5.0, 5.0), 1.0)])
    with pytest.raises(InputError, match="^b: must have the shape of a"):
        segments_collide(np.zeros((3, 2)), np.zeros((2, 2)), obs)
    with pytest.raises(InputError, match="^a: must have shape"):
        segment_clearance(np.zeros((3, 3)), np.zeros((3, 3)), obs)
    with pytest.raises(InputError, match="^a: contains NaN"):
        segments_collide(np.array([[np.nan, 0.0]]), np.zeros((1, 2)), obs)
    with pytest.raises(InputError, match="^p: "):
        points_collide(np.zeros(2), obs)
    with pytest.raises(InputError, match="^step: "):
        dense_check(np.zeros((2, 2)), [0, 0], [1, 1], obs, 0.0)
    with pytest.raises(InputError, match="^waypoints: "):
        push_out(np.zeros((2, 3, 3)), obs, [0, 0], [1, 1])


def test_dense_check_basics():
    obs = obstacles(2, spheres=[((5.0, 0.0), 3.0)], boxes=[((20.0, 0.0), (1.0, 1.0))])
    lo, hi = np.full(2, -30.0), np.full(2, 30.0)
    assert dense_check(np.array([[0.0, 3.0], [10.0, 3.0]]), lo, hi, obs, 0.01)       # tangent: plain free
    assert dense_check(np.array([[19.0, 1.0], [21.0, 1.0]]), lo, hi, obs, 0.01)      # on a face
    assert not dense_check(np.array([[0.0, 2.9], [10.0, 2.9]]), lo, hi, obs, 0.01)
    assert not dense_check(np.array([[18.0, 0.0], [22.0, 0.0]]), lo, hi, obs, 0.01)
    assert not dense_check(np.array([[0.0, 3.0], [40.0, 3.0]]), lo, hi, obs, 0.01)   # leaves bounds
    assert not dense_check(np.array([[0.0, np.nan]]), lo, hi, obs, 0.01)


def test_push_out_cases():
    obs = obstacles(2, spheres=[((5.0, 5.0), 2.0)], boxes=[((15.0, 5.0), (1.0, 2.0))])
    lo, hi = np.zeros(2), np.full(2, 20.0)
    w = np.array([[[5.0, 6.0], [5.0, 5.0], [15.5, 5.0], [14.8, 6.9], [1.0, 1.0], [15.0, 0.5]]])
    out = push_out(w, obs, lo, hi)
    assert out.shape == w.shape and out is not w and w[0, 0, 1] == 6.0  # input untouched
    assert out[0, 0] == pytest.approx([5.0, 7.0], abs=1e-7)          # radially
    assert out[0, 1] == pytest.approx([7.0, 5.0], abs=1e-7)          # from the centre: first axis
    assert out[0, 2] == pytest.approx([16.0, 5.0], abs=1e-7)         # nearest face is x = 16
    assert out[0, 3] == pytest.approx([14.8, 7.0], abs=1e-7)         # nearest face is y = 7
    assert out[0, 4].tolist() == [1.0, 1.0]                           # free: unchanged
    assert not points_collide(out[0, :4], obs).any()
    # clipped to the bounds afterwards
    obs2 = obstacles(2, spheres=[((0.5, 10.0), 2.0)])
    out2 = push_out(np.array([[[0.4, 10.0]]]), obs2, lo, hi)
    assert out2[0, 0, 0] == 0.0
