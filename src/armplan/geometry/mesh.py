"""Mesh obstacles: triangles from STL/OBJ/PLY files, and exact segment-triangle distances (3-D, any one unit).

A mesh obstacle is its **surface**: every triangle is one obstacle of the kind ``triangle`` behind the
broad phase (:mod:`armplan.geometry.bvh`), so a CAD part of thousands of triangles costs a check only the
triangles near the arm. The distance of a segment (a capsule's axis) to a triangle is exact
(:func:`seg_triangle_dist`): if the segment crosses the triangle it is 0; otherwise the closest pair has an
end point of the segment or a point of a triangle edge (the distance is a convex function of the pair,
minimised on the boundary of the segment x triangle set when no interior point of both is common), so it
is the smallest of the two end-point distances (:func:`point_triangle_dist`, Ericson 5.1.5) and the three
edge distances (:func:`~armplan.geometry.primitives.seg_seg_dist`). Tested against python-fcl's
``BVHModel`` and dense sampling (tests/geometry/test_mesh.py).

Closed meshes are **solids**. A triangle has no inside, so the distance above is unsigned; a mesh that is
closed (watertight: every edge shared by exactly two faces, trimesh's ``is_watertight``) also encloses a
volume, and an arm link wholly inside it would be at a positive distance from every triangle. Such meshes
are kept a second time as :data:`solids <armplan.geometry.Obstacles.solids>` (their vertices and faces),
and every nearest query of the broad phase (:func:`armplan.geometry.bvh.nearest_segment`,
``nearest_point``) that finds the capsule clear of every surface (distance ``d > 0``) also tests whether
one point of it lies inside a closed mesh (:func:`solid_adjust`); if so the capsule is inside (it does
not meet the surface, and it is connected) and its clearance is ``-d - rad``: negative, i.e. contact
(penetration at least ``d + rad``, a lower bound of the true depth). Only the meshes whose bounding box
holds the point are tested, and only when ``d`` is at most their smallest half extent (a point inside a
solid that lies in a box is at most that far from the surface).

Why one point per evaluated configuration is enough (and exact for the continuous checks): along a
motion the continuous check proves that no capsule comes within its margin of any triangle, so no
capsule crosses a surface and its containment is constant between samples; every sample where it is
inside is reported colliding. The clearance ``s d - rad`` (``s = +1`` outside, ``-1`` inside) is
continuous (``s`` changes only where ``d = 0``) and as Lipschitz as ``d``, so the interval bounds of the
checks hold unchanged.

Containment (:func:`point_in_solid`) is ray parity: the vertical ray from the point upwards crosses the
closed surface an odd number of times exactly when the point is inside. The triangles are binned by
their projected (x, y) bounding boxes into a uniform grid per mesh, so a query looks only at the
triangles over its cell. Each decision is made with floating-point error bounds (Shewchuk's bound for the
2-D orientation determinant; a relative bound for the height of the crossing): when the ray passes
within rounding of an edge or the point is within rounding of the surface, the test is **ambiguous**
and is repeated at the capsule's other end point and its midpoint; if all three are ambiguous the
capsule counts as inside (conservative: a free configuration may be rejected, a colliding one never
accepted). Tested against ``trimesh.Trimesh.contains`` and exact geometry (tests/geometry/test_mesh.py).

An **open** mesh (not watertight: a sheet, a mesh with holes) stays a surface: moving through it is caught,
being wholly on one side of it is free whichever side that is.

Loading (:func:`load_triangles`): ``trimesh`` reads the file (``force="mesh"``: a scene's geometries are
concatenated with their transforms); vertices are scaled (per axis), rotated by the quaternion
``[x, y, z, w]`` (ROS order) and translated: ``p_world = position + R (scale * p_file)``. Degenerate
(zero-area) triangles are kept: their distance falls back to their edges, which is exact for them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numba as nb
import numpy as np

from ..errors import InputError, one_line
from .primitives import seg_seg_dist


@nb.njit(cache=True)
def _norm(px: float, py: float, pz: float, ex: float, ey: float, ez: float, t: float) -> float:
    """``|p - t e|``: the distance from a point to the point at ``t`` along an edge ``e`` (``p`` relative to
    the edge's start)."""
    qx, qy, qz = px - t * ex, py - t * ey, pz - t * ez
    return math.sqrt(qx * qx + qy * qy + qz * qz)


@nb.njit(cache=True)
def _rel(x: float, y: float, z: float, v: np.ndarray, abx: float, aby: float, abz: float, acx: float, acy: float,
         acz: float) -> tuple[float, float, float, float, float]:
    """The point relative to the corner ``v`` and its projections on the edges ``ab`` and ``ac``."""
    px, py, pz = x - v[0], y - v[1], z - v[2]
    return px, py, pz, abx * px + aby * py + abz * pz, acx * px + acy * py + acz * pz


@nb.njit(cache=True)
def point_triangle_dist(x: float, y: float, z: float, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Distance from the point ``(x, y, z)`` to the triangle ``a, b, c`` (closest point by Voronoi regions,
    Ericson, Real-Time Collision Detection, 5.1.5); a degenerate triangle is measured by its edges."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    nx, ny, nz = aby * acz - abz * acy, abz * acx - abx * acz, abx * acy - aby * acx
    nn = nx * nx + ny * ny + nz * nz
    if nn <= 1e-24 * max(1e-300, (abx * abx + aby * aby + abz * abz) * (acx * acx + acy * acy + acz * acz)):
        p = np.empty(3)
        p[0], p[1], p[2] = x, y, z
        return min(seg_seg_dist(p, p, a, b), seg_seg_dist(p, p, b, c), seg_seg_dist(p, p, c, a))
    apx, apy, apz, d1, d2 = _rel(x, y, z, a, abx, aby, abz, acx, acy, acz)
    if d1 <= 0.0 and d2 <= 0.0:  # vertex a
        return _norm(apx, apy, apz, 0.0, 0.0, 0.0, 0.0)
    bpx, bpy, bpz, d3, d4 = _rel(x, y, z, b, abx, aby, abz, acx, acy, acz)
    if d3 >= 0.0 and d4 <= d3:  # vertex b
        return _norm(bpx, bpy, bpz, 0.0, 0.0, 0.0, 0.0)
    if d1 * d4 - d3 * d2 <= 0.0 and d1 >= 0.0 and d3 <= 0.0:  # edge ab
        return _norm(apx, apy, apz, abx, aby, abz, d1 / (d1 - d3))
    cpx, cpy, cpz, d5, d6 = _rel(x, y, z, c, abx, aby, abz, acx, acy, acz)
    if d6 >= 0.0 and d5 <= d6:  # vertex c
        return _norm(cpx, cpy, cpz, 0.0, 0.0, 0.0, 0.0)
    if d5 * d2 - d1 * d6 <= 0.0 and d2 >= 0.0 and d6 <= 0.0:  # edge ac
        return _norm(apx, apy, apz, acx, acy, acz, d2 / (d2 - d6))
    if d3 * d6 - d5 * d4 <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:  # edge bc
        return _norm(bpx, bpy, bpz, c[0] - b[0], c[1] - b[1], c[2] - b[2], (d4 - d3) / ((d4 - d3) + (d5 - d6)))
    # inside the face: the distance to the plane
    return abs(nx * apx + ny * apy + nz * apz) / math.sqrt(nn)


@nb.njit(cache=True)
def seg_triangle_dist(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Exact distance from segment ``p``-``q`` to the triangle ``a, b, c`` (module docstring)."""
    d = min(point_triangle_dist(p[0], p[1], p[2], a, b, c), point_triangle_dist(q[0], q[1], q[2], a, b, c))
    d = min(d, seg_seg_dist(p, q, a, b), seg_seg_dist(p, q, b, c), seg_seg_dist(p, q, c, a))
    if d == 0.0:
        return 0.0
    # does the segment cross the triangle's interior? (then the distance is 0, which no candidate above sees)
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    nx, ny, nz = aby * acz - abz * acy, abz * acx - abx * acz, abx * acy - aby * acx
    sp = nx * (p[0] - a[0]) + ny * (p[1] - a[1]) + nz * (p[2] - a[2])
    sq = nx * (q[0] - a[0]) + ny * (q[1] - a[1]) + nz * (q[2] - a[2])
    if (sp > 0.0 and sq > 0.0) or (sp < 0.0 and sq < 0.0) or sp == sq:
        return d  # both ends on one side (or in the plane: then an end point or an edge is the closest)
    t = sp / (sp - sq)
    x, y, z = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])
    return min(d, point_triangle_dist(x, y, z, a, b, c))


def quaternion_rotation(q: np.ndarray, where: str) -> np.ndarray:
    """Rotation matrix of the unit quaternion ``[x, y, z, w]`` (normalised; a zero or non-finite one fails
    naming ``where``)."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q)) if q.shape == (4,) else 0.0
    if not (np.isfinite(n) and n > 1e-12):
        raise InputError(f"{where}: must be a quaternion [x, y, z, w] of non-zero length, got {q.tolist()}")
    x, y, z, w = q / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def load_mesh(path: str | Path, scale: float | np.ndarray = 1.0, position: np.ndarray | None = None,
              orientation: np.ndarray | None = None, where: str = "mesh") -> tuple[np.ndarray, np.ndarray, bool]:
    """Vertices ``(V, 3)``, faces ``(F, 3)`` (int64) and closedness of a mesh file (STL, OBJ, PLY, anything
    ``trimesh`` reads), vertices placed by ``position + R(orientation) (scale * p)``, in the file's length
    unit times ``scale``. ``closed``: trimesh's ``is_watertight`` (every edge in exactly two faces, after
    merging duplicate vertices), i.e. the mesh bounds a volume (module docstring).

    Parameters
    ----------
    path : the mesh file
    scale : one factor or three (per axis), > 0
    position : (3,) translation (default 0)
    orientation : quaternion ``[x, y, z, w]`` (default identity)
    where : the field named in errors (e.g. ``world.obstacles[3]``)

    Raises
    ------
    InputError
        a missing or unreadable file, a file without triangles, bad scale/position/orientation.
    """
    return _load(path, scale, position, orientation, where)


def _load(path: str | Path, scale: float | np.ndarray, position: np.ndarray | None, orientation: np.ndarray | None,
          where: str) -> tuple[np.ndarray, np.ndarray, bool]:
    p = Path(path)
    try:
        found = p.is_file()
    except (OSError, ValueError):  # a name too long for the file system, a NUL byte (found by fuzzing)
        found = False
    if not found:
        raise InputError(f"{where}.file: no such file: {one_line(str(p), 120)!r}")
    try:
        import trimesh
    except ImportError:  # pragma: no cover - a test dependency; the message says what to install
        raise InputError(f"{where}.file: mesh obstacles need the 'trimesh' package (pip install trimesh)") from None
    try:
        with np.errstate(all="ignore"):  # trimesh's vertex merging casts NaN/huge values of a corrupt file
            mesh = trimesh.load(str(p), force="mesh")
            v = np.asarray(mesh.vertices, dtype=float)
            f = np.asarray(mesh.faces, dtype=np.int64)
            closed = bool(len(f) > 0 and mesh.is_watertight)
    except Exception as e:  # trimesh raises many kinds on a bad file; one line naming the field
        raise InputError(f"{where}.file: cannot read {p.name!r} as a mesh ({type(e).__name__}: "
                         f"{str(e).splitlines()[0] if str(e) else 'no detail'})") from None
    if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0 or not np.all(np.isfinite(v)):
        raise InputError(f"{where}.file: {p.name!r} has no finite triangles")
    s = np.broadcast_to(np.asarray(scale, dtype=float), (3,)) if np.ndim(scale) <= 1 else np.zeros(3)
    if np.size(scale) not in (1, 3) or not np.all(np.isfinite(s) & (s > 0)):
        raise InputError(f"{where}.scale: must be a number or 3 numbers > 0, got {np.asarray(scale).tolist()}")
    r = np.eye(3) if orientation is None else quaternion_rotation(orientation, f"{where}.orientation")
    t = np.zeros(3) if position is None else np.asarray(position, dtype=float)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise InputError(f"{where}.position: must be 3 finite numbers, got {np.asarray(position).tolist()}")
    return np.ascontiguousarray((v * s) @ r.T + t), np.ascontiguousarray(f), closed


def load_triangles(path: str | Path, scale: float | np.ndarray = 1.0, position: np.ndarray | None = None,
                   orientation: np.ndarray | None = None, where: str = "mesh") -> tuple[np.ndarray, np.ndarray,
                                                                                        np.ndarray]:
    """Triangles ``(a, b, c)``, ``(T, 3)`` each, of a mesh file placed as :func:`load_mesh` places it.

    Raises
    ------
    InputError
        as :func:`load_mesh`.
    """
    v, f, _ = _load(path, scale, position, orientation, where)
    return triangles(v, f)


def closed_faces(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """Watertight: after merging vertices of equal coordinates, every edge lies in exactly two faces and no
    face is degenerate in its indices (trimesh's ``is_watertight`` on exactly merged vertices)."""
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if not len(f):
        return False
    _, inv = np.unique(np.asarray(vertices, dtype=float), axis=0, return_inverse=True)
    g = inv.reshape(-1)[f]
    if np.any((g[:, 0] == g[:, 1]) | (g[:, 1] == g[:, 2]) | (g[:, 0] == g[:, 2])):
        return False
    e = np.sort(np.concatenate([g[:, [0, 1]], g[:, [1, 2]], g[:, [2, 0]]]), axis=1)
    _, count = np.unique(e, axis=0, return_counts=True)
    return bool(np.all(count == 2))


def triangles(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners ``(a, b, c)``, ``(F, 3)`` each, of faces ``(F, 3)`` of ``vertices (V, 3)``."""
    tri = np.asarray(vertices, dtype=float)[np.asarray(faces, dtype=np.int64)]
    return (np.ascontiguousarray(tri[:, 0]), np.ascontiguousarray(tri[:, 1]), np.ascontiguousarray(tri[:, 2]))


# ----------------------------------------------------------------------------------------------
# closed meshes as solids: containment by ray parity (module docstring)

SOLID_COLS = 11  #: columns of ``solid_f``: a solid's box row or a triangle row (9 corner coordinates, 2 unused)
ORIENT_ERR = 1e-15  #: relative error bound of the 2-D orientation determinant (Shewchuk's is 3.3e-16)
HEIGHT_ERR = 1e-14  #: relative rounding allowance of the products and differences of the crossing-height test
GRID_MAX = 256  #: largest grid side per solid
HEAD = 6  #: ints per solid in the header of ``solid_i``
NO_SOLID_F = np.zeros((0, SOLID_COLS))
NO_SOLID_I = np.zeros(1, np.int64)


def solid_arrays(solids: tuple, first_index: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The compiled form ``(solid_f, solid_i)`` of closed meshes ``solids`` (each ``(vertices (V, 3), faces
    (F, 3), first)``, planning frame; ``first_index + first`` is the global obstacle index of its first triangle).

    ``solid_f`` rows ``0 .. M-1``: per solid ``lo (3), hi (3)`` (its bounding box), the grid origin ``x0, y0``,
    the inverse cell sizes ``icx, icy`` and the box's smallest half extent; the rows after: one per triangle,
    its corners ``a, b, c`` (copied from the vertices, so a vertex shared by faces has one value).
    ``solid_i``: ``M``, then per solid ``nx, ny, off, row0, F, g0`` (grid size; ``solid_i[off + k] .. solid_i[off + k
    + 1]`` are the positions in ``solid_i`` of the ``solid_f`` rows of the triangles over cell ``k = j nx + i``;
    its triangle rows ``row0 .. row0 + F - 1``; ``g0`` the global obstacle index of its first triangle, whose
    allowed-collision mask stands for the solid's), then the cell starts and triangle rows themselves.
    """
    if not solids:
        return NO_SOLID_F.copy(), NO_SOLID_I.copy()
    m = len(solids)
    boxes, tris, heads, chunks = [], [], [], []
    row = m  # first triangle row of the next solid
    pos = 1 + HEAD * m  # next free position in solid_i
    for s in solids:
        v = np.asarray(s[0], dtype=float)
        f = np.asarray(s[1], dtype=np.int64)
        t = v[f]  # (F, 3 corners, 3)
        lo, hi = v.min(axis=0), v.max(axis=0)
        nf = len(f)
        ext = np.maximum(hi[:2] - lo[:2], 1e-300)
        n = int(np.clip(round(math.sqrt(nf / 2.0)), 1, GRID_MAX))
        while True:  # a grid whose cell lists stay near-linear in the triangle count
            inv = n / ext
            cmin = np.clip(np.floor((t[:, :, :2].min(axis=1) - lo[:2]) * inv), 0, n - 1).astype(np.int64)
            cmax = np.clip(np.floor((t[:, :, :2].max(axis=1) - lo[:2]) * inv), 0, n - 1).astype(np.int64)
            w = cmax - cmin + 1
            cnt = w[:, 0] * w[:, 1]
            if n == 1 or cnt.sum() <= 32 * nf + n * n:
                break
            n = max(1, n // 2)
        total = int(cnt.sum())
        tid = np.repeat(np.arange(nf), cnt)
        local = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        ci = cmin[tid, 0] + local % w[tid, 0]
        cj = cmin[tid, 1] + local // w[tid, 0]
        cell = cj * n + ci
        order = np.argsort(cell, kind="stable")
        starts = np.searchsorted(cell[order], np.arange(n * n + 1))
        off = pos
        heads.append((n, n, off, row, nf, first_index + (int(s[2]) if len(s) > 2 else 0)))
        chunks.append(starts + off + n * n + 1)  # absolute positions of the triangle rows
        chunks.append(tid[order] + row)
        pos += n * n + 1 + total
        boxes.append(np.concatenate([lo, hi, lo[:2], inv, [0.5 * float((hi - lo).min())]]))
        tr = np.zeros((nf, SOLID_COLS))
        tr[:, :9] = t.reshape(nf, 9)
        tris.append(tr)
        row += nf
    sf = np.ascontiguousarray(np.concatenate([np.array(boxes)] + tris))
    si = np.concatenate([[m], np.array(heads, dtype=np.int64).ravel()] + chunks).astype(np.int64)
    return sf, np.ascontiguousarray(si)


@nb.njit(cache=True)
def _orient(ax: float, ay: float, bx: float, by: float, px: float, py: float) -> tuple[float, float]:
    """The 2-D orientation determinant of ``p`` against the edge ``a -> b`` and a bound of its rounding error
    (Shewchuk's bound for this evaluation order is ``3.3e-16 (|left| + |right|)``; :data:`ORIENT_ERR`)."""
    left = (bx - ax) * (py - ay)
    right = (by - ay) * (px - ax)
    return left - right, ORIENT_ERR * (abs(left) + abs(right))


@nb.njit(cache=True)
def _sign(e: float, bound: float) -> int:
    return 1 if e > bound else (-1 if e < -bound else 0)


@nb.njit(cache=True)
def _crossing(x: float, y: float, z: float, ax: float, ay: float, az: float, bx: float, by: float, bz: float,
              cx: float, cy: float, cz: float) -> int:
    """Does the upward vertical ray from ``(x, y, z)`` cross the triangle ``a, b, c``? ``1`` yes, ``0`` no, ``-1``
    undecided (within rounding of an edge, or of the triangle itself)."""
    if az < z and bz < z and cz < z:
        return 0  # wholly below: any crossing is below the point
    wa, ea = _orient(bx, by, cx, cy, x, y)  # barycentric weight of corner a: edge b -> c
    wb, eb = _orient(cx, cy, ax, ay, x, y)
    wc, ec = _orient(ax, ay, bx, by, x, y)
    sa, sb, sc = _sign(wa, ea), _sign(wb, eb), _sign(wc, ec)
    if (sa > 0 or sb > 0 or sc > 0) and (sa < 0 or sb < 0 or sc < 0):
        return 0  # certainly outside the projected triangle
    if sa == 0 or sb == 0 or sc == 0:
        return -1
    # the crossing is above the point iff sa * sum_k w_k (z_k - z) > 0 (weights of one sign, sa)
    da, db, dc = az - z, bz - z, cz - z
    n = wa * da + wb * db + wc * dc
    err = (ea + HEIGHT_ERR * abs(wa)) * (abs(da) + HEIGHT_ERR * (abs(az) + abs(z))) + \
          (eb + HEIGHT_ERR * abs(wb)) * (abs(db) + HEIGHT_ERR * (abs(bz) + abs(z))) + \
          (ec + HEIGHT_ERR * abs(wc)) * (abs(dc) + HEIGHT_ERR * (abs(cz) + abs(z)))
    if abs(n) <= 2.0 * err:
        return -1
    return 1 if n * sa > 0.0 else 0


#: the fallback: a fixed rotation (no symmetry of CAD parts) whose transpose takes +z to the oblique ray
_OBLIQUE = np.ascontiguousarray(quaternion_rotation(np.array([0.21, 0.43, 0.64, 0.61]), "fallback ray"))


@nb.njit(cache=True)
def _parity_oblique(x: float, y: float, z: float, sf: np.ndarray, r0: int, r1: int, rot: np.ndarray) -> int:
    """Ray parity along the fallback direction (every triangle of rows ``r0 .. r1 - 1``, rotated so that the
    ray is vertical): ``1`` / ``0``, ``-1`` undecided."""
    px = rot[0, 0] * x + rot[0, 1] * y + rot[0, 2] * z
    py = rot[1, 0] * x + rot[1, 1] * y + rot[1, 2] * z
    pz = rot[2, 0] * x + rot[2, 1] * y + rot[2, 2] * z
    hits = 0
    w = np.empty(9)
    for q in range(r0, r1):
        t = sf[q]
        for k in range(3):
            for r in range(3):
                w[3 * k + r] = rot[r, 0] * t[3 * k] + rot[r, 1] * t[3 * k + 1] + rot[r, 2] * t[3 * k + 2]
        h = _crossing(px, py, pz, w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8])
        if h < 0:
            return -1
        hits += h
    return hits & 1


@nb.njit(cache=True)
def point_in_solid(x: float, y: float, z: float, sf: np.ndarray, si: np.ndarray, m: int) -> int:
    """Is the point inside closed mesh ``m`` of ``(sf, si)`` (:func:`solid_arrays`)? ``1`` inside, ``0``
    outside, ``-1`` undecided. Ray parity upwards over the triangles of the point's grid cell; when that ray
    passes within rounding of an edge (or the point lies within rounding of the surface), parity along a
    fixed oblique ray over all the mesh's triangles; ``-1`` only if that is undecided too (module docstring)."""
    bx = sf[m]
    if not (bx[0] <= x <= bx[3] and bx[1] <= y <= bx[4] and bx[2] <= z <= bx[5]):
        return 0
    h0 = 1 + HEAD * m
    nx, ny, off = si[h0], si[h0 + 1], si[h0 + 2]
    i = min(int((x - bx[6]) * bx[8]), nx - 1)
    j = min(int((y - bx[7]) * bx[9]), ny - 1)
    k = off + j * nx + i
    hits = 0
    for q in range(si[k], si[k + 1]):
        t = sf[si[q]]
        h = _crossing(x, y, z, t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8])
        if h < 0:
            r0 = si[h0 + 3]
            return _parity_oblique(x, y, z, sf, r0, r0 + si[h0 + 4], _OBLIQUE)
        hits += h
    return hits & 1


@nb.njit(cache=True)
def solid_adjust(a: np.ndarray, b: np.ndarray, v: float, rad: float, sf: np.ndarray, si: np.ndarray,
                 skip: np.ndarray, bit: int) -> float:
    """The clearance ``v`` (``= d - rad``, ``d > 0`` the distance of the segment ``a``-``b`` to every obstacle)
    of a capsule, or ``-d - rad`` when it lies inside a closed mesh (module docstring): containment of ``a``,
    else (undecided) of ``b``, else of the midpoint; undecided at all three counts as inside. A solid the
    capsule's collision link ``bit`` may touch (``skip`` of its first triangle, allowed collisions; ``bit`` 0:
    none) is not tested."""
    d = v + rad
    for m in range(si[0]):
        if d > sf[m, 10]:
            continue  # farther from every surface than any point inside this solid can be
        if bit != 0 and (skip[si[6 + HEAD * m]] & bit) != 0:
            continue
        r = point_in_solid(a[0], a[1], a[2], sf, si, m)
        if r < 0:
            r = point_in_solid(b[0], b[1], b[2], sf, si, m)
        if r < 0:
            r = point_in_solid(0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]), sf, si, m)
        if r != 0:
            return -d - rad
    return v
