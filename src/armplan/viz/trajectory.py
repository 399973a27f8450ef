"""Joint-trajectory curves (paper Figs. 11-12): position, velocity, acceleration, jerk, torque."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["plot_trajectory"]


def _get(traj: Any, key: str) -> np.ndarray | None:
    v = traj.get(key) if isinstance(traj, dict) else getattr(traj, key, None)
    return None if v is None else np.asarray(v, dtype=float)


def plot_trajectory(traj: Any, path: str | Path, title: str = "joint trajectory",
                    degrees: bool = True) -> Path:
    """Write a PNG with one panel per quantity (q, qd, qdd, jerk, tau when present), 6 joints each.

    ``traj`` is a :class:`~armplan.trajectory.quintic.TrajectorySamples` or a dict with ``t``,
    ``q`` and optionally ``qd``, ``qdd``, ``jerk``, ``tau`` (SI; missing derivatives are taken by
    finite differences). Angles are shown in degrees when ``degrees`` (data stay SI). Returns the path.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    t = _get(traj, "t")
    q = _get(traj, "q")
    if t is None or q is None or q.ndim != 2 or q.shape[0] != len(t):
        raise InputError("traj: needs t (K,) and q (K, 6)")
    qd = _get(traj, "qd")
    qd = np.gradient(q, t, axis=0) if qd is None else qd
    qdd = _get(traj, "qdd")
    qdd = np.gradient(qd, t, axis=0) if qdd is None else qdd
    jerk = _get(traj, "jerk")
    jerk = np.gradient(qdd, t, axis=0) if jerk is None else jerk
    tau = _get(traj, "tau")
    f = np.degrees if degrees else (lambda x: x)
    u = "deg" if degrees else "rad"
    panels = [(f(q), f"position ({u})"), (f(qd), f"velocity ({u}/s)"), (f(qdd), f"acceleration ({u}/s²)"),
              (f(jerk), f"jerk ({u}/s³)")]
    if tau is not None:
        panels.append((tau / 1000.0, "torque (kN·m)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, (y, label) in zip(axes, panels):
        for j in range(y.shape[1]):
            ax.plot(t, y[:, j], lw=1.2, label=f"J{j + 1}")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 1.35))
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title, y=0.995)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
