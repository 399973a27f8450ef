"""Obstacle sets as structure-of-arrays, the form every batched kernel takes.

Units: whatever the caller uses consistently; inside armplan that is SI
(metres) for arm worlds and the world's own dimensionless unit for the
paper's point worlds (scale 1).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Obstacles:
    """Spheres (circles in 2-D) and axis-aligned boxes in ``dim`` dimensions.

    Attributes
    ----------
    sphere_centers : (S, dim) array
    sphere_radii : (S,) array, all > 0
    box_centers : (B, dim) array
    box_half : (B, dim) array of half edge lengths, all > 0
    """

    dim: int
    sphere_centers: np.ndarray = field(repr=False)
    sphere_radii: np.ndarray = field(repr=False)
    box_centers: np.ndarray = field(repr=False)
    box_half: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        d = self.dim
        object.__setattr__(self, "sphere_centers", _ro(np.reshape(self.sphere_centers, (-1, d))))
        object.__setattr__(self, "sphere_radii", _ro(np.reshape(self.sphere_radii, (-1,))))
        object.__setattr__(self, "box_centers", _ro(np.reshape(self.box_centers, (-1, d))))
        object.__setattr__(self, "box_half", _ro(np.reshape(self.box_half, (-1, d))))
        if len(self.sphere_centers) != len(self.sphere_radii):
            raise ValueError("sphere_centers and sphere_radii differ in length")
        if len(self.box_centers) != len(self.box_half):
            raise ValueError("box_centers and box_half differ in length")

    @classmethod
    def empty(cls, dim: int) -> "Obstacles":
        z = np.zeros((0, dim))
        return cls(dim, z, np.zeros(0), z, z)

    @property
    def n_spheres(self) -> int:
        return len(self.sphere_radii)

    @property
    def n_boxes(self) -> int:
        return len(self.box_half)

    def __len__(self) -> int:
        return self.n_spheres + self.n_boxes

    @property
    def box_lo(self) -> np.ndarray:
        return self.box_centers - self.box_half

    @property
    def box_hi(self) -> np.ndarray:
        return self.box_centers + self.box_half

    def scaled(self, s: float) -> "Obstacles":
        """The same obstacles with every length multiplied by ``s``."""
        return Obstacles(self.dim, self.sphere_centers * s, self.sphere_radii * s,
                         self.box_centers * s, self.box_half * s)

    def inflated(self, margin: float) -> "Obstacles":
        """Spheres and boxes grown by ``margin`` (boxes stay boxes: a conservative superset)."""
        return Obstacles(self.dim, self.sphere_centers, self.sphere_radii + margin,
                         self.box_centers, self.box_half + margin)
