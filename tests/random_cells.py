"""Seeded random cells of every obstacle kind, shared by the broad-phase tests (units: m)."""
import numpy as np

from armplan.geometry import Obstacles
from armplan.geometry.shapes import quaternion_matrix


def cell(rng: np.random.Generator, n: int, lo=(-1.5, -3.0, -0.5), hi=(3.5, 3.0, 3.0)) -> Obstacles:
    """``n`` obstacles of every kind (about a fifth each), sizes 1-25 cm, uniform in ``lo``-``hi`` (m)."""
    k = np.bincount(rng.integers(0, 5, n), minlength=5)
    c = [rng.uniform(lo, hi, (m, 3)) for m in k]
    rot = [np.array([quaternion_matrix(rng.normal(size=4)) for _ in range(m)]).reshape(m, 3, 3) for m in k]
    ax = rot[4][:, :, 2]
    hc = rng.uniform(0.0, 0.25, k[4])
    return Obstacles(3, c[0], rng.uniform(0.01, 0.25, k[0]), c[1], rng.uniform(0.01, 0.25, (k[1], 3)),
                     obox_centers=c[2], obox_rot=rot[2], obox_half=rng.uniform(0.01, 0.25, (k[2], 3)),
                     cyl_centers=c[3], cyl_rot=rot[3], cyl_radius=rng.uniform(0.01, 0.25, k[3]),
                     cyl_half=rng.uniform(0.01, 0.25, k[3]),
                     cap_p0=c[4] - hc[:, None] * ax, cap_p1=c[4] + hc[:, None] * ax,
                     cap_radius=rng.uniform(0.01, 0.25, k[4]))
