"""Obstacle sets as structure-of-arrays, the form every batched kernel takes.

Units: whatever the caller uses consistently; inside armplan that is SI
(metres) for arm worlds and the world's own dimensionless unit for the
paper's point worlds (scale 1).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


class KernelArrays(NamedTuple):
    """The obstacle arrays the numba kernels take: fresh, writable, C-contiguous float64 (a read-only
    array is another numba type and would compile every kernel a second time)."""

    sx: np.ndarray  #: (S,) sphere centre x
    sy: np.ndarray  #: (S,) sphere centre y (zeros in 1-D)
    sz: np.ndarray  #: (S,) sphere centre z (zeros in 2-D)
    sc: np.ndarray  #: (S, dim) sphere centres
    sr: np.ndarray  #: (S,) radii
    smag: np.ndarray  #: (S,) tolerance magnitudes, :func:`sphere_mag`
    bc: np.ndarray  #: (B, dim) box centres
    bh: np.ndarray  #: (B, dim) box half extents
    bmag: np.ndarray  #: (B,) tolerance magnitudes, :func:`box_mag`


def sphere_mag(obs: "Obstacles") -> np.ndarray:
    """Per-sphere magnitude ``max(|c|_inf, r)`` entering the tolerance."""
    return np.maximum(np.abs(obs.sphere_centers).max(axis=-1, initial=0.0), obs.sphere_radii)


def box_mag(obs: "Obstacles") -> np.ndarray:
    """Per-box magnitude ``max(|c|_inf, max h)`` entering the tolerance."""
    return np.maximum(np.abs(obs.box_centers).max(axis=-1, initial=0.0),
                      obs.box_half.max(axis=-1, initial=0.0))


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

    @cached_property
    def kernel_arrays(self) -> KernelArrays:
        """The arrays of :class:`KernelArrays`, built once per (immutable) obstacle set and kept on it."""
        c = self.sphere_centers

        def fresh(a: np.ndarray) -> np.ndarray:
            return np.array(a, dtype=np.float64, order="C")

        cols = [fresh(c[:, k]) if k < self.dim else np.zeros(len(c)) for k in range(3)]
        return KernelArrays(*cols, fresh(c), fresh(self.sphere_radii), fresh(sphere_mag(self)),
                            fresh(self.box_centers), fresh(self.box_half), fresh(box_mag(self)))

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
