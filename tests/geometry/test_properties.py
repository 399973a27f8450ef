"""Property tests: exact predicates and distances against brute-force sampling.

The sampled check can miss intrusions shorter than its step, so the agreement is one-sided:
exact free => every sample free (equivalently: a sample in collision => exact collides), and
a penetration deeper than step/2 is always seen by the samples (the SDF is 1-Lipschitz).
"""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armplan.geometry import (
    REL_TOL,
    Obstacles,
    dense_check,
    points_collide,
    push_out,
    segment_clearance,
    segment_penetration,
    segment_signed_distances,
    segments_collide,
)

from ._helpers import SIZE, along, plain_free, sample_sdf

SETTINGS = settings(max_examples=60 * SIZE, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
LO, HI = np.full(3, -1e6), np.full(3, 1e6)


def coord(lim: float = 10.0):
    return st.floats(-lim, lim, allow_nan=False, allow_infinity=False)


@st.composite
def scenes(draw, max_spheres: int = 3, max_boxes: int = 3):
    """(obs, a, b): a few obstacles and one segment, in 2-D or 3-D, at a random scale."""
    d = draw(st.sampled_from([2, 3]))
    ns = draw(st.integers(0, max_spheres))
    nb = draw(st.integers(0 if ns else 1, max_boxes))
    vec = st.lists(coord(8.0), min_size=d, max_size=d)
    pos = st.floats(0.1, 5.0)
    sc = [draw(vec) for _ in range(ns)]
    sr = [draw(pos) for _ in range(ns)]
    bc = [draw(vec) for _ in range(nb)]
    bh = [[draw(pos) for _ in range(d)] for _ in range(nb)]
    a = np.array(draw(st.lists(coord(12.0), min_size=d, max_size=d)))
    b = a if draw(st.integers(0, 9)) == 0 else np.array(draw(st.lists(coord(12.0), min_size=d, max_size=d)))
    s = draw(st.sampled_from([1e-3, 1.0, 1e3]))  # the tolerance must scale with the scene
    obs = Obstacles(d, np.array(sc).reshape(-1, d), np.array(sr), np.array(bc).reshape(-1, d),
                    np.array(bh).reshape(-1, d)).scaled(s)
    return obs, a * s, b * s


def _bounds(d: int):
    return LO[:d], HI[:d]


def _step(a, b) -> float:
    return max(float(np.linalg.norm(b - a)) / 4000.0, 1e-300)


@SETTINGS
@given(scenes())
def test_exact_free_implies_dense_free(scene):
    obs, a, b = scene
    hit = segments_collide(a[None], b[None], obs)[0]
    dense = dense_check(np.stack([a, b]), *_bounds(obs.dim), obs, _step(a, b))
    # exact free => dense free; equivalently, dense finds a collision => exact collides
    assert hit or dense


@SETTINGS
@given(scenes())
def test_deep_penetration_is_seen_by_sampling(scene):
    obs, a, b = scene
    step = _step(a, b)
    sd = segment_clearance(a[None], b[None], obs)[0]
    if sd < -0.6 * step:
        assert not dense_check(np.stack([a, b]), *_bounds(obs.dim), obs, step)
        assert segments_collide(a[None], b[None], obs)[0]


@SETTINGS
@given(scenes())
def test_signed_distance_matches_fine_sampling(scene):
    obs, a, b = scene
    exact = segment_signed_distances(a[None], b[None], obs)[0]
    ts = np.linspace(0.0, 1.0, 4001)
    q = along(a, b, ts)
    sampled = sample_sdf(q, obs).min(axis=0)
    scale = max(np.abs(a).max(), np.abs(b).max(), 1e-300) + np.abs(obs.sphere_centers).max(initial=0) \
        + np.abs(obs.box_centers).max(initial=0) + obs.sphere_radii.max(initial=0) + obs.box_half.max(initial=0)
    tol = 1e-12 * scale
    # the exact value is a minimum: no sample goes below it ...
    assert np.all(sampled >= exact - tol)
    # ... and the best sample is at most half a step (1-Lipschitz SDF) above it
    h = float(np.linalg.norm(b - a)) / 4000.0
    assert np.all(sampled <= exact + 0.5 * h + tol)
    # predicates and measures agree away from contact
    hit = segments_collide(a[None], b[None], obs)[0]
    cl = exact.min(initial=np.inf)
    if cl < -tol:
        assert hit
    if cl > 10 * REL_TOL * scale:
        assert not hit
    pen = segment_penetration(a[None], b[None], obs)[0]
    assert pen == np.maximum(0.0, -exact).sum() or abs(pen - np.maximum(0.0, -exact).sum()) <= tol


# -- near-contact scenes, where rounding decides ----------------------------------------------

OFFSETS = st.sampled_from([0.0, 1e-15, -1e-15, 1e-13, -1e-13, 1e-11, -1e-11, 1e-9, -1e-9, 1e-6, -1e-6])


@st.composite
def contact_scenes(draw):
    """A segment passing at signed offset ``off * scale`` from a sphere, box face, edge or corner.

    Returns (obs, a, b, off, t_contact); the segment is symmetric about the contact point.
    """
    d = draw(st.sampled_from([2, 3]))
    s = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    off = draw(OFFSETS) * s
    shift = np.array(draw(st.lists(coord(20.0), min_size=d, max_size=d))) * s
    L = draw(st.floats(0.1, 20.0)) * s
    kind = draw(st.sampled_from(["sphere", "face", "edge", "corner"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "sphere":
        r = draw(st.floats(0.1, 10.0)) * s
        n = rng.normal(size=d)
        n /= np.linalg.norm(n)
        perp = rng.normal(size=d)
        perp -= perp.dot(n) * n
        perp /= np.linalg.norm(perp)
        q = shift + (r + off) * n
        obs = Obstacles(d, shift[None], [r], np.zeros((0, d)), np.zeros((0, d)))
    else:
        h = np.array([draw(st.floats(0.1, 5.0)) for _ in range(d)]) * s
        obs = Obstacles(d, np.zeros((0, d)), [], shift[None], h[None])
        sign = np.where(rng.random(d) < 0.5, -1.0, 1.0)
        if kind == "face":           # slide parallel to the face x_0 = +-h_0
            n = np.zeros(d)
            n[0] = sign[0]
            q = shift + n * (h[0] + off)
            perp = rng.normal(size=d)
            perp[0] = 0.0
        elif kind == "edge":         # pass the edge x_0 = +-h_0, x_1 = +-h_1 at mid height
            n = np.zeros(d)
            n[:2] = sign[:2] / np.sqrt(2)
            q = shift.copy()
            q[:2] += sign[:2] * h[:2] + n[:2] * off
            perp = np.zeros(d)
            perp[:2] = [n[1], -n[0]]
        else:                        # pass a corner, the line orthogonal to the diagonal
            n = sign / np.sqrt(d)
            q = shift + sign * h + n * off
            perp = rng.normal(size=d)
            perp -= perp.dot(n) * n
        perp /= np.linalg.norm(perp)
    a, b = q - 0.5 * L * perp, q + 0.5 * L * perp
    return obs, a, b, off


@settings(max_examples=150 * SIZE, deadline=None)
@given(contact_scenes())
def test_near_contact_exact_free_is_plain_free(scene):
    """The safety principle where it is tight: samples clustered around the contact point."""
    obs, a, b, off = scene
    hit = segments_collide(a[None], b[None], obs)[0]
    ts = np.concatenate([np.linspace(0.0, 1.0, 2001), 0.5 + np.linspace(-1e-3, 1e-3, 2001)])
    plain = plain_free(along(a, b, ts), obs).all()
    assert hit or plain
    # contact closer than the tolerance is a collision; 1e-9 x scale outside is free for spheres
    # (for boxes the line may still cut another part of the box when the corner offset is large)
    if off < 0 and abs(off) >= 1e-11 * max(np.abs(a).max(), 1.0):
        assert hit


@SETTINGS
@given(scenes(), st.integers(1, 6))
def test_points_collide_matches_zero_length_segments(scene, k):
    obs, a, _ = scene
    p = np.repeat(a[None], k, axis=0)
    assert (points_collide(p, obs) == segments_collide(p, p, obs)).all()


@SETTINGS
@given(scenes(max_spheres=1, max_boxes=1), st.integers(0, 2**32 - 1))
def test_push_out_leaves_the_obstacle(scene, seed):
    obs, _, _ = scene
    if len(obs) != 1:
        return
    d = obs.dim
    c = np.concatenate([obs.sphere_centers, obs.box_centers])[0]
    ext = np.concatenate([np.repeat(obs.sphere_radii, d), obs.box_half.ravel()])[:d]
    rng = np.random.default_rng(seed)
    w = c + rng.uniform(-1.5, 1.5, (3, 5, d)) * ext
    lo, hi = c - 10 * ext, c + 10 * ext
    out = push_out(w, obs, lo, hi)
    assert out.shape == w.shape
    assert not points_collide(out.reshape(-1, d), obs).any()
    moved = points_collide(w.reshape(-1, d), obs)
    assert np.array_equal(out.reshape(-1, d)[~moved], w.reshape(-1, d)[~moved])
    # pushed to just outside: within a tiny relative margin of the surface
    sd = sample_sdf(out.reshape(-1, d)[moved], obs)[:, 0]
    scale = np.abs(np.concatenate([c, ext, w.ravel()])).max()
    assert np.all((sd > 0) & (sd < 1e-8 * scale))
