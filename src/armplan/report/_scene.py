"""Plotly pieces shared by the point and arm reports: shaded obstacles, bounds, floor, styles."""
from __future__ import annotations

from typing import Any

import numpy as np

OBSTACLE_COLOR = "#9aa5b1"
#: directional light so spheres and boxes are shaded (depth), not flat discs
LIGHTING = dict(ambient=0.55, diffuse=0.75, specular=0.35, roughness=0.5, fresnel=0.1)
#: from behind the default camera, above (plotly clips each coordinate to +-1e5)
LIGHT_POS = dict(x=1e5, y=-1e5, z=1e5)
PATH_COLOR = "#d62728"
OPT_COLOR = "#111111"


def sphere_mesh(c: np.ndarray, r: float, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(V, 3)`` and triangles ``(T, 3)`` of a UV sphere."""
    th = np.linspace(0, np.pi, n // 2 + 1)
    ph = np.linspace(0, 2 * np.pi, n, endpoint=False)
    T, P = np.meshgrid(th, ph, indexing="ij")
    v = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1).reshape(-1, 3) * r + c
    rows, cols = len(th), len(ph)
    tri = []
    for i in range(rows - 1):
        for j in range(cols):
            a, b = i * cols + j, i * cols + (j + 1) % cols
            c2, d = a + cols, b + cols
            tri += [(a, b, d), (a, d, c2)]
    return v, np.array(tri)


def box_mesh(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(8, 3)`` and the 12 triangles of an axis-aligned box."""
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tri = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return v, np.array(tri)


def merged_mesh(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    vs, ts, off = [], [], 0
    for v, t in parts:
        vs.append(v)
        ts.append(t + off)
        off += len(v)
    return np.concatenate(vs), np.concatenate(ts)


def mesh_trace(v: np.ndarray, t: np.ndarray, name: str, color: str = OBSTACLE_COLOR, opacity: float = 1.0,
               **kw: Any) -> dict[str, Any]:
    """A shaded ``mesh3d`` trace (plain dict, plotly's JSON schema)."""
    return dict(type="mesh3d", x=v[:, 0], y=v[:, 1], z=v[:, 2], i=t[:, 0], j=t[:, 1], k=t[:, 2],
                color=color, opacity=opacity, flatshading=False, lighting=LIGHTING, lightposition=LIGHT_POS,
                name=name, showlegend=True, hoverinfo="name", **kw)


def obox_mesh(c: np.ndarray, r: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of an oriented box (centre, rotation local -> world, half sizes)."""
    v, t = box_mesh(-h, h)
    return v @ r.T + c, t


def cylinder_mesh(c: np.ndarray, r: np.ndarray, rad: float, hh: float, n: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a closed cylinder (axis = local z of ``r``, half height ``hh``)."""
    ph = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([rad * np.cos(ph), rad * np.sin(ph), np.zeros(n)], axis=1)
    v = np.concatenate([ring - [0, 0, hh], ring + [0, 0, hh], [[0, 0, -hh], [0, 0, hh]]])
    j = np.arange(n)
    k = (j + 1) % n
    tri = np.concatenate([np.stack([j, k, n + k], 1), np.stack([j, n + k, n + j], 1),
                          np.stack([np.full(n, 2 * n), k, j], 1), np.stack([np.full(n, 2 * n + 1), n + j, n + k], 1)])
    return v @ r.T + c, tri


def capsule_mesh(p0: np.ndarray, p1: np.ndarray, rad: float, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a capsule: a sphere of radius ``rad`` split at its equator, the halves moved
    to the segment's end points (the band between them is the cylinder)."""
    v, t = sphere_mesh(np.zeros(3), rad, n)
    d = p1 - p0
    length = float(np.linalg.norm(d))
    z = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
    a = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(a, z)
    x /= np.linalg.norm(x)
    rot = np.column_stack([x, np.cross(z, x), z])
    up = v[:, 2] >= 0.0  # the half toward p1 (the rings lie at constant local z, the equator's at +6e-17 r)
    v = v @ rot.T
    return np.where(up[:, None], v + p1, v + p0), t


def obstacle_traces(obs: Any, s: float, dim: int = 3) -> list[dict[str, Any]]:
    """Every obstacle of an :class:`~armplan.geometry.Obstacles` set (spheres, boxes, oriented boxes,
    cylinders, capsules, mesh triangles), scaled by ``1/s``: one trace of the solid kinds, one of the meshes."""
    parts = [sphere_mesh(c / s, r / s) for c, r in zip(obs.sphere_centers, obs.sphere_radii)]
    parts += [box_mesh((c - h) / s, (c + h) / s) for c, h in zip(obs.box_centers, obs.box_half)]
    if dim == 3 and getattr(obs, "dim", 3) == 3:
        parts += [obox_mesh(c / s, r, h / s) for c, r, h in zip(obs.obox_centers, obs.obox_rot, obs.obox_half)]
        parts += [cylinder_mesh(c / s, r, rad / s, hh / s)
                  for c, r, rad, hh in zip(obs.cyl_centers, obs.cyl_rot, obs.cyl_radius, obs.cyl_half)]
        parts += [capsule_mesh(a / s, b / s, rad / s) for a, b, rad in zip(obs.cap_p0, obs.cap_p1, obs.cap_radius)]
    out = []
    if parts:
        v, t = merged_mesh(parts)
        out.append(mesh_trace(v, t, f"obstacles ({len(parts)})"))
    if dim == 3 and getattr(obs, "n_triangles", 0):
        nt = obs.n_triangles
        v = np.stack([obs.tri_a, obs.tri_b, obs.tri_c], axis=1).reshape(-1, 3) / s
        out.append(mesh_trace(v, np.arange(3 * nt).reshape(nt, 3), f"mesh triangles ({nt})", opacity=0.85))
    return out


def box_edges(lo: np.ndarray, hi: np.ndarray, name: str = "bounds") -> dict[str, Any]:
    """Wire frame of the bounds (a scatter3d polyline with gaps)."""
    c = [np.array([x, y, z]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    edges = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]
    pts: list[Any] = []
    for a, b in edges:
        pts += [c[a], c[b], [None] * 3]
    x, y, z = ([p[i] for p in pts] for i in range(3))
    return dict(type="scatter3d", mode="lines", x=x, y=y, z=z, name=name, hoverinfo="skip",
                line=dict(color="#8c8c8c", width=2, dash="dash"))


def floor_trace(lo: np.ndarray, hi: np.ndarray, z: float, name: str = "floor") -> dict[str, Any]:
    """A flat square at height ``z`` spanning ``lo..hi`` in x and y (depth cue and ground)."""
    v = np.array([[lo[0], lo[1], z], [hi[0], lo[1], z], [hi[0], hi[1], z], [lo[0], hi[1], z]])
    return dict(type="mesh3d", x=v[:, 0], y=v[:, 1], z=v[:, 2], i=[0, 0], j=[1, 2], k=[2, 3],
                color="#d9cbb0", opacity=1.0, name=name, hoverinfo="skip", showlegend=True,
                lighting=dict(ambient=0.9, diffuse=0.1, specular=0.0))


def scene_layout(lo: np.ndarray, hi: np.ndarray, units: str) -> dict[str, Any]:
    """A 3-D scene with true proportions (``aspectmode='data'``) and labelled axes."""
    u = "" if units == "unit" else f" ({units})"
    ax = lambda n, a, b: dict(title=dict(text=n + u), range=[a, b], backgroundcolor="#f4f6f8",  # noqa: E731
                              gridcolor="#ffffff", showbackground=True)
    return dict(xaxis=ax("x", lo[0], hi[0]), yaxis=ax("y", lo[1], hi[1]), zaxis=ax("z", lo[2], hi[2]),
                aspectmode="data", camera=dict(eye=dict(x=1.25, y=-1.25, z=0.75)))
