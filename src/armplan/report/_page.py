"""The HTML page around the figures: plotly.js inlined, data as JSON, one script per report kind.

Nothing is loaded from anywhere when the file is opened: plotly's bundle, the styles, the data
and the report's own script are all in the file (``window.armplanReady`` turns true once every
figure is drawn, which the browser tests wait for).
"""
from __future__ import annotations

import html
import json
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:0;color:#222;background:#fafafa}
header{padding:10px 18px;background:#22313f;color:#fff}
header h1{font-size:18px;margin:0 0 4px 0} header p{margin:0;font-size:13px;color:#d6dde4}
main{padding:8px 18px} section{background:#fff;border:1px solid #ddd;border-radius:6px;margin:10px 0;padding:8px 12px}
h2{font-size:15px;margin:4px 0 8px 0} .note{font-size:12px;color:#666}
table{border-collapse:collapse;font-size:12px} th,td{border:1px solid #ddd;padding:3px 6px;text-align:right}
th{background:#f0f3f6} td:first-child,td:nth-child(2){text-align:left}
.controls{display:flex;gap:10px;align-items:center;flex-wrap:wrap;font-size:13px;margin:6px 0}
.controls input[type=range]{flex:1;min-width:240px} button{font-size:13px;padding:3px 10px}
.filters label{margin-right:10px;font-size:12px;white-space:nowrap} .filters fieldset{display:inline-block;border:1px solid #ddd;margin:2px 8px 2px 0}
.kv{display:grid;grid-template-columns:max-content auto;gap:2px 14px;font-size:13px}
"""


@lru_cache(maxsize=1)
def plotly_js() -> str:
    """plotly.js of the installed plotly package (minified, ~4.6 MB)."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _script(name: str) -> str:
    return resources.files("armplan.report").joinpath("js", name).read_text(encoding="utf-8")


def _json_default(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _finite(x: Any) -> Any:
    # JSON has no NaN: None (plotly draws a gap)
    if isinstance(x, float):
        return x if np.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def to_json(obj: Any) -> str:
    """JSON safe to put inside a ``<script>`` element (no ``</``)."""
    import plotly.io as pio

    def conv(x: Any) -> Any:
        if hasattr(x, "to_plotly_json"):  # plotly figures: their own encoder handles numpy
            return json.loads(pio.to_json(x, validate=False, engine="json"))
        if isinstance(x, dict):
            return {k: conv(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [conv(v) for v in x]
        if isinstance(x, np.ndarray):
            return conv(x.tolist())
        if isinstance(x, np.generic):
            return x.item()
        return x

    s = json.dumps(_finite(conv(obj)), default=_json_default, separators=(",", ":"), allow_nan=False)
    return s.replace("</", "<\\/")


def page(title: str, subtitle: str, body: str, data: dict[str, Any], script: str) -> str:
    """A complete HTML document; ``data`` becomes ``window.ARMPLAN`` before ``script`` runs."""
    return "".join([
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">",
        # no network: a strict policy makes any attempt fail loudly (and visibly in the console)
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline' "
        "'unsafe-eval'; style-src 'unsafe-inline'; img-src data: blob:; font-src data:; worker-src blob:\">",
        f"<title>{html.escape(title)}</title><style>{CSS}</style>",
        f"<script>{plotly_js()}</script></head><body>",
        f"<header><h1>{html.escape(title)}</h1><p>{html.escape(subtitle)}</p></header><main>{body}</main>",
        f"<script id=\"armplan-data\" type=\"application/json\">{to_json(data)}</script>",
        "<script>window.ARMPLAN = JSON.parse(document.getElementById('armplan-data').textContent);</script>",
        f"<script>{_script('common.js')}</script><script>{_script(script)}</script>",
        "</body></html>\n",
    ])


def kv(rows: list[tuple[str, str]]) -> str:
    """A two-column key/value block (values are escaped)."""
    return "<div class=\"kv\">" + "".join(f"<div>{html.escape(k)}</div><div>{html.escape(v)}</div>"
                                          for k, v in rows) + "</div>"
