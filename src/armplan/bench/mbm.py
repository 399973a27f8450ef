"""Joint-space planning benchmark on arm problems with joint-space ends: MotionBenchMaker and our own worlds.

One code path for every robot and problem set: a case is a :class:`~armplan.problems.joint.JointProblem`
(any URDF robot, joint-space start and goal); each planner plans it in the same process with the same
validity checker (the problem's rigorous continuous check; OMPL through armplan's motion validator) and the
same post-processing (validation, redundant-node removal, the problem's shortcut pass). Every returned path
is then checked by :func:`dense_check`, an independent dense sampling of the exact clearance kernel (no
bounds, no bisection: every joint line sampled so that no joint moves more than ``step`` between samples).

A case whose start or goal is not a valid state under the model (limits, obstacles with the margin, self
pairs) is **invalid**: reported separately, never counted as a failure or a success.

Figures per planner (and per scenario): valid cases, solved share, planning time median and 95th percentile
(the planner's ``time_s``: wall time, compilation excluded, warm; and the process CPU time of the same
call, which a busy machine inflates less), joint-path length (rad, Euclidean over the joints) median, and
the number of paths the dense check rejected (the target is 0).
"""
from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import planners
from ..errors import ArmplanError
from ..problems import JointProblem

#: rad: largest joint move between two samples of the dense check
DENSE_STEP = 0.002


@dataclass(frozen=True)
class Case:
    """One benchmark problem: its label and a factory of its joint problem (built lazily, once)."""

    scenario: str
    index: int
    build: Callable[[], JointProblem] = field(repr=False)


def dense_check(problem: JointProblem, q: np.ndarray, step: float = DENSE_STEP) -> tuple[bool, float, str]:
    """Independent check of a joint path ``q (n, dof)``: ends, limits, and the exact clearance (every capsule
    against every obstacle, every checked self pair: ``ArmCollision.clearance``) at samples along every joint
    line no more than ``step`` rad apart in any joint; valid when every sample keeps the margin.

    Returns ``(valid, smallest sampled clearance (m), reason)``.
    """
    q = np.asarray(q, dtype=float)
    arm = problem.arm
    if q.ndim != 2 or q.shape[1] != problem.dim or len(q) < 2:
        return False, float("nan"), f"joint path has shape {q.shape}"
    if np.abs(q[0] - problem.start).max() > 1e-9 or np.abs(q[-1] - problem.goal).max() > 1e-9:
        return False, float("nan"), "path does not join start and goal"
    if not arm.robot.within_limits(q).all():
        return False, float("nan"), "a node violates the joint limits"
    cmin = np.inf
    for i, (a, b) in enumerate(zip(q[:-1], q[1:])):
        n = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        # every entry measured (not ``robot_clearance``, which skips the self pairs that cannot be the minimum)
        c = arm.collision.clearances_urdf(arm.robot.to_urdf(a + s * (b - a))).min(axis=1)
        cmin = min(cmin, float(c.min()))
        if c.min() < arm.margin - 1e-9:
            k = int(np.argmin(c))
            return False, cmin, f"segment {i}: clearance {c[k]:.5f} m < margin {arm.margin:g} m at s = {s[k, 0]:.4f}"
    return True, cmin, ""


def run_case(problem: JointProblem, planner: Any, seed: int) -> dict[str, Any]:
    """Plan one case with one planner and check the path densely; one row of figures."""
    c0 = time.process_time()
    r = planner.solve(problem, seed)
    cpu = time.process_time() - c0
    row: dict[str, Any] = {"status": str(r.status.value), "success": bool(r.success), "time_s": float(r.time_s),
                           "cpu_s": cpu, "length_rad": float(r.length) if r.success else None,
                           "nodes": int(r.nodes) if r.success else None, "dense_ok": None, "dense_min_m": None}
    if isinstance(r.extras.get("samples"), dict):  # the compiled planner's motion checks and samples per phase
        row["samples"] = dict(r.extras["samples"])
    if r.success:
        ok, cmin, why = dense_check(problem, np.asarray(r.path))
        row.update(dense_ok=ok, dense_min_m=cmin, dense_reason=why)
        # the rigorous continuous check once more, outside the timed call (a planner may trust its own proof
        # log instead of proving its path twice: rrt_connect_compiled's ``reprove``)
        row["proof_ok"] = bool(problem.validate(np.asarray(r.path)))
    else:
        row["message"] = r.message
    return row


def endpoint_status(problem: JointProblem) -> str | None:
    """``None`` for a valid case, else why it is invalid (start or goal not a valid state)."""
    bad = problem.check_endpoints()
    return None if bad is None else bad[1]


def run(cases: Iterable[Case], planner_names: list[str], seed: int = 0, planner_params: dict[str, dict] | None = None,
        progress: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """Every case with every planner (same process, same problem object); rows with ``scenario``, ``index``,
    ``planner``, ``valid`` (False: invalid case, no planning) and the figures of :func:`run_case`.

    Each planner solves the first valid case once untimed first (compilation, caches: warm figures). A name
    ``planner@label`` runs ``planner`` with ``planner_params[name]`` under its own label.
    """
    pp = planner_params or {}
    # "name@label": the planner ``name`` under another label, with the parameters ``planner_params["name@label"]``
    pls = {n: planners.get(n.split("@")[0], **pp.get(n, {})) for n in planner_names}
    warm: set[str] = set()
    rows = []
    for case in cases:
        t0 = time.perf_counter()
        try:
            prob = case.build()
        except ArmplanError as e:  # e.g. a start beyond a joint limit: an invalid problem, not the end of the run
            prob, why = None, str(e)
        setup_s = time.perf_counter() - t0
        if prob is not None:
            why = endpoint_status(prob)
        base = {"scenario": case.scenario, "index": case.index, "setup_s": setup_s}
        if why is not None:
            rows.append({**base, "planner": None, "valid": False, "invalid_reason": why})
            if progress:
                progress(f"{case.scenario} {case.index}: invalid ({why})")
            continue
        for name, pl in pls.items():
            if name not in warm:
                pl.solve(prob, seed)
                warm.add(name)
            row = {**base, "planner": name, "valid": True, **run_case(prob, pl, seed)}
            rows.append(row)
            if progress:
                progress(f"{case.scenario} {case.index} {name}: {row['status']} {1e3 * row['time_s']:.1f} ms"
                         f" dense={'ok' if row['dense_ok'] else row['dense_ok']}")
    return rows


def random_cases(model: Any, n: int, seed: int = 0, scenario: str = "random", n_spheres: int = 3, n_boxes: int = 3,
                 margin: float = 0.0, **problem_kw: Any) -> list[Case]:
    """``n`` seeded worlds of our own making for any robot: spheres and boxes scattered within the robot's
    reach (radius and half sizes 5-15 % of the reach), start and goal two random configurations within the
    limits (not filtered: an invalid one counts as an invalid case). ``problem_kw`` go to the
    :class:`~armplan.problems.arm.ArmProblem` (default: the shortcut pass on, clearance at the nodes only)."""
    from ..geometry.obstacles import Obstacles
    from ..problems import ArmProblem
    from ..robot.kinematics import fk
    from ..world import World

    rng = np.random.default_rng(seed)
    reach = float(np.linalg.norm(fk(model, model.random_configurations(200, rng))[:, :, :3, 3], axis=2).max())
    kw = {"shortcut": True, "clearance": False, **problem_kw}
    out = []
    for i in range(n):
        sc = rng.uniform(-0.8, 0.8, (n_spheres, 3)) * reach
        bc = rng.uniform(-0.8, 0.8, (n_boxes, 3)) * reach
        obs = Obstacles(3, sc, rng.uniform(0.05, 0.15, n_spheres) * reach, bc,
                        rng.uniform(0.05, 0.15, (n_boxes, 3)) * reach)
        q = model.random_configurations(2, rng)
        z = np.zeros(3)
        w = World(name=f"{scenario}-{i}", description="armplan.bench.mbm.random_cases", dim=3, units="m", scale=1.0,
                  lower=-2 * reach * np.ones(3), upper=2 * reach * np.ones(3), start=z, goal=z, obstacles=obs,
                  robot=model.name, frame=None)
        out.append(Case(scenario, i, lambda w=w, q=q: JointProblem(ArmProblem(w, robot=model, margin=margin,
                                                                              start_q=q[0], goal_q=q[1], **kw))))
    return out


def world_cases(worlds: Iterable[str], **problem_kw: Any) -> list[Case]:
    """Bundled or file arm worlds (e.g. the FANUC's ``arm-seed``, ``arm-workcell``) planned in joint space
    through :func:`~armplan.problems.make_problem` (``space="joint"``, the shortcut pass on)."""
    from ..problems import make_problem

    kw = {"space": "joint", "shortcut": True, **problem_kw}
    return [Case(str(w), 0, lambda w=w: make_problem(w, **kw)) for w in worlds]


def _pct(x: list[float], p: float) -> float | None:
    return float(np.percentile(x, p)) if x else None


def summarize(rows: list[dict[str, Any]], by_scenario: bool = True) -> list[dict[str, Any]]:
    """Per planner (and per scenario, plus ``"all"``): ``valid``, ``invalid``, ``solved``, ``solved_pct``,
    ``time_ms_median``/``_p95`` (wall, ``time_s``), ``cpu_ms_median``/``_p95``, ``length_rad_median``,
    ``dense_rejected`` (paths reported valid that the dense check rejects), ``proof_rejected`` (that the
    rigorous continuous check, rerun untimed, rejects)."""
    scen = sorted({r["scenario"] for r in rows}) if by_scenario else []
    names = sorted({r["planner"] for r in rows if r["planner"] is not None})
    out = []
    for name in names:
        for sc in scen + ["all"]:
            sel = [r for r in rows if r["planner"] == name and (sc == "all" or r["scenario"] == sc)]
            inv = {(r["scenario"], r["index"]) for r in rows if not r["valid"] and (sc == "all" or r["scenario"] == sc)}
            ok = [r for r in sel if r["success"]]
            t = [1e3 * r["time_s"] for r in ok]
            c = [1e3 * r["cpu_s"] for r in ok]
            out.append({"planner": name, "scenario": sc, "valid": len(sel), "invalid": len(inv), "solved": len(ok),
                        "solved_pct": 100.0 * len(ok) / len(sel) if sel else None,
                        "time_ms_median": _pct(t, 50), "time_ms_p95": _pct(t, 95),
                        "cpu_ms_median": _pct(c, 50), "cpu_ms_p95": _pct(c, 95),
                        "length_rad_median": _pct([r["length_rad"] for r in ok], 50),
                        "dense_rejected": sum(1 for r in ok if not r["dense_ok"]),
                        "proof_rejected": sum(1 for r in ok if r.get("proof_ok") is False)})
    return out


def phase_table(rows: list[dict[str, Any]]) -> str:
    """Per planner that reports them (``samples`` in its rows): medians over the solved cases of the motion
    checks and configuration samples of the search, the node removal and the shortcut pass, and the CPU per
    sample (the whole planning call's CPU over all its samples, so the time outside the kernel is included)."""
    names = sorted({r["planner"] for r in rows if r.get("samples")})
    lines = ["| planner | solved | search checks / samples | removal checks / samples | shortcut checks / samples "
             "| CPU us per sample |", "|" + "---|" * 6]
    for name in names:
        sel = [r for r in rows if r["planner"] == name and r.get("success") and r.get("samples")]
        if not sel:
            continue

        def med(k: str) -> float:
            return float(np.median([r["samples"][k] for r in sel]))

        us = np.median([1e6 * r["cpu_s"] / max(1, sum(v for k, v in r["samples"].items() if k.endswith("_samples")))
                        for r in sel])
        lines.append(f"| {name} | {len(sel)} | {med('search_checks'):.0f} / {med('search_samples'):.0f} | "
                     f"{med('removal_checks'):.0f} / {med('removal_samples'):.0f} | {med('shortcut_checks'):.0f} / "
                     f"{med('shortcut_samples'):.0f} | {us:.1f} |")
    return "\n".join(lines)


def format_table(summary: list[dict[str, Any]]) -> str:
    """The summary as a Markdown table."""
    head = ("| planner | scenario | valid | invalid | solved | time median / p95 (ms) | CPU median / p95 (ms) "
            "| length median (rad) | dense rejected | proof rejected |")
    lines = [head, "|" + "---|" * 10]

    def f(x: float | None, d: int = 1) -> str:
        return "-" if x is None else f"{x:.{d}f}"

    for s in summary:
        lines.append(f"| {s['planner']} | {s['scenario']} | {s['valid']} | {s['invalid']} | {s['solved']} "
                     f"({f(s['solved_pct'])} %) | {f(s['time_ms_median'])} / {f(s['time_ms_p95'])} | "
                     f"{f(s['cpu_ms_median'])} / {f(s['cpu_ms_p95'])} | {f(s['length_rad_median'], 2)} | "
                     f"{s['dense_rejected']} | {s.get('proof_rejected', 0)} |")
    return "\n".join(lines)


__all__ = ["Case", "DENSE_STEP", "dense_check", "endpoint_status", "format_table", "phase_table", "random_cases", "run",
           "run_case", "summarize", "world_cases"]
