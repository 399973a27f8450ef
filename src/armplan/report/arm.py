"""Report of an arm plan: the robot's capsules moving along the timed trajectory, the joint curves.

The scene and the joint curves share one time slider (and a play/pause button); ``#t=1.5`` in
the address opens the report at t = 1.5 s and the address follows the slider, so a moment can be
shared as a link. Lengths are shown in the world file's units (mm), angles in degrees, torques in
kN m; the data in the file are those units too (documented in docs/report.md).

The capsule meshes are built in the browser from the capsule end points of each frame (a few
numbers per capsule instead of a mesh per frame), so a long trajectory stays a small file.
"""
from __future__ import annotations

import html
from typing import Any

import numpy as np

from . import _scene as sc
from ._page import kv, page
from .adapter import PlanView

#: the scene keeps at most this many frames (the joint curves keep every sample up to MAX_CURVE)
MAX_FRAMES = 600
MAX_CURVE = 4000
#: one colour per link (base, J1..J6 link); the joint curves use the same per joint (a 7th joint and beyond:
#: the next palette colours, then round again)
LINK_COLORS = ("#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#17becf", "#bcbd22")
JOINT_COLORS = LINK_COLORS[1:]


def _joint_color(j: int) -> str:
    return JOINT_COLORS[j % len(JOINT_COLORS)]


def _pick(n: int, m: int) -> np.ndarray:
    """``min(n, m)`` indices spread over ``0..n-1``, first and last included."""
    return np.arange(n) if n <= m else np.unique(np.linspace(0, n - 1, m).round().astype(int))


def min_clearance(model: Any, obstacles: Any, q: np.ndarray, frame: str | None) -> dict[str, Any] | None:
    """Smallest capsule-obstacle distance over the configurations ``q`` (bare capsules, no margin).

    Returns ``{"index", "capsule", "clearance_m", "arm_point", "obstacle_point"}`` (points in the
    planning frame, m) or None without obstacles. The distance is the collision checker's
    (:class:`~armplan.robot.ArmCollision`); the two witness points are found here with numpy.
    """
    from ..robot import ArmCollision
    from ..robot.collision import capsule_segments

    if not (len(obstacles.sphere_radii) or obstacles.n_boxes):
        return None
    d = ArmCollision(model, obstacles, margin=0.0, frame=frame).clearances(q)
    k, c = np.unravel_index(int(np.argmin(d)), d.shape)
    a, b = (x[c] for x in capsule_segments(model, q[k], frame))
    r = float(model.capsules.radius[c])
    ts = np.linspace(0.0, 1.0, 401)
    seg = a + ts[:, None] * (b - a)
    best = (np.inf, None, None)
    for cen, rad in zip(obstacles.sphere_centers, obstacles.sphere_radii):
        dist = np.linalg.norm(seg - cen, axis=1)
        i = int(np.argmin(dist))
        if dist[i] - rad < best[0]:
            u = (seg[i] - cen) / max(dist[i], 1e-12)
            best = (dist[i] - rad, seg[i] - r * u, cen + rad * u)
    for cen, h in zip(obstacles.box_centers, obstacles.box_half):
        near = np.clip(seg, cen - h, cen + h)
        dist = np.linalg.norm(seg - near, axis=1)
        i = int(np.argmin(dist))
        if dist[i] < best[0]:
            u = (seg[i] - near[i]) / max(dist[i], 1e-12)
            best = (dist[i], seg[i] - r * u, near[i])
    return {"index": int(k), "capsule": str(model.capsules.names[c]), "clearance_m": float(d[k, c]),
            "arm_point": best[1], "obstacle_point": best[2]}


def _cylinder(c: np.ndarray, r: float, z0: float, z1: float, n: int = 32) -> tuple[np.ndarray, np.ndarray]:
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)], axis=1)
    v = np.concatenate([np.c_[ring, np.full(n, z0)], np.c_[ring, np.full(n, z1)], [[c[0], c[1], z0], [c[0], c[1], z1]]])
    tri = []
    for i in range(n):
        j = (i + 1) % n
        tri += [(i, j, n + j), (i, n + j, n + i), (2 * n, j, i), (2 * n + 1, n + i, n + j)]
    return v, np.array(tri)


def _curves(t: np.ndarray, series: dict[str, np.ndarray | None], timed: bool, limits: Any,
            tau_peak: np.ndarray, prismatic: Any = ()) -> dict[str, Any]:
    """5 x dof small multiples (quantity x joint) with dashed limit lines and one time cursor per column.

    ``series`` has ``q, qd, qdd, jerk, tau`` (SI, ``(K, dof)`` or None: that row is left out)."""
    idx = _pick(len(t), MAX_CURVE)
    # a prismatic joint (a linear track) is drawn in mm: degrees of a length would be a wrong picture
    pris = np.asarray(prismatic, dtype=int)
    factor = np.full(int(np.shape(series["q"])[1]), 180.0 / np.pi)
    factor[pris] = 1e3

    def deg(x: Any) -> np.ndarray:
        return np.asarray(x, dtype=float) * factor[: np.shape(x)[-1]]

    rows = [("position (deg)", series.get("q"), deg(limits.pos_min), deg(limits.pos_max), deg),
            ("velocity (deg/s)", series.get("qd"), -deg(limits.vel), deg(limits.vel), deg),
            ("acceleration (deg/s²)", series.get("qdd"), -deg(limits.acc), deg(limits.acc), deg),
            ("jerk (deg/s³)", series.get("jerk"), -deg(limits.jerk), deg(limits.jerk), deg),
            ("torque (kN·m)", series.get("tau"), -tau_peak / 1e3, tau_peak / 1e3, lambda x: x / 1e3)]
    rows = [r for r in rows if r[1] is not None]
    if pris.size:  # the row labels name the prismatic joints' units too
        js = ",".join(f"J{k + 1}" for k in pris)
        rows = [(lab[:-1] + f"; {js}: " + lab[lab.index("(") + 1:-1].replace("deg", "mm").replace("kN·m", "kN")
                 + ")", *rest) for lab, *rest in rows]
    nr, nc = len(rows), int(np.shape(series["q"])[1])
    data: list[dict[str, Any]] = []
    layout: dict[str, Any] = dict(height=170 * nr + 60, margin=dict(l=70, r=10, t=40, b=40), showlegend=False,
                                  hovermode="x")
    gx, gy = 0.035, 0.22 / max(nr, 1)
    wcol, hrow = (1 - gx * (nc - 1)) / nc, (1 - gy * (nr - 1)) / nr
    ann = []
    for r, (label, y, lo, hi, f) in enumerate(rows):
        yv = f(np.asarray(y, dtype=float)[idx])
        for j in range(nc):
            n = r * nc + j + 1
            xa, ya = ("x", "y") if n == 1 else (f"x{n}", f"y{n}")
            data.append(dict(type="scatter", x=t[idx], y=yv[:, j], mode="lines", xaxis=xa, yaxis=ya,
                             line=dict(color=_joint_color(j), width=1.6), name=f"J{j + 1} " + (label.replace("deg", "mm").replace("kN·m", "kN") if j in pris else label)))
            for lim, nm in ((lo[j], "lower"), (hi[j], "upper")):
                if not np.isfinite(lim):  # no limit known (a URDF joint without an effort): no line
                    continue
                data.append(dict(type="scatter", x=[t[0], t[-1]], y=[lim, lim], mode="lines", xaxis=xa, yaxis=ya,
                                 line=dict(color="#c00000", width=1, dash="dash"), name=f"J{j + 1} {nm} limit",
                                 hoverinfo="name+y"))
            x0 = j * (wcol + gx)
            y1 = 1 - r * (hrow + gy)
            layout["xaxis" if n == 1 else f"xaxis{n}"] = dict(
                # a fixed range: the cursor shape then does not take part in autorange (fast redraw)
                domain=[x0, x0 + wcol], anchor=ya, matches=None if n == 1 else "x", showticklabels=r == nr - 1,
                range=[float(t[0]), float(t[-1])], autorange=False,
                title=dict(text="time (s)" if timed else "waypoint") if r == nr - 1 else None)
            layout["yaxis" if n == 1 else f"yaxis{n}"] = dict(domain=[y1 - hrow, y1], anchor=xa,
                                                               title=dict(text=label, font=dict(size=11)) if j == 0 else None)
            if r == 0:
                ann.append(dict(text=f"J{j + 1}", x=x0 + wcol / 2, y=1.0, xref="paper", yref="paper",
                                yanchor="bottom", showarrow=False, font=dict(color=_joint_color(j), size=13)))
    layout["annotations"] = ann
    # the time cursor: one vertical line per column across all rows
    layout["shapes"] = [dict(type="line", xref="x" if j == 0 else f"x{j + 1}", yref="paper", x0=t[0], x1=t[0],
                             y0=0, y1=1, line=dict(color="#222", width=1.5)) for j in range(nc)]
    return dict(data=data, layout=layout)


def arm_report(view: PlanView) -> str:
    """The HTML of an arm plan report."""
    from ..robot import fk, load_robot
    from ..robot.collision import capsule_segments
    from ..trajectory.limits import model_limits

    from ..robot import world_joint_ends, world_robot

    w = view.world
    s = w.scale
    model = world_robot(w) if w.format != "armplan-world/1" else load_robot(w.robot)
    frame = w.frame
    timed = view.t is not None and view.q is not None
    if timed:
        t, q = view.t, view.q
    elif view.joint_path is not None:  # no trajectory in the JSON: step through the joint waypoints
        t, q = np.arange(len(view.joint_path), dtype=float), view.joint_path
    else:
        t, q = None, None
    lo, hi = w.lower / s, w.upper / s
    base = model.frame(frame)[:3, 3] / s
    data: list[dict[str, Any]] = sc.obstacle_traces(w.obstacles, s)
    caps = model.capsules
    reach = float(np.abs(caps.p1).max() + np.abs(caps.p0).max()) / s
    flo = np.minimum(lo[:2], base[:2] - 0.4 * reach)
    fhi = np.maximum(hi[:2], base[:2] + 0.4 * reach)
    data.append(sc.floor_trace(flo, fhi, base[2]))
    r_base = 1.25 * float(caps.radius[caps.link < 0].max() if (caps.link < 0).any() else 0.3) / s
    bv, bt = _cylinder(base, r_base, base[2], base[2] + 0.08 / s)
    data.append(sc.mesh_trace(bv, bt, "base", color="#555555"))
    data.append(sc.box_edges(lo, hi, "planning region"))
    if view.path is not None:
        p = view.path
        data.append(dict(type="scatter3d", x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines+markers",
                         name=f"{view.planner} flange waypoints", line=dict(color="#444", width=2, dash="dash"),
                         marker=dict(size=3, color="#444")))
    ends = world_joint_ends(w, model)  # joint-space ends (armplan-world/2): their flange points
    st, gl = (p / s if p is not None else fk(model, q, frame)[-1, :3, 3] / s for p, q in zip((w.start, w.goal), ends))
    data += [dict(type="scatter3d", x=[st[0]], y=[st[1]], z=[st[2]], mode="markers", name="start",
                  marker=dict(symbol="square", size=6, color="#2ca02c")),
             dict(type="scatter3d", x=[gl[0]], y=[gl[1]], z=[gl[2]], mode="markers", name="goal",
                  marker=dict(symbol="diamond", size=7, color="#ff7f0e"))]
    rows = [("world", f"{w.name} ({w.robot}, frame {frame})"), ("planner", f"{view.planner}, seed {view.seed}"),
            ("status", f"{view.status}: {view.message}")]
    if view.length is not None:
        rows.append(("flange path length", f"{view.length:.1f} {w.units}"))
    if view.clearance_mm is not None:
        rows.append(("whole-arm clearance (joint path)", f"{float(view.clearance_mm):.1f} mm"))
    payload: dict[str, Any] = {"kind": "arm", "timed": timed}
    figs: dict[str, Any] = {}
    body_scene = "<p class=\"note\">No joint path in this plan: nothing moves.</p>"
    curves_html = ""
    if q is not None:
        T = fk(model, q, frame)
        tcp = T[:, -1, :3, 3] / s  # the last frame: the flange (any dof)
        data.append(dict(type="scatter3d", x=tcp[:, 0], y=tcp[:, 1], z=tcp[:, 2], mode="lines",
                         name="TCP (flange) trace", line=dict(color="#e377c2", width=5)))
        mc = min_clearance(model, w.obstacles, q, frame)
        if mc is not None:
            a, b = mc["arm_point"] / s, mc["obstacle_point"] / s
            when = f"t = {t[mc['index']]:.2f} s" if timed else f"waypoint {mc['index']}"
            data.append(dict(type="scatter3d", x=[a[0], b[0]], y=[a[1], b[1]], z=[a[2], b[2]], mode="lines+markers",
                             name=f"min clearance {mc['clearance_m'] * 1e3:.1f} mm ({when})"
                             + (" PENETRATION" if mc["clearance_m"] < 0 else ""),
                             line=dict(color="#ff0000", width=6), marker=dict(size=[7, 4], color="#ff0000",
                                                                              symbol=["x", "circle"])))
            if view.executed_clearance_mm is not None:
                rows.append(("clearance of the executed motion (JSON)", f"{float(view.executed_clearance_mm):.1f} mm"))
            rows.append(("min clearance along the trajectory samples",
                         f"{mc['clearance_m'] * 1e3:.1f} mm at {when}, capsule {mc['capsule']} (bare capsules)"))
            payload["min_clearance_frame_time"] = float(t[mc["index"]])
        fi = _pick(len(t), MAX_FRAMES)
        A, B = capsule_segments(model, q[fi], frame)
        sk = np.concatenate([np.broadcast_to(base, (len(fi), 1, 3)), T[fi, :, :3, 3] / s], axis=1)
        links = sorted(set(int(x) for x in caps.link))
        dyn0 = len(data)
        for li in links:
            data.append(dict(type="mesh3d", x=[], y=[], z=[], i=[], j=[], k=[], name="base link" if li < 0 else
                             f"J{li + 1} link", color=LINK_COLORS[0] if li < 0 else _joint_color(li), flatshading=False, lighting=sc.LIGHTING,
                             lightposition=sc.LIGHT_POS, showlegend=True, hoverinfo="name"))
        data.append(dict(type="scatter3d", x=[], y=[], z=[], mode="lines+markers", name="joint axes origins",
                         line=dict(color="#111", width=3), marker=dict(size=3, color="#111")))
        data.append(dict(type="scatter3d", x=[], y=[], z=[], mode="markers", name="TCP now",
                         marker=dict(size=6, color="#e377c2", line=dict(color="#000", width=1))))
        payload.update({
            "t": t[fi], "A": np.round(A / s, 1), "B": np.round(B / s, 1), "radius": caps.radius / s,
            "link_of_capsule": [links.index(int(x)) for x in caps.link], "skeleton": np.round(sk, 1),
            "tcp": np.round(tcp[fi], 1), "dyn0": dyn0, "n_links": len(links),
            "duration": float(t[-1]), "unit": "s" if timed else "waypoint"})
        # the whole motion's extent, so the view does not jump while it plays
        ext = np.concatenate([A.reshape(-1, 3) / s, B.reshape(-1, 3) / s, [lo, hi]])
        r_max = float(caps.radius.max()) / s
        slo, shi = ext.min(axis=0) - r_max, ext.max(axis=0) + r_max
        slo[2] = min(slo[2], base[2])
        lim = model_limits(model)
        if timed:
            from ..trajectory import default_actuator_limits

            tau_peak = view.tau_peak if view.tau_peak is not None else default_actuator_limits(model).tau_peak
            rows.append(("trajectory", f"{t[-1]:.3f} s, {len(t)} samples, mode {view.trajectory_mode}, "
                                       f"payload {view.payload_kg} kg"))
        else:
            tau_peak = np.zeros(model.dof)
            rows.append(("trajectory", "none in this JSON (armplan plan --no-trajectory?): the slider steps "
                                       "through the joint waypoints"))
        series = {"q": q} if not timed else {"q": q, "qd": view.qd, "qdd": view.qdd, "jerk": view.jerk,
                                              "tau": view.tau}
        figs["curves"] = _curves(t, series, timed, lim, tau_peak,
                                 np.flatnonzero(np.asarray(model.chain.kinds) == 1))
        body_scene = (
            "<div class=\"controls\"><button id=\"play\">▶ play</button>"
            "<input id=\"slider\" type=\"range\" min=\"0\" step=\"1\" value=\"0\">"
            "<span id=\"time\"></span><label>speed <select id=\"speed\"><option>0.25</option><option>0.5</option>"
            "<option selected>1</option><option>2</option></select></label>"
            + ("<button id=\"tomin\">go to min clearance</button>" if mc is not None else "") +
            "<a id=\"link\" href=\"#t=0\">link to this moment</a></div>")
        curves_html = ("<section><h2>Joint curves (dashed red: limits; black line: the slider's time)</h2>"
                       "<div id=\"curves\"></div></section>")
    else:
        slo, shi = np.minimum(lo, base - 0.5), hi
    layout = dict(scene=sc.scene_layout(slo, shi, w.units), height=720, margin=dict(l=0, r=0, t=10, b=0),
                  legend=dict(x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.8)"), uirevision="keep")
    figs["scene"] = dict(data=data, layout=layout)
    payload["figures"] = figs
    body = (f"<section><h2>Result</h2>{kv(rows)}</section>"
            f"<section><h2>Motion (drag to rotate, scroll to zoom)</h2>{body_scene}<div id=\"scene\"></div></section>"
            + curves_html)
    sub = f"{w.name}: {view.planner}" + (f", trajectory {t[-1]:.2f} s" if timed else "")
    return page(f"armplan arm report: {html.escape(w.name)}", sub, body, payload, "arm.js")
