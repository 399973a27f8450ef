"""Plots of a benchmark campaign (PNG, matplotlib Agg): paths, convergence, box plots.

* ``paths_<world>.png``: the median-length successful run of every planner over the world
  (circles/spheres drawn), like the paper's Figs. 2-4; the exact optimum is dashed for 2-D circle
  worlds.
* ``convergence_<world>.png``: best fitness per iteration, median and 25-75 % band over seeds, for
  planners that record a history (population planners); runs that stopped early contribute
  only up to their last iteration.
* ``box_<world>.png``: box plots of path length (successful runs) and wall time (all runs).
"""
from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .._io import prepare_output


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt

    return plt


def _slug(s: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", s)


def _draw_world(ax: Any, world: Any) -> None:
    from matplotlib.patches import Circle, Rectangle

    obs = world.obstacles
    if world.dim == 2:
        for c, r in zip(obs.sphere_centers, obs.sphere_radii):
            ax.add_patch(Circle(c, r, color="0.6", alpha=0.6, lw=0))
        for c, h in zip(obs.box_centers, obs.box_half):
            ax.add_patch(Rectangle(c - h, *(2 * h), color="0.6", alpha=0.6, lw=0))
        from .world import _pad

        plo, phi = _pad(world.lower, world.upper)  # room for the start and goal markers at the corners
        ax.set_xlim(plo[0], phi[0])
        ax.set_ylim(plo[1], phi[1])
        ax.set_aspect("equal")
    else:
        from .world import shaded_spheres

        shaded_spheres(ax, obs.sphere_centers, obs.sphere_radii, alpha=0.6)
        for c, h in zip(obs.box_centers, obs.box_half):
            lo, hi = c - h, c + h
            for x in (lo[0], hi[0]):
                for y in (lo[1], hi[1]):
                    ax.plot([x, x], [y, y], [lo[2], hi[2]], color="0.5", lw=0.6)
        ax.set_xlim(world.lower[0], world.upper[0])
        ax.set_ylim(world.lower[1], world.upper[1])
        ax.set_zlim(world.lower[2], world.upper[2])
        ax.set_box_aspect(world.upper - world.lower)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if world.dim == 3:
        ax.set_zlabel("z")
    s, g = world.start, world.goal
    ax.scatter(*s, color="green", marker="o", zorder=5, label="start", clip_on=False)
    ax.scatter(*g, color="red", marker="*", s=80, zorder=5, label="goal", clip_on=False)


def plot_campaign(campaign: Any, outdir: str | Path) -> list[Path]:
    """Write the campaign's plots into ``outdir``; returns the files written."""
    from ..world import load_world

    plt = _plt()
    out = prepare_output(outdir, "outdir", directory=True)
    rows = campaign.rows()
    order = campaign.order
    worlds = {t.world_name: t.world for t in campaign.tasks}
    files: list[Path] = []
    by: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[r["world"]][r["label"]].append(r)
    for wname, per in by.items():
        world = load_world(worlds[wname])
        labels = [p for p in order if p in per]
        # -- paths
        fig = plt.figure(figsize=(7, 6.5))
        ax = fig.add_subplot(111, projection="3d" if world.dim == 3 else None)
        _draw_world(ax, world)
        if world.dim == 2 and not world.obstacles.n_boxes and not world.is_arm:
            from ..optimum import shortest_path

            L, poly = shortest_path(world)
            if len(poly):
                ax.plot(*poly.T, "k--", lw=1.2, label=f"optimum ({L:.3f})")
        for i, lab in enumerate(labels):
            ok = sorted((r for r in per[lab] if r["success"] and r["path"]), key=lambda r: r["length"])
            if not ok:
                continue
            r = ok[len(ok) // 2]
            p = np.asarray(r["path"], dtype=float)
            ax.plot(*p.T, "-o", ms=3, lw=1.4, color=f"C{i}", label=f"{lab} ({r['length']:.3f}, {len(p)} nodes)")
        ax.set_title(f"{wname}: median-length path of each planner")
        ax.legend(fontsize=7, loc="upper left")
        f = out / f"paths_{_slug(wname)}.png"
        fig.savefig(f, dpi=110, bbox_inches="tight")
        plt.close(fig)
        files.append(f)
        # -- convergence
        hist = {lab: [np.asarray(r["history"], dtype=float) for r in per[lab] if r["history"]] for lab in labels}
        hist = {k: v for k, v in hist.items() if v and max(len(h) for h in v) > 1}
        if hist:
            fig, ax = plt.subplots(figsize=(7, 4.5))
            for i, lab in enumerate(labels):
                if lab not in hist:
                    continue
                hs = hist[lab]
                n = max(len(h) for h in hs)
                M = np.full((len(hs), n), np.nan)
                for j, h in enumerate(hs):
                    M[j, :len(h)] = h
                with np.errstate(all="ignore"):
                    med = np.nanmedian(M, axis=0)
                    q1, q3 = np.nanpercentile(M, 25, axis=0), np.nanpercentile(M, 75, axis=0)
                it = np.arange(1, n + 1)
                ax.plot(it, med, color=f"C{i}", label=f"{lab} (median of {len(hs)})")
                ax.fill_between(it, q1, q3, color=f"C{i}", alpha=0.2)
            ax.set_yscale("log")
            ax.set_xlabel("iteration")
            ax.set_ylabel("best fitness")
            ax.set_title(f"{wname}: convergence (median, 25-75% band)")
            ax.legend(fontsize=8)
            f = out / f"convergence_{_slug(wname)}.png"
            fig.savefig(f, dpi=110, bbox_inches="tight")
            plt.close(fig)
            files.append(f)
        # -- box plots
        fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
        L = [[r["length"] for r in per[lab] if r["success"]] for lab in labels]
        T = [[r["time_s"] for r in per[lab]] for lab in labels]
        axs[0].boxplot([x if x else [np.nan] for x in L], tick_labels=labels)
        axs[0].set_ylabel("path length (successful runs)")
        axs[1].boxplot(T, tick_labels=labels)
        axs[1].set_ylabel("wall time [s]")
        axs[1].set_yscale("log")
        for a in axs:
            a.tick_params(axis="x", rotation=45, labelsize=8)
        fig.suptitle(f"{wname}: length and time over seeds")
        fig.tight_layout()
        f = out / f"box_{_slug(wname)}.png"
        fig.savefig(f, dpi=110, bbox_inches="tight")
        plt.close(fig)
        files.append(f)
    return files
