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

#: the fields of the kinds beyond spheres and axis-aligned boxes (3-D only; :mod:`armplan.geometry.shapes`)
#: with their per-obstacle shapes
SHAPE_FIELDS = {"obox_centers": (3,), "obox_rot": (3, 3), "obox_half": (3,), "cyl_centers": (3,),
                "cyl_rot": (3, 3), "cyl_radius": (), "cyl_half": (), "cap_p0": (3,), "cap_p1": (3,),
                "cap_radius": (), "tri_a": (3,), "tri_b": (3,), "tri_c": (3,)}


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
    """Spheres (circles in 2-D) and axis-aligned boxes in ``dim`` dimensions; in 3-D also oriented boxes,
    cylinders and capsules (:mod:`armplan.geometry.shapes`; the arm's checks take them, the point-world
    kernels refuse them: :attr:`has_shapes`).

    Global obstacle index order (:meth:`aabbs`, :meth:`select`, the per-obstacle kernels): spheres, boxes,
    oriented boxes, cylinders, capsules, triangles.

    Attributes
    ----------
    sphere_centers : (S, dim) array
    sphere_radii : (S,) array, all > 0
    box_centers : (B, dim) array
    box_half : (B, dim) array of half edge lengths, all > 0
    obox_centers, obox_rot, obox_half : (O, 3), (O, 3, 3), (O, 3) oriented boxes (rotation: local -> planning
        frame, columns = the box axes)
    cyl_centers, cyl_rot, cyl_radius, cyl_half : (Y, 3), (Y, 3, 3), (Y,), (Y,) cylinders, axis = local z,
        ``cyl_half`` = half the height
    cap_p0, cap_p1, cap_radius : (K, 3), (K, 3), (K,) capsules (segment end points, radius)
    tri_a, tri_b, tri_c : (T, 3) each, the corners of mesh triangles (surfaces, no inside:
        :mod:`armplan.geometry.mesh`)
    solids : the closed meshes among the triangles, which are solids (:mod:`armplan.geometry.mesh`): a tuple of
        ``(vertices (V, 3), faces (F, 3) int, first)``, the mesh's faces being triangles ``first .. first + F - 1``
        (index within the triangles, same order); open meshes are surfaces only
    allowed_links : per obstacle (global index order) the names of robot links never checked against it (an
        allowed-collision matrix's link-object entries, MoveIt's), or ``()`` for no such entry at all
    """

    dim: int
    sphere_centers: np.ndarray = field(repr=False)
    sphere_radii: np.ndarray = field(repr=False)
    box_centers: np.ndarray = field(repr=False)
    box_half: np.ndarray = field(repr=False)
    obox_centers: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    obox_rot: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    obox_half: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cyl_centers: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cyl_rot: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cyl_radius: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cyl_half: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cap_p0: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cap_p1: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    cap_radius: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    tri_a: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    tri_b: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    tri_c: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]
    solids: tuple = field(default=(), repr=False)
    allowed_links: tuple = field(default=(), repr=False)

    def __post_init__(self) -> None:
        d = self.dim
        for name, shape in SHAPE_FIELDS.items():
            v = getattr(self, name)
            if v is None:
                v = np.zeros((0, *shape))
            elif d != 3 and np.size(v):
                raise ValueError(f"{name}: oriented boxes, cylinders, capsules and triangles exist only in 3-D")
            object.__setattr__(self, name, _ro(np.reshape(v, (-1, *shape))))
        groups = (("obox_centers", "obox_rot", "obox_half"), ("cyl_centers", "cyl_rot", "cyl_radius", "cyl_half"),
                  ("cap_p0", "cap_p1", "cap_radius"), ("tri_a", "tri_b", "tri_c"))
        for g in groups:
            if len({len(getattr(self, n)) for n in g}) != 1:
                raise ValueError(f"{', '.join(g)} differ in length")
        object.__setattr__(self, "sphere_centers", _ro(np.reshape(self.sphere_centers, (-1, d))))
        object.__setattr__(self, "sphere_radii", _ro(np.reshape(self.sphere_radii, (-1,))))
        object.__setattr__(self, "box_centers", _ro(np.reshape(self.box_centers, (-1, d))))
        object.__setattr__(self, "box_half", _ro(np.reshape(self.box_half, (-1, d))))
        if len(self.sphere_centers) != len(self.sphere_radii):
            raise ValueError("sphere_centers and sphere_radii differ in length")
        if len(self.box_centers) != len(self.box_half):
            raise ValueError("box_centers and box_half differ in length")
        solids = []
        for k, sol in enumerate(self.solids):
            v, f, first = _ro(np.reshape(sol[0], (-1, 3))), np.asarray(sol[1], dtype=np.int64).reshape(-1, 3), int(sol[2])
            f.setflags(write=False)
            if not (len(f) and 0 <= first and first + len(f) <= len(self.tri_a) and f.min() >= 0 and f.max() < len(v)):
                raise ValueError(f"solids[{k}]: faces must index its vertices and lie within the triangles")
            solids.append((v, f, first))
        object.__setattr__(self, "solids", tuple(solids))
        al = tuple(tuple(str(n) for n in a) for a in self.allowed_links)
        if al and len(al) != len(self):
            raise ValueError(f"allowed_links: {len(al)} entries for {len(self)} obstacles")
        object.__setattr__(self, "allowed_links", al if any(al) else ())  # () = the unmasked kernels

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

    n_oboxes = property(lambda self: len(self.obox_half), doc="number of oriented boxes")
    n_cylinders = property(lambda self: len(self.cyl_radius), doc="number of cylinders")
    n_capsules = property(lambda self: len(self.cap_radius), doc="number of capsules")

    @property
    def n_triangles(self) -> int:
        return len(self.tri_a)

    @property
    def has_shapes(self) -> bool:
        """Any oriented box, cylinder, capsule or triangle (the kinds only the arm's checks take)."""
        return self.n_oboxes + self.n_cylinders + self.n_capsules + self.n_triangles > 0

    def counts(self) -> tuple[int, ...]:
        """Obstacles per kind, in global index order (spheres, boxes, oriented boxes, cylinders, capsules,
        triangles)."""
        return self.n_spheres, self.n_boxes, self.n_oboxes, self.n_cylinders, self.n_capsules, self.n_triangles

    def kind_of(self, i: int) -> tuple[str, int]:
        """``(kind, index within the kind)`` of global obstacle index ``i``."""
        kinds = ("sphere", "box", "oriented_box", "cylinder", "capsule", "triangle")
        for k, n in zip(kinds, self.counts()):
            if i < n:
                return k, i
            i -= n
        raise IndexError("obstacle index out of range")

    def __len__(self) -> int:
        return sum(self.counts())

    def aabbs(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact axis-aligned bounds ``(lo (N, dim), hi (N, dim))`` of every obstacle, global index order."""
        from .shapes import cylinder_aabb

        ext_o = np.einsum("oij,oj->oi", np.abs(self.obox_rot), self.obox_half)
        clo, chi = cylinder_aabb(self.cyl_centers, self.cyl_rot, self.cyl_radius, self.cyl_half)
        r = self.cap_radius[:, None]
        lo = [self.sphere_centers - self.sphere_radii[:, None], self.box_centers - self.box_half]
        hi = [self.sphere_centers + self.sphere_radii[:, None], self.box_centers + self.box_half]
        if self.dim == 3:
            lo += [self.obox_centers - ext_o, clo, np.minimum(self.cap_p0, self.cap_p1) - r,
                   np.minimum(np.minimum(self.tri_a, self.tri_b), self.tri_c)]
            hi += [self.obox_centers + ext_o, chi, np.maximum(self.cap_p0, self.cap_p1) + r,
                   np.maximum(np.maximum(self.tri_a, self.tri_b), self.tri_c)]
        return np.concatenate(lo), np.concatenate(hi)

    def select(self, idx: np.ndarray) -> "Obstacles":
        """The obstacles with global indices ``idx`` (kept in global order, duplicates dropped); a closed mesh
        stays a solid when all its triangles are selected."""
        idx = np.unique(np.asarray(idx, dtype=np.int64))
        if len(idx) and (idx[0] < 0 or idx[-1] >= len(self)):
            raise IndexError("obstacle index out of range")
        start = np.cumsum((0,) + self.counts())
        kw = {}
        groups = (("sphere_centers", "sphere_radii"), ("box_centers", "box_half"),
                  ("obox_centers", "obox_rot", "obox_half"), ("cyl_centers", "cyl_rot", "cyl_radius", "cyl_half"),
                  ("cap_p0", "cap_p1", "cap_radius"), ("tri_a", "tri_b", "tri_c"))
        for k, g in enumerate(groups):
            loc = idx[(idx >= start[k]) & (idx < start[k + 1])] - start[k]
            for n in g:
                kw[n] = getattr(self, n)[loc]
        tri = idx[idx >= start[5]] - start[5]
        kw["solids"] = tuple((v, f, int(np.searchsorted(tri, first))) for v, f, first in self.solids
                             if np.isin(np.arange(first, first + len(f)), tri).all())
        kw["allowed_links"] = tuple(self.allowed_links[i] for i in idx) if self.allowed_links else ()
        return Obstacles(self.dim, **kw)

    def shape_arrays(self) -> "ObstacleArrays":
        """All kinds as the compiled kernels' :class:`~armplan.geometry.shapes.ObstacleArrays` (3-D only): fresh,
        writable, C-contiguous float64 copies (one numba type for every caller, see :class:`KernelArrays`),
        built once per (immutable) obstacle set."""
        cached = self.__dict__.get("_shape_arrays")
        if cached is not None:
            return cached
        from .shapes import ObstacleArrays

        if self.dim != 3:
            raise ValueError(f"obstacles: the shape kernels are 3-D, got dim {self.dim}")
        from .mesh import solid_arrays

        # the bvh_* fields keep their defaults here (no hierarchy); geometry.bvh.with_bvh attaches one
        arr = ObstacleArrays(*(np.array(getattr(self, f), dtype=np.float64, order="C") for f in ObstacleArrays._fields
                               if not f.startswith(("bvh_", "solid_")) and f != "skip"))
        if self.solids:
            sf, si = solid_arrays(self.solids, len(self) - self.n_triangles)
            arr = arr._replace(solid_f=sf, solid_i=si)
        self.__dict__["_shape_arrays"] = arr
        return arr

    @property
    def box_lo(self) -> np.ndarray:
        return self.box_centers - self.box_half

    @property
    def box_hi(self) -> np.ndarray:
        return self.box_centers + self.box_half

    def scaled(self, s: float) -> "Obstacles":
        """The same obstacles with every length multiplied by ``s``."""
        kw = {n: getattr(self, n) if n.endswith("_rot") else getattr(self, n) * s for n in SHAPE_FIELDS}
        kw["solids"] = tuple((v * s, f, first) for v, f, first in self.solids)
        kw["allowed_links"] = self.allowed_links
        return Obstacles(self.dim, self.sphere_centers * s, self.sphere_radii * s,
                         self.box_centers * s, self.box_half * s, **kw)

    def inflated(self, margin: float) -> "Obstacles":
        """Every obstacle grown by ``margin`` (boxes stay boxes and cylinders cylinders: conservative supersets;
        triangles cannot be grown into triangles: ``ValueError``)."""
        if self.n_triangles:
            raise ValueError("obstacles: mesh triangles cannot be inflated; grow the capsules instead")
        kw = {n: getattr(self, n) for n in SHAPE_FIELDS}
        kw.update(obox_half=self.obox_half + margin, cyl_radius=self.cyl_radius + margin,
                  cyl_half=self.cyl_half + margin, cap_radius=self.cap_radius + margin,
                  allowed_links=self.allowed_links)
        return Obstacles(self.dim, self.sphere_centers, self.sphere_radii + margin,
                         self.box_centers, self.box_half + margin, **kw)
