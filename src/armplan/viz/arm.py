"""Draw the arm among the obstacles (the paper's Figs. 8-10). Printed lengths are millimetres."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._io import prepare_output
from .world import _mpl, draw_world


#: Dark2 without its orange, plus cyan
POSE_COLORS = ("#1b9e77", "#7570b3", "#e7298a", "#66a61e", "#a6761d", "#666666", "#e6ab02", "#17becf")


def arm_skeleton(model: Any, q: np.ndarray, frame: str | None = None) -> np.ndarray:
    """``(n, 9, 3)`` polyline of the arm for configurations ``(n, 6)``: base, J1..J6 link origins, flange.

    The capsule segments of each link are appended so the polyline follows the real envelope.
    """
    from ..robot.kinematics import fk

    q = np.atleast_2d(q)
    T = fk(model, q, frame)  # (n, 7, 4, 4)
    base = np.broadcast_to(model.frame(frame)[:3, 3], (len(q), 3))
    return np.concatenate([base[:, None, :], T[:, :, :3, 3]], axis=1)


def _capsule_segments(model: Any, q: np.ndarray, frame: str | None) -> list[tuple[np.ndarray, np.ndarray, float]]:
    from ..robot.kinematics import fk

    T = fk(model, q[None, :], frame)[0]
    base = model.frame(frame)
    caps = model.capsules
    out = []
    for i in range(len(caps)):
        M = base if caps.link[i] < 0 else T[caps.link[i]]
        a = M[:3, :3] @ caps.p0[i] + M[:3, 3]
        b = M[:3, :3] @ caps.p1[i] + M[:3, 3]
        out.append((a, b, float(caps.radius[i])))
    return out


def plot_arm_plan(problem: Any, result: Any, file: str | Path, every: int = 1) -> Path:
    """PNG: obstacles, the flange path and the arm's capsules at each joint waypoint."""
    plt = _mpl()
    world = problem.world
    fig = plt.figure(figsize=(10, 7))
    ax = fig.add_subplot(111, projection="3d")
    paths = {}
    if result.success:
        paths[f"{result.planner} flange path"] = result.path
    if world.reference_path is not None:
        paths[f"reference ({world.reference_source})"] = world.reference_path
    arm = getattr(problem, "arm", problem)  # a joint-space problem: its arm problem has the flange ends
    draw_world(ax, world, paths, shadows=False, ends=(arm.start, arm.goal))  # the floor is the robot's
    model = problem.robot
    frame = world.frame
    jp = result.joint_path if result.success else None
    if jp is not None:
        jp = np.asarray(jp)
        # the flange along the real joint motion (not just the straight Cartesian chords)
        from ..robot.kinematics import fk

        t = np.linspace(0, 1, 12)[:-1]
        dense = np.concatenate([a + t[:, None] * (b - a) for a, b in zip(jp[:-1], jp[1:])] + [jp[-1:]])
        fl = fk(model, dense, frame)[:, -1, :3, 3] / world.scale
        ax.plot(*fl.T, color="k", lw=0.8, ls="--", label="flange along the joint motion")
        poses = jp[::every]
        # colours unlike the paths' (C0 blue, C1 orange) and the goal's red; tab20 past eight poses
        cols = POSE_COLORS if len(poses) <= len(POSE_COLORS) else [plt.get_cmap("tab20")(i % 20) for i in range(len(poses))]
        pts = [world.lower / world.scale, world.upper / world.scale]
        for k, q in enumerate(poses):
            # distinct colours, a number at the flange and a legend entry: which pose is which
            col = cols[k]
            sk = arm_skeleton(model, q, frame)[0] / world.scale
            ax.plot(*sk.T, color=col, lw=1.0, marker=".", ms=3, label=f"pose {k + 1} (waypoint {k * every + 1})")
            for a, b, r in _capsule_segments(model, q, frame):
                seg = np.stack([a, b]) / world.scale
                pts.extend(seg)
                ax.plot(*seg.T, color=col, lw=max(1.0, r * 25), alpha=0.55, solid_capstyle="round")
            ax.text(*sk[-1], f" {k + 1}", color=col, fontsize=10, fontweight="bold", zorder=10)
        # the arm's base sits below the planning region of fanuc_world worlds: show all of it
        pts = np.array(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        # the floor the robot stands on (its base frame's height), a depth cue for everything above
        zf = float(model.frame(frame)[2, 3]) / world.scale
        lo[2] = min(lo[2], zf)
        X, Y = np.meshgrid([lo[0], hi[0]], [lo[1], hi[1]])
        ax.plot_surface(X, Y, np.full_like(X, zf), color=(0.85, 0.79, 0.69), alpha=0.45, linewidth=0, shade=False)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
    u = world.units
    ax.set_xlabel(f"x ({u})")
    ax.set_ylabel(f"y ({u})")
    ax.set_zlabel(f"z ({u})")
    title = world.name
    if result.success:
        title += f": {result.planner}, flange path {result.length / world.scale:.0f} {u}"
        c = result.extras.get("clearance_m")
        if c is not None:
            title += f", whole-arm clearance {c / world.scale:.0f} {u}"
    else:
        title += f": {result.planner} found no path ({result.status.value})"
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    if jp is None:  # equal aspect so the scene is not distorted
        ax.set_box_aspect(world.upper - world.lower)
    out = prepare_output(file, "file")
    fig.savefig(out, dpi=120, bbox_inches="tight")  # tight_layout cannot place 3-D axes
    plt.close(fig)
    return out
