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


def obstacle_traces(obs: Any, s: float, dim: int = 3) -> list[dict[str, Any]]:
    """Spheres and boxes of an :class:`~armplan.geometry.Obstacles` set, scaled by ``1/s``, one trace."""
    parts = [sphere_mesh(c / s, r / s) for c, r in zip(obs.sphere_centers, obs.sphere_radii)]
    parts += [box_mesh((c - h) / s, (c + h) / s) for c, h in zip(obs.box_centers, obs.box_half)]
    if not parts:
        return []
    v, t = merged_mesh(parts)
    return [mesh_trace(v, t, f"obstacles ({len(parts)})")]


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
