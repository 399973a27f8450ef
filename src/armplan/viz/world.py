"""Draw a point world (2-D or 3-D) with one or more paths. Lengths in the world file's units."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from ..world import World


def _mpl():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def draw_world(ax, world: World, paths: Mapping[str, np.ndarray] | None = None, title: str | None = None) -> None:
    """Draw ``world`` and ``paths`` (name -> (n, dim) SI array) on a matplotlib axes (2-D or 3-D)."""
    s = world.scale
    obs = world.obstacles
    lo, hi = world.lower / s, world.upper / s
    if world.dim == 2:
        from matplotlib.patches import Circle, Rectangle

        for c, r in zip(obs.sphere_centers / s, obs.sphere_radii / s):
            ax.add_patch(Circle(c, r, color="0.55", alpha=0.8, lw=0))
        for c, h in zip(obs.box_centers / s, obs.box_half / s):
            ax.add_patch(Rectangle(c - h, *(2 * h), color="0.55", alpha=0.8, lw=0))
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
    else:
        u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
        for c, r in zip(obs.sphere_centers / s, obs.sphere_radii / s):
            ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                            c[2] + r * np.cos(v), color="0.6", alpha=0.35, linewidth=0)
        for c, h in zip(obs.box_centers / s, obs.box_half / s):
            _box3d(ax, c - h, c + h)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
    for i, (name, p) in enumerate((paths or {}).items()):
        p = np.asarray(p) / s
        ax.plot(*p.T, "-o", ms=3, lw=1.6, label=name, color=f"C{i}")
    st, gl = world.start / s, world.goal / s
    ax.plot(*[[x] for x in st], "s", color="green", ms=8, label="start")
    ax.plot(*[[x] for x in gl], "*", color="red", ms=12, label="goal")
    ax.set_title(title or world.name)
    ax.legend(loc="best", fontsize=7)


def _box3d(ax, lo: np.ndarray, hi: np.ndarray) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    x = [lo[0], hi[0]]
    y = [lo[1], hi[1]]
    z = [lo[2], hi[2]]
    v = np.array([[x[i], y[j], z[k]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    ax.add_collection3d(Poly3DCollection([v[f] for f in faces], color="0.6", alpha=0.35))


def plot_paths(world: World, paths: Mapping[str, np.ndarray], file: str | Path, title: str | None = None) -> Path:
    """Write a PNG of ``world`` with ``paths``; returns the file path."""
    plt = _mpl()
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(111, projection="3d" if world.dim == 3 else None)
    draw_world(ax, world, paths, title)
    fig.tight_layout()
    out = Path(file)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
