"""Every arm check through the broad phase (geometry/bvh.py) bit for bit against the flat loop over all
obstacles: pose clearances, early-exit pose checks, the rigorous continuous motion check, the population
path cost, on seeded random cells of every obstacle kind, including near-contact ones (obstacles placed
within 2 mm of the margin of a capsule)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan.errors import InputError
from armplan.geometry import Obstacles
from armplan.geometry.shapes import quaternion_matrix
from armplan.robot.collision import ArmCollision, PathCostSettings, capsule_segments, config_clearance_below
from armplan.robot.kinematics import chain_arrays

from random_cells import cell  # noqa: E402  (shared with tests/geometry/test_bvh.py)


def _near_cell(rng: np.random.Generator, n: int, seg: tuple[np.ndarray, np.ndarray], rad: np.ndarray,
               margin: float) -> Obstacles:
    """A random cell whose spheres (about half of them) touch the margin band of a capsule of one pose: their
    distance from the capsule is ``margin +- 2 mm``."""
    o = cell(rng, n)
    a, b = seg
    k = o.n_spheres
    c = rng.integers(0, len(rad), k)
    axis = a[c] + rng.uniform(0, 1, k)[:, None] * (b[c] - a[c])
    d = b[c] - a[c]
    u = rng.normal(size=(k, 3))
    u -= (np.einsum("ij,ij->i", u, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300))[:, None] * d
    u /= np.linalg.norm(u, axis=1)[:, None]
    r = o.sphere_radii
    sc = axis + u * (rad[c] + margin + rng.uniform(-0.002, 0.002, k) + r)[:, None]
    return Obstacles(3, sc, r, o.box_centers, o.box_half, obox_centers=o.obox_centers, obox_rot=o.obox_rot,
                     obox_half=o.obox_half, cyl_centers=o.cyl_centers, cyl_rot=o.cyl_rot, cyl_radius=o.cyl_radius,
                     cyl_half=o.cyl_half, cap_p0=o.cap_p0, cap_p1=o.cap_p1, cap_radius=o.cap_radius)


@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([1, 8, 30, 120, 600]), near=st.booleans())
def test_checks_equal_brute_force(model, seed, n, near):
    """Same clearances, same motion verdicts and bounds, same path costs as the flat loop, bit for bit."""
    rng = np.random.default_rng(seed)
    q = model.random_configurations(12, int(rng.integers(0, 2**31)))
    margin = 0.02
    obs = (_near_cell(rng, n, capsule_segments(model, q[0]), model.capsules.radius, margin) if near
           else cell(rng, n))
    flat = ArmCollision(model, obs, margin, broad_phase="flat")
    tree = ArmCollision(model, obs, margin, broad_phase="bvh")
    assert np.array_equal(flat.clearances(q), tree.clearances(q))
    ch = chain_arrays(model)
    fr = np.empty((model.dof + 1, 4, 4))
    w0, w1 = np.empty((len(model.capsules), 3)), np.empty((len(model.capsules), 3))
    for qi in model.to_urdf(q):  # the early-exit pose check: exact when >= margin, below it in both otherwise
        a = config_clearance_below(qi, ch, flat.capsules, flat.obstacle_arrays, fr, w0, w1, margin)
        b = config_clearance_below(qi, ch, tree.capsules, tree.obstacle_arrays, fr, w0, w1, margin)
        assert (a >= margin) == (b >= margin) and (a < margin or a == b)
    for i in range(0, 10, 2):
        for clearance in (False, True):
            assert flat.motion_check(q[i], q[i + 1], clearance) == tree.motion_check(q[i], q[i + 1], clearance)
    qu = model.to_urdf(q).reshape(3, 4, model.dof)
    cfg = PathCostSettings(margin, margin + 0.05, 5, 2, 0)
    known = np.zeros(3, bool)
    for x, y in zip(flat.path_costs_urdf(qu, cfg, known), tree.path_costs_urdf(qu, cfg, known)):
        assert np.array_equal(x, y)


def test_near_contact_cells_give_both_verdicts(model):
    """The near-contact generator does put obstacles in the margin band: some cells free, some not."""
    rng = np.random.default_rng(5)
    q = model.random_configurations(1, 3)[0]
    seg = capsule_segments(model, q)
    verdicts = set()
    for _ in range(40):
        obs = _near_cell(rng, 2, seg, model.capsules.radius, 0.02)
        c = ArmCollision(model, obs, broad_phase="bvh").clearance(q)[0]
        assert c == ArmCollision(model, obs, broad_phase="flat").clearance(q)[0]
        verdicts.add(bool(c >= 0.02))
    assert verdicts == {True, False}


def test_bad_broad_phase(model):
    with pytest.raises(InputError, match="broad_phase"):
        ArmCollision(model, Obstacles.empty(3), broad_phase="octree")


@pytest.mark.parametrize("n_tri", [1, 6, 40])
def test_mesh_triangles_in_every_check_flat_or_tree(model, n_tri):
    """Mesh triangles through the flat loops (few of them, or broad_phase="flat") give the tree's values bit
    for bit in every check, including the bounding-sphere pre-check of the population cost (it once skipped
    triangles on flat arrays, so a mesh crossing a capsule went unnoticed); and a triangle that cuts a
    capsule's axis makes that pose collide (python-free reference: the triangle contains an axis point)."""
    rng = np.random.default_rng(11 + n_tri)
    q = model.random_configurations(8, 4)
    a, b = capsule_segments(model, q[0])
    c = int(np.argmax(np.linalg.norm(b - a, axis=1)))
    mid = 0.5 * (a[c] + b[c])
    u = np.cross(b[c] - a[c], rng.normal(size=3))
    u /= np.linalg.norm(u)
    # triangle 0 contains the capsule's axis midpoint; the others scattered around the arm
    t0 = np.stack([mid + 0.3 * u, mid - 0.3 * u + 0.1 * (b[c] - a[c]), mid - 0.3 * u - 0.1 * (b[c] - a[c])])
    others = mid + rng.uniform(-1.0, 1.0, (n_tri - 1, 1, 3)) + rng.uniform(-0.2, 0.2, (n_tri - 1, 3, 3))
    tri = np.concatenate([t0[None], others])
    obs = Obstacles(3, np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)),
                    tri_a=tri[:, 0], tri_b=tri[:, 1], tri_c=tri[:, 2])
    cols = [ArmCollision(model, obs, 0.02, broad_phase=bp) for bp in ("flat", "auto", "bvh")]
    ref = cols[2]
    assert ref.clearance(q[0])[0] < 0.0  # the mesh crosses the capsule
    qu = model.to_urdf(q).reshape(2, 4, model.dof)
    cfg = PathCostSettings(0.02, 0.07, 5, 2, 0)
    known = np.zeros(2, bool)
    want = ref.path_costs_urdf(qu, cfg, known)
    assert want[2][0] > 0  # the first path starts inside the mesh: a bad sample
    for col in cols[:2]:
        assert np.array_equal(col.clearances(q), ref.clearances(q))
        for i in range(0, 8, 2):
            assert col.motion_check(q[i], q[i + 1]) == ref.motion_check(q[i], q[i + 1])
        for x, y in zip(col.path_costs_urdf(qu, cfg, known), want):
            assert np.array_equal(x, y)
