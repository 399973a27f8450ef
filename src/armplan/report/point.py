"""Report of a plan on a point world: the scene (2-D or 3-D), the optimum and gap, convergence."""
from __future__ import annotations

import html
from typing import Any

import numpy as np

from . import _scene as sc
from ._page import kv, page
from .adapter import PlanView


def optimum(world: Any) -> tuple[float | None, np.ndarray | None, str]:
    """``(length, polyline or None, kind)`` in file units: exact for 2-D point worlds
    (:func:`armplan.optimum.shortest_path`), else the world's best-known length, else nothing."""
    from ..optimum import best_known_length, exact_applies, shortest_path

    s = world.scale
    if exact_applies(world):
        L, poly = shortest_path(world)
        if np.isfinite(L):
            return L / s, (np.asarray(poly) / s if len(poly) else None), "exact optimum"
        return None, None, "start and goal are not connected"
    v = best_known_length(world)
    return (None, None, "no optimum known") if v is None else (float(v), None, "best-known length")


def _fig_2d(view: PlanView, opt_poly: np.ndarray | None, opt_label: str) -> dict[str, Any]:
    w = view.world
    s = w.scale
    lo, hi = w.lower / s, w.upper / s
    shapes: list[dict[str, Any]] = [dict(type="rect", x0=lo[0], y0=lo[1], x1=hi[0], y1=hi[1],
                                         line=dict(color="#8c8c8c", dash="dash", width=1))]
    for c, r in zip(w.obstacles.sphere_centers / s, w.obstacles.sphere_radii / s):
        shapes.append(dict(type="circle", x0=c[0] - r, y0=c[1] - r, x1=c[0] + r, y1=c[1] + r,
                           fillcolor=sc.OBSTACLE_COLOR, opacity=0.85, line=dict(color="#6b7785", width=1)))
    for c, h in zip(w.obstacles.box_centers / s, w.obstacles.box_half / s):
        shapes.append(dict(type="rect", x0=c[0] - h[0], y0=c[1] - h[1], x1=c[0] + h[0], y1=c[1] + h[1],
                           fillcolor=sc.OBSTACLE_COLOR, opacity=0.85, line=dict(color="#6b7785", width=1)))
    data: list[dict[str, Any]] = []
    if opt_poly is not None:
        data.append(dict(type="scatter", x=opt_poly[:, 0], y=opt_poly[:, 1], mode="lines", name=opt_label,
                         line=dict(color=sc.OPT_COLOR, dash="dash", width=2)))
    if view.path is not None:
        data.append(dict(type="scatter", x=view.path[:, 0], y=view.path[:, 1], mode="lines+markers",
                         name=f"{view.planner} path", line=dict(color=sc.PATH_COLOR, width=3), marker=dict(size=6)))
    st, gl = w.start / s, w.goal / s
    data += [dict(type="scatter", x=[st[0]], y=[st[1]], mode="markers", name="start",
                  marker=dict(symbol="square", size=13, color="#2ca02c", line=dict(color="#fff", width=1))),
             dict(type="scatter", x=[gl[0]], y=[gl[1]], mode="markers", name="goal",
                  marker=dict(symbol="star", size=17, color="#ff7f0e", line=dict(color="#fff", width=1)))]
    pad = 0.04 * (hi - lo)  # so the start and goal markers at the corners are drawn whole
    u = "" if w.units == "unit" else f" ({w.units})"
    layout = dict(shapes=shapes, height=640, margin=dict(l=60, r=20, t=30, b=50), plot_bgcolor="#ffffff",
                  xaxis=dict(title=dict(text="x" + u), range=[lo[0] - pad[0], hi[0] + pad[0]], zeroline=False,
                             constrain="domain"),
                  yaxis=dict(title=dict(text="y" + u), range=[lo[1] - pad[1], hi[1] + pad[1]], zeroline=False,
                             scaleanchor="x", scaleratio=1, constrain="domain"),
                  legend=dict(x=1.0, xanchor="right", y=1.0, bgcolor="rgba(255,255,255,0.8)"))
    return dict(data=data, layout=layout)


def _fig_3d(view: PlanView) -> dict[str, Any]:
    w = view.world
    s = w.scale
    lo, hi = w.lower / s, w.upper / s
    data = sc.obstacle_traces(w.obstacles, s) + [sc.box_edges(lo, hi)]
    if view.path is not None:
        p = view.path
        data.append(dict(type="scatter3d", x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines+markers",
                         name=f"{view.planner} path", line=dict(color=sc.PATH_COLOR, width=7),
                         marker=dict(size=3, color=sc.PATH_COLOR)))
        # its shadow on the floor of the bounds: a depth cue for where the path passes
        data.append(dict(type="scatter3d", x=p[:, 0], y=p[:, 1], z=np.full(len(p), lo[2]), mode="lines",
                         name="path shadow (z = floor)", line=dict(color="#777", width=3, dash="dot"),
                         hoverinfo="skip"))
    st, gl = w.start / s, w.goal / s
    data += [dict(type="scatter3d", x=[st[0]], y=[st[1]], z=[st[2]], mode="markers", name="start",
                  marker=dict(symbol="square", size=7, color="#2ca02c")),
             dict(type="scatter3d", x=[gl[0]], y=[gl[1]], z=[gl[2]], mode="markers", name="goal",
                  marker=dict(symbol="diamond", size=8, color="#ff7f0e"))]
    layout = dict(scene=sc.scene_layout(lo, hi, w.units), height=680, margin=dict(l=0, r=0, t=10, b=0),
                  legend=dict(x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.8)"))
    return dict(data=data, layout=layout)


def _fig_convergence(history: np.ndarray, opt: float | None) -> dict[str, Any]:
    it = np.arange(1, len(history) + 1)
    data: list[dict[str, Any]] = [dict(type="scatter", x=it, y=history, mode="lines", name="best fitness",
                                       line=dict(color="#1f77b4", width=2))]
    if opt is not None:
        data.append(dict(type="scatter", x=[1, len(history)], y=[opt, opt], mode="lines", name="optimum length",
                         line=dict(color=sc.OPT_COLOR, dash="dash")))
    layout = dict(height=330, margin=dict(l=60, r=20, t=10, b=45),
                  xaxis=dict(title=dict(text="iteration")),
                  yaxis=dict(title=dict(text="best fitness (length + penalty)"), type="log"))
    return dict(data=data, layout=layout)


def point_report(view: PlanView) -> str:
    """The HTML of a point-world plan report."""
    w = view.world
    opt, poly, kind = optimum(w)
    unit = "" if w.units == "unit" else f" {w.units}"
    rows = [("world", f"{w.name} ({w.dim}-D, {len(w.obstacles.sphere_radii)} spheres, {w.obstacles.n_boxes} boxes)"),
            ("planner", f"{view.planner}, seed {view.seed}"),
            ("status", f"{view.status}: {view.message}")]
    if view.length is not None:
        rows.append(("path length", f"{view.length:.6g}{unit}"))
    rows.append((kind, "-" if opt is None else f"{opt:.6g}{unit}"))
    if opt is not None and view.length is not None:
        rows.append(("gap to the optimum", f"{100.0 * (view.length / opt - 1.0):.3f} %"))
    if view.time_s is not None:
        rows.append(("wall time", f"{float(view.time_s):.3f} s"))
    figs = {"scene": _fig_2d(view, poly, kind) if w.dim == 2 else _fig_3d(view)}
    body = [f"<section><h2>Result</h2>{kv(rows)}</section>",
            f"<section><h2>{'Scene' if w.dim == 2 else 'Scene (drag to rotate, scroll to zoom)'}</h2>"
            "<div id=\"scene\"></div></section>"]
    if view.history is not None and len(view.history) > 1:
        figs["convergence"] = _fig_convergence(view.history, opt)
        body.append("<section><h2>Convergence</h2><div id=\"convergence\"></div></section>")
    else:
        body.append("<section><h2>Convergence</h2><p class=\"note\">No convergence history in this plan "
                    f"({html.escape(view.planner)} records none, or the JSON has no 'history').</p></section>")
    sub = f"{w.name}: {view.planner}" + (f", length {view.length:.4g}{unit}" if view.length is not None else
                                         f", no path ({view.status})")
    return page(f"armplan plan report: {w.name}", sub, "".join(body), {"kind": "point", "figures": figs}, "plan.js")
