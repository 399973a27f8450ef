"""Hand-computed cases: tangency, contact at an end point, box faces, edges and corners, 2-D and 3-D.

Exact contact is reported as a collision: the predicates are conservative by
REL_TOL x scale (see armplan.geometry.distance); 1e-9 away either side decides cleanly.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from armplan.geometry import (
    Obstacles,
    dense_check,
    points_collide,
    points_in_bounds,
    segment_clearance,
    segment_penetration,
    segment_signed_distances,
    segments_collide,
)

from ._helpers import obstacles

EPS = 1e-9
CIRCLE = obstacles(2, spheres=[((5.0, 0.0), 3.0)])
SQUARE = obstacles(2, boxes=[((0.0, 0.0), (1.0, 1.0))])
BIG = (np.full(3, -100.0), np.full(3, 100.0))


def one(fn, a, b, obs):
    return fn(np.array([a], dtype=float), np.array([b], dtype=float), obs)[0]


def free(a, b, obs) -> bool:
    return not one(segments_collide, a, b, obs)


def dense_free(a, b, obs, step=1e-3) -> bool:
    d = obs.dim
    return dense_check(np.array([a, b], dtype=float), BIG[0][:d], BIG[1][:d], obs, step)


# -- circles -------------------------------------------------------------------------------------

def test_tangent_segment_is_contact():
    a, b = (0.0, 3.0), (10.0, 3.0)
    assert one(segment_clearance, a, b, CIRCLE) == 0.0
    assert one(segment_penetration, a, b, CIRCLE) == 0.0
    assert not free(a, b, CIRCLE)          # contact: conservative
    assert dense_free(a, b, CIRCLE)        # the plain definition allows it


@pytest.mark.parametrize("off, is_free", [(EPS, True), (-EPS, False)])
def test_tangent_offsets(off, is_free):
    a, b = (0.0, 3.0 + off), (10.0, 3.0 + off)
    assert free(a, b, CIRCLE) is is_free
    assert one(segment_clearance, a, b, CIRCLE) == pytest.approx(off, abs=1e-14)


def test_segment_ending_on_the_surface():
    assert one(segment_clearance, (5.0, 10.0), (5.0, 3.0), CIRCLE) == 0.0
    assert not free((5.0, 10.0), (5.0, 3.0), CIRCLE)
    assert free((5.0, 10.0), (5.0, 3.0 + EPS), CIRCLE)
    assert one(segment_penetration, (5.0, 10.0), (5.0, 2.9), CIRCLE) == pytest.approx(0.1)


def test_segment_through_the_centre():
    assert one(segment_penetration, (0.0, 0.0), (10.0, 0.0), CIRCLE) == pytest.approx(3.0)
    assert one(segment_clearance, (0.0, 0.0), (10.0, 0.0), CIRCLE) == pytest.approx(-3.0)
    assert not free((0.0, 0.0), (10.0, 0.0), CIRCLE)


def test_closest_point_is_an_end_point():
    # the line passes through the centre, the segment stops 1 short of the circle
    assert one(segment_clearance, (9.0, 0.0), (20.0, 0.0), CIRCLE) == pytest.approx(1.0)
    assert free((9.0, 0.0), (20.0, 0.0), CIRCLE)


@pytest.mark.parametrize("p, sd", [((5.0, 1.0), -2.0), ((5.0, 4.0), 1.0), ((5.0, 0.0), -3.0)])
def test_zero_length_segment(p, sd):
    assert one(segment_clearance, p, p, CIRCLE) == pytest.approx(sd)
    assert free(p, p, CIRCLE) is (sd > 0)
    assert points_collide(np.array([p]), CIRCLE)[0] is np.bool_(sd < 0)


# -- boxes, 2-D ----------------------------------------------------------------------------------

def test_sliding_along_a_face():
    assert one(segment_clearance, (-3.0, 1.0), (3.0, 1.0), SQUARE) == 0.0
    assert dense_free((-3.0, 1.0), (3.0, 1.0), SQUARE)
    assert not free((-3.0, 1.0), (3.0, 1.0), SQUARE)           # contact: conservative
    assert free((-3.0, 1.0 + EPS), (3.0, 1.0 + EPS), SQUARE)
    assert not free((-3.0, 1.0 - EPS), (3.0, 1.0 - EPS), SQUARE)


@pytest.mark.parametrize("off, is_free", [(0.0, False), (EPS, True), (-EPS, False)])
def test_grazing_a_corner(off, is_free):
    # the line x + y = 2 touches the corner (1, 1); shifting it by off along (1, 1)
    a, b = (0.0 + off, 2.0 + off), (2.0 + off, 0.0 + off)
    assert free(a, b, SQUARE) is is_free
    # outside: Euclidean distance to the corner; inside: the box SDF is max_k(|x_k| - h_k)
    want = off * math.sqrt(2) if off >= 0 else off
    assert one(segment_clearance, a, b, SQUARE) == pytest.approx(want, abs=1e-15)
    if off >= 0:
        assert dense_free(a, b, SQUARE)


@pytest.mark.parametrize("a, b, sd", [
    ((-3.0, 0.0), (3.0, 0.0), -1.0),       # through the centre
    ((-3.0, 0.5), (3.0, 0.5), -0.5),       # through, off centre
    ((-3.0, 0.0), (0.5, 0.0), -1.0),       # ends inside, passes the centre
    ((-3.0, 0.9), (0.8, 0.9), -0.1),       # ends inside near the top face
    ((0.2, 0.3), (0.2, 0.3), -0.7),        # a point inside
    ((2.0, 3.0), (3.0, 2.0), 1.5 * math.sqrt(2)),  # outside, closest to the corner, interior t
    ((-0.5, 3.0), (0.5, 3.0), 2.0),        # parallel to the top face
    ((2.0, 2.0), (2.0, 2.0), math.sqrt(2)),  # a point outside the corner
    ((3.0, -5.0), (3.0, 5.0), 2.0),        # crosses both slab lines of y, outside in x
])
def test_box_signed_distance(a, b, sd):
    assert one(segment_clearance, a, b, SQUARE) == pytest.approx(sd, abs=1e-14)
    assert one(segment_penetration, a, b, SQUARE) == pytest.approx(max(0.0, -sd), abs=1e-14)
    assert free(a, b, SQUARE) is (sd > 0)


# -- 3-D -----------------------------------------------------------------------------------------

BALL = obstacles(3, spheres=[((0.0, 0.0, 0.0), 1.0)])
BRICK = obstacles(3, boxes=[((0.0, 0.0, 0.0), (1.0, 2.0, 3.0))])


@pytest.mark.parametrize("off, is_free", [(0.0, False), (EPS, True), (-EPS, False)])
def test_3d_tangent(off, is_free):
    a, b = (-2.0, 1.0 + off, 0.0), (2.0, 1.0 + off, 0.0)
    assert free(a, b, BALL) is is_free
    assert one(segment_clearance, a, b, BALL) == pytest.approx(off, abs=1e-15)


@pytest.mark.parametrize("a, b, sd", [
    ((1.0, 2.0, -5.0), (1.0, 2.0, 5.0), 0.0),     # along a vertical edge
    ((0.0, 3.0, 3.0), (2.0, 1.0, 3.0), 0.0),      # across the top face plane through corner (1, 2, 3)
    ((0.0, 0.0, -5.0), (0.0, 0.0, 5.0), -1.0),    # through, the x faces are nearest
    ((2.0, 3.0, 4.0), (2.0, 3.0, 4.0), math.sqrt(3)),  # a point off the corner
    ((3.0, 0.0, -1.0), (3.0, 0.0, 1.0), 2.0),
])
def test_3d_box(a, b, sd):
    assert one(segment_clearance, a, b, BRICK) == pytest.approx(sd, abs=1e-14)
    assert free(a, b, BRICK) is (sd > 0)
    if sd == 0.0:
        assert dense_free(a, b, BRICK)
        shifted = [np.array(a) + EPS * np.array([1.0, 1.0, 0.0]), np.array(b) + EPS * np.array([1.0, 1.0, 0.0])]
        assert free(*shifted, BRICK)


# -- sets, bounds, shapes ------------------------------------------------------------------------

def test_set_clearance_is_min_and_penetration_is_sum():
    obs = obstacles(2, spheres=[((0.0, 0.0), 1.0), ((3.0, 0.0), 1.0)], boxes=[((6.0, 0.0), (1.0, 1.0))])
    a, b = (-5.0, 0.0), (10.0, 0.0)
    sd = segment_signed_distances(np.array([a]), np.array([b]), obs)[0]
    assert sd == pytest.approx([-1.0, -1.0, -1.0])
    assert one(segment_penetration, a, b, obs) == pytest.approx(3.0)
    assert one(segment_clearance, (0.0, 5.0), (6.0, 5.0), obs) == pytest.approx(4.0)


def test_no_obstacles():
    obs = Obstacles.empty(2)
    a = np.zeros((3, 2))
    b = np.ones((3, 2))
    assert np.all(segment_clearance(a, b, obs) == np.inf)
    assert not segments_collide(a, b, obs).any()
    assert np.all(segment_penetration(a, b, obs) == 0.0)
    assert not points_collide(a, obs).any()


def test_points_in_bounds_inclusive_and_shape():
    p = np.array([[[0.0, 0.0], [50.0, 50.0], [50.0 + 1e-12, 1.0]], [[np.nan, 1.0], [1.0, -0.0], [25, 25]]])
    got = points_in_bounds(p, [0, 0], [50, 50])
    assert got.shape == (2, 3)
    assert got.tolist() == [[True, True, False], [False, True, True]]


def test_many_segments_in_one_call_match_single_calls():
    rng = np.random.default_rng(1)
    obs = obstacles(2, spheres=[((5.0, 5.0), 2.0)], boxes=[((0.0, 0.0), (1.0, 2.0))])
    a, b = rng.uniform(-6, 10, (40, 2)), rng.uniform(-6, 10, (40, 2))
    batch = segments_collide(a, b, obs)
    assert batch.tolist() == [bool(segments_collide(a[i:i + 1], b[i:i + 1], obs)[0]) for i in range(40)]
    assert segment_clearance(a, b, obs).shape == (40,)
