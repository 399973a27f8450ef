"""Joint-trajectory curves (paper Figs. 11-12): position, velocity, acceleration, jerk, torque."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._io import prepare_output
from ..errors import InputError

__all__ = ["plot_trajectory"]


def _get(traj: Any, key: str) -> np.ndarray | None:
    v = traj.get(key) if isinstance(traj, dict) else getattr(traj, key, None)
    return None if v is None else np.asarray(v, dtype=float)


def plot_trajectory(traj: Any, path: str | Path, title: str = "joint trajectory",
                    degrees: bool = True, model: Any = None) -> Path:
    """Write a PNG with one small plot per quantity (rows: q, qd, qdd, jerk, tau when present) and
    joint (columns J1..J6), each with its limits as dashed red lines.

    ``traj`` is a :class:`~armplan.trajectory.quintic.TrajectorySamples` or a dict with ``t``,
    ``q`` and optionally ``qd``, ``qdd``, ``jerk``, ``tau`` (SI; missing derivatives are taken by
    finite differences). The limits are ``model``'s (:func:`armplan.trajectory.limits.model_limits`;
    the FANUC R-2000iC/165F reference values when None; jerk limits are estimates, reported only),
    torques against the actuator peak limits. Angles are shown in degrees when ``degrees`` (data
    stay SI). Returns the path.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from ..trajectory import default_actuator_limits
    from ..trajectory.limits import model_limits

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
    lim = model_limits(model)
    # a prismatic joint (a linear track) is drawn in mm (degrees of a length would be a wrong picture)
    kinds = getattr(getattr(model, "chain", None), "kinds", None)  # no model: the FANUC reference, all revolute
    pris = (np.zeros(q.shape[1]) if kinds is None else np.asarray(kinds))[: q.shape[1]] == 1
    scale = np.where(pris, 1e3, 180.0 / np.pi) if degrees else np.ones(len(pris))
    f = (lambda x: np.asarray(x, dtype=float) * scale[: np.shape(x)[-1]])  # noqa: E731
    u = "deg" if degrees else "rad"
    if pris.any():
        u += ("; mm" if degrees else "; m") + " for J" + ",".join(str(j + 1) for j in np.flatnonzero(pris))
    panels = [(f(q), f"position\n({u})", f(lim.pos_min), f(lim.pos_max)),
              (f(qd), f"velocity\n({u}/s)", -f(lim.vel), f(lim.vel)),
              (f(qdd), f"acceleration\n({u}/s²)", -f(lim.acc), f(lim.acc)),
              (f(jerk), f"jerk\n({u}/s³)", -f(lim.jerk), f(lim.jerk))]
    if tau is not None:
        peak = default_actuator_limits(model).tau_peak / 1000.0
        panels.append((tau / 1000.0, "torque\n(kN·m" + (u[u.index(";"):].replace("mm", "kN").replace(" m ", " kN ")
                                                        if pris.any() else "") + ")", -peak, peak))
    nj = q.shape[1]
    fig, axes = plt.subplots(len(panels), nj, figsize=(2.5 * nj + 1, 1.9 * len(panels) + 0.8), sharex=True,
                             squeeze=False)
    for r, (y, label, lo, hi) in enumerate(panels):
        for j in range(nj):
            ax = axes[r, j]
            ax.plot(t, y[:, j], lw=1.3, color=f"C{j}")
            if j < len(lo):
                for v in (lo[j], hi[j]):
                    ax.axhline(v, color="#c00000", ls="--", lw=0.9)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if r == 0:
                ax.set_title(f"J{j + 1}", color=f"C{j}", fontsize=10)
            if j == 0:
                ax.set_ylabel(label, fontsize=8)
            if r == len(panels) - 1:
                ax.set_xlabel("time (s)", fontsize=8)
    fig.suptitle(title + " (dashed red: limits)", fontsize=10)
    fig.tight_layout()
    out = prepare_output(path, "path")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
