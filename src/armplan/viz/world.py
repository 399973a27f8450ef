"""Draw a point world (2-D or 3-D) with one or more paths. Lengths in the world file's units.

3-D spheres are shaded surfaces under one light (so their depth reads), 2-D axes are labelled,
the limits leave room so the start and goal markers at the corners are drawn whole, and 2-D point worlds
show the exact optimum (:func:`armplan.optimum.shortest_path`) dashed.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from .._io import prepare_output
from ..world import World

#: light from the upper left, in front of the default 3-D view (matplotlib's LightSource angles)
LIGHT = (315.0, 45.0)
SPHERE_RGB = (0.55, 0.62, 0.70)


def _mpl():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def shaded_spheres(ax, centers: np.ndarray, radii: np.ndarray, alpha: float = 0.9) -> None:
    """Spheres as lit surfaces (shading gives their depth; flat grey discs do not)."""
    from matplotlib.colors import LightSource

    ls = LightSource(*LIGHT)
    u, v = np.mgrid[0:2 * np.pi:36j, 0:np.pi:18j]
    for c, r in zip(centers, radii):
        ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                        color=SPHERE_RGB, alpha=alpha, linewidth=0, antialiased=True, shade=True, lightsource=ls)


def _pad(lo: np.ndarray, hi: np.ndarray, f: float = 0.04) -> tuple[np.ndarray, np.ndarray]:
    d = f * (hi - lo)
    return lo - d, hi + d


def draw_world(ax, world: World, paths: Mapping[str, np.ndarray] | None = None, title: str | None = None,
               optimum: bool = True, shadows: bool = True, ends: tuple | None = None) -> None:
    """Draw ``world`` and ``paths`` (name -> (n, dim) SI array) on a matplotlib axes (2-D or 3-D).

    ``optimum``: on 2-D point worlds, draw the exact shortest path dashed with its length.
    ``shadows``: on 3-D worlds, draw each path's shadow on the bottom of the bounds (a depth cue).
    ``ends``: the start and goal points (SI) to mark, default the world's (an arm world whose ends are
    joint configurations has none: the caller passes their flange points).
    """
    s = world.scale
    obs = world.obstacles
    lo, hi = world.lower / s, world.upper / s
    u = "" if world.units == "unit" else f" ({world.units})"
    if world.dim == 2:
        from matplotlib.patches import Circle, Rectangle

        ax.add_patch(Rectangle(lo, *(hi - lo), fill=False, ls="--", lw=0.8, color="0.5"))
        for c, r in zip(obs.sphere_centers / s, obs.sphere_radii / s):
            ax.add_patch(Circle(c, r, color="0.55", alpha=0.8, lw=0))
        for c, h in zip(obs.box_centers / s, obs.box_half / s):
            ax.add_patch(Rectangle(c - h, *(2 * h), color="0.55", alpha=0.8, lw=0))
        plo, phi = _pad(lo, hi)
        ax.set_xlim(plo[0], phi[0])
        ax.set_ylim(plo[1], phi[1])
        ax.set_aspect("equal")
        from ..optimum import exact_applies, shortest_path

        if optimum and exact_applies(world):
            L, poly = shortest_path(world)
            if np.isfinite(L) and len(poly):
                ax.plot(*(np.asarray(poly) / s).T, "--", color="k", lw=1.3, label=f"exact optimum ({L / s:.4g})")
    else:
        shaded_spheres(ax, obs.sphere_centers / s, obs.sphere_radii / s)
        for c, h in zip(obs.box_centers / s, obs.box_half / s):
            _box3d(ax, c - h, c + h)
        _shapes3d(ax, obs, s)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)  # true proportions: spheres stay round
        ax.set_zlabel("z" + u)
    ax.set_xlabel("x" + u)
    ax.set_ylabel("y" + u)
    for i, (name, p) in enumerate((paths or {}).items()):
        p = np.asarray(p) / s
        ax.plot(*p.T, "-o", ms=3, lw=1.6, label=name, color=f"C{i}", zorder=4)
        if world.dim == 3 and shadows:  # its shadow on the floor of the bounds: where the path passes in depth
            ax.plot(p[:, 0], p[:, 1], np.full(len(p), lo[2]), ":", lw=1.0, color=f"C{i}", alpha=0.7)
    st, gl = ends if ends is not None else (world.start, world.goal)
    if st is not None:
        ax.plot(*[[x] for x in np.asarray(st) / s], "s", color="green", ms=8, label="start", zorder=5, clip_on=False)
    if gl is not None:
        ax.plot(*[[x] for x in np.asarray(gl) / s], "*", color="red", ms=12, label="goal", zorder=5, clip_on=False)
    ax.set_title(title or world.name)
    ax.legend(loc="best", fontsize=7)


def _shapes3d(ax, obs, s: float) -> None:
    """Oriented boxes, cylinders and capsules (file units ``1 / s``)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    shade = [0.55, 0.85, 0.65, 0.75, 0.6, 0.8]
    for c, r, h in zip(obs.obox_centers, obs.obox_rot, obs.obox_half):
        v = np.array([c + r @ (h * [i, j, k]) for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) / s
        ax.add_collection3d(Poly3DCollection([v[f] for f in faces], facecolors=[(k * .9, k * .95, k) for k in shade],
                                             edgecolor="0.35", lw=0.4, alpha=0.8))
    th = np.linspace(0, 2 * np.pi, 33)
    tubes = [(c - hh * r[:, 2], c + hh * r[:, 2], rad, r) for c, r, rad, hh in
             zip(obs.cyl_centers, obs.cyl_rot, obs.cyl_radius, obs.cyl_half)]
    for p0, p1, rad in zip(obs.cap_p0, obs.cap_p1, obs.cap_radius):
        ax_ = p1 - p0
        z = ax_ / np.linalg.norm(ax_) if np.linalg.norm(ax_) > 0 else np.array([0.0, 0.0, 1.0])
        x = np.cross(z, [1.0, 0, 0]) if abs(z[0]) < 0.9 else np.cross(z, [0, 1.0, 0])
        x /= np.linalg.norm(x)
        tubes.append((p0, p1, rad, np.stack([x, np.cross(z, x), z], 1)))
        shaded_spheres(ax, np.stack([p0, p1]) / s, np.array([rad, rad]) / s, alpha=0.8)
    for p0, p1, rad, r in tubes:
        ring = rad * (np.cos(th)[:, None] * r[:, 0] + np.sin(th)[:, None] * r[:, 1])
        X = np.stack([p0 + ring, p1 + ring]) / s
        ax.plot_surface(X[..., 0], X[..., 1], X[..., 2], color=(0.62, 0.66, 0.72), alpha=0.85, linewidth=0)
    for p0, p1, rad, r in tubes[:len(obs.cyl_radius)]:  # cylinder caps
        for p in (p0, p1):
            ring = p + rad * (np.cos(th)[:, None] * r[:, 0] + np.sin(th)[:, None] * r[:, 1])
            ax.add_collection3d(Poly3DCollection([ring / s], facecolors=[(0.7, 0.74, 0.8)], edgecolor="0.4", lw=0.3,
                                                 alpha=0.85))


def _box3d(ax, lo: np.ndarray, hi: np.ndarray) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x = [lo[0], hi[0]]
    y = [lo[1], hi[1]]
    z = [lo[2], hi[2]]
    v = np.array([[x[i], y[j], z[k]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    # one shade per face (lit from LIGHT), so the box's faces are told apart
    shade = [0.55, 0.85, 0.65, 0.75, 0.6, 0.8]
    ax.add_collection3d(Poly3DCollection([v[f] for f in faces], facecolors=[(k * .9, k * .95, k) for k in shade],
                                         edgecolor="0.35", lw=0.4, alpha=0.8))


def plot_paths(world: World, paths: Mapping[str, np.ndarray], file: str | Path, title: str | None = None) -> Path:
    """Write a PNG of ``world`` with ``paths``; returns the file path."""
    plt = _mpl()
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(111, projection="3d" if world.dim == 3 else None)
    draw_world(ax, world, paths, title)
    out = prepare_output(file, "file")
    if world.dim == 2:
        fig.tight_layout()
        fig.savefig(out, dpi=120)
    else:  # tight_layout cannot place 3-D axes; a tight bounding box keeps the labels
        fig.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return out
