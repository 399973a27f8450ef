"""The static pictures: labels, markers inside the axes, the optimum, shaded spheres, numbered arm
poses with a key and a floor, limit lines on the joint curves (figures inspected before closing)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from armplan.world import load_world  # noqa: E402


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions close, kept for inspection."""
    kept = []
    real = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: kept.append(fig))
    yield kept
    for f in kept:
        real(f)


def test_2d_picture_labels_markers_optimum(tmp_path, figures):
    from armplan.optimum import shortest_path_length
    from armplan.viz.world import plot_paths

    w = load_world("2d-dense")
    plot_paths(w, {}, tmp_path / "p.png")
    ax = figures[0].axes[0]
    assert ax.get_xlabel() == "x" and ax.get_ylabel() == "y"
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for p in (w.start, w.goal):  # strictly inside, with room for the marker
        assert x0 < p[0] - 1 and p[0] + 1 < x1 and y0 < p[1] - 1 and p[1] + 1 < y1
    labels = [ln.get_label() for ln in ax.get_lines()]
    opt = [lab for lab in labels if lab.startswith("exact optimum")]
    assert opt and f"{shortest_path_length(w):.4g}" in opt[0]


def test_3d_spheres_are_shaded(tmp_path, figures):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from armplan.viz.world import plot_paths

    w = load_world("3d-moderate")
    plot_paths(w, {}, tmp_path / "p.png")
    ax = figures[0].axes[0]
    surfs = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(surfs) == len(w.obstacles.sphere_radii)
    # shading: one sphere's faces have several brightnesses, not one flat grey
    fc = surfs[0].get_facecolor()[:, :3].sum(axis=1)
    assert fc.max() - fc.min() > 0.3
    assert ax.get_zlabel() == "z"


def test_arm_picture_numbered_poses_key_and_floor(tmp_path, figures):
    from armplan.problem import make_problem
    from armplan.result import PlanResult, Status
    from armplan.robot import fk
    from armplan.viz.arm import plot_arm_plan

    p = make_problem("arm-seed")
    m = p.robot
    q0 = np.asarray(m.mid, dtype=float)
    jp = np.array([q0, q0 + [0.6, -0.3, 0.3, 0.4, 0.3, 0.2], q0 + [-1.2, 0.1, 0.1, 0.9, -0.2, 0.5]])
    path = fk(m, jp, p.world.frame)[:, 6, :3, 3]
    r = PlanResult(success=True, status=Status.EXACT, message="", planner="test", path=path,
                   length=float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), extras={"joint_path": jp})
    plot_arm_plan(p, r, tmp_path / "a.png")
    ax = figures[0].axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert [lab for lab in labels if lab.startswith("pose ")] == [f"pose {k} (waypoint {k})" for k in (1, 2, 3)]
    assert sorted(t.get_text().strip() for t in ax.texts) == ["1", "2", "3"]
    colours = {tuple(ln.get_color()) for ln in ax.get_lines() if ln.get_label().startswith("pose ")}
    assert len(colours) == 3
    zf = float(m.frame(p.world.frame)[2, 3]) * 1e3
    assert ax.get_zlim()[0] <= zf + 1e-6  # the floor at the base is in view


def test_joint_curves_have_limit_lines(tmp_path, figures):
    from armplan.robot import load_robot
    from armplan.trajectory.limits import model_limits
    from armplan.trajectory.quintic import quintic_trajectory
    from armplan.viz.trajectory import plot_trajectory

    m = load_robot("fanuc_r2000ic_165f")
    s = quintic_trajectory(np.array([np.zeros(6), np.full(6, 0.5)]), model=m).sample_uniform(0.02)
    plot_trajectory(s, tmp_path / "t.png", model=m)
    axes = np.array(figures[0].axes).reshape(4, 6)  # q, qd, qdd, jerk (no torque given) x J1..J6
    vel_j2 = sorted(ln.get_ydata()[0] for ln in axes[1, 1].get_lines()[1:])
    assert vel_j2 == pytest.approx([-np.degrees(model_limits(m).vel[1]), np.degrees(model_limits(m).vel[1])])
    assert axes[0, 0].get_title() == "J1"
