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

Unsigned: a triangle has no inside, so a closed mesh is a shell, not a solid. Moving *through* it is
caught (the continuous check sees the distance reach 0 where the arm crosses the surface); a start or goal
configuration with the arm entirely inside a closed mesh is not. Worlds should model solid parts that the
arm could be placed inside with boxes/cylinders, or keep start and goal outside (the usual case: parts are
not hollow enclosures around the robot).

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

from ..errors import InputError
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


def load_triangles(path: str | Path, scale: float | np.ndarray = 1.0, position: np.ndarray | None = None,
                   orientation: np.ndarray | None = None, where: str = "mesh") -> tuple[np.ndarray, np.ndarray,
                                                                                        np.ndarray]:
    """Triangles ``(a, b, c)``, ``(T, 3)`` each, of a mesh file (STL, OBJ, PLY, anything ``trimesh`` reads)
    placed by ``position + R(orientation) (scale * p)``, in the file's length unit times ``scale``.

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
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{where}.file: no such file: {str(p)!r}")
    try:
        import trimesh
    except ImportError:  # pragma: no cover - a test dependency; the message says what to install
        raise InputError(f"{where}.file: mesh obstacles need the 'trimesh' package (pip install trimesh)") from None
    try:
        mesh = trimesh.load(str(p), force="mesh")
        v = np.asarray(mesh.vertices, dtype=float)
        f = np.asarray(mesh.faces, dtype=np.int64)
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
    w = (v * s) @ r.T + t
    tri = w[f]
    return (np.ascontiguousarray(tri[:, 0]), np.ascontiguousarray(tri[:, 1]), np.ascontiguousarray(tri[:, 2]))
