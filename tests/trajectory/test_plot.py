"""The trajectory plot writes a PNG."""
from __future__ import annotations

import numpy as np

from armplan.trajectory.quintic import quintic_trajectory
from armplan.viz.trajectory import plot_trajectory


def test_plot_png(tmp_path):
    rng = np.random.default_rng(0)
    s = quintic_trajectory(np.cumsum(rng.uniform(-0.5, 0.5, (5, 6)), axis=0)).sample_uniform(0.02)
    s = s.with_tau(rng.normal(size=s.q.shape) * 1000)
    out = plot_trajectory(s, tmp_path / "traj.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out2 = plot_trajectory({"t": s.t, "q": s.q}, tmp_path / "q.png")   # derivatives by differences
    assert out2.stat().st_size > 1000
