"""The reports in a real browser: headless Chromium (Debian package), network off, file:// only.

Each report is opened from the file system; the tests check that the page loads without console
errors or uncaught exceptions, that no request leaves ``file://``, that the drawing is not blank
(enough distinct colours, and coloured pixels, inside the scene's rectangle), that moving the
time slider changes the drawn arm pose, and that ``#t=1.5`` opens the arm at t = 1.5 s.
Without Chromium every test here is skipped with a message saying so.
"""
from __future__ import annotations

import io

import numpy as np
import pytest

from armplan.bench.html import write_html_report as write_campaign_report
from armplan.report import write_plan_report
from armplan.report.browser import Browser, find_chromium

pytestmark = pytest.mark.skipif(find_chromium() is None,
                                reason="chromium not installed (apt-get install chromium): browser tests skipped")


@pytest.fixture(scope="module")
def browser():
    with Browser(1280, 1500) as b:
        yield b


def _open(b: Browser, path, fragment: str = "") -> None:
    b.events.clear()
    b.open(path.resolve().as_uri() + fragment)
    assert b.errors() == [], b.errors()
    bad = [u for u in b.requests() if not u.startswith(("file://", "data:", "blob:", "about:"))]
    assert bad == [], f"requests that leave file://: {bad}"


def _rect(b: Browser, element_id: str) -> dict:
    r = b.evaluate(f"(() => {{ const r = document.getElementById('{element_id}').getBoundingClientRect();"
                   " return {x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height}; })()")
    assert r["w"] > 100 and r["h"] > 100, r
    return r


def _pixels(b: Browser, element_id: str) -> np.ndarray:
    """The element's pixels (RGB), scrolled into view first."""
    from PIL import Image

    b.evaluate(f"document.getElementById('{element_id}').scrollIntoView({{block: 'start'}})")
    b.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    r = _rect(b, element_id)
    png = b.send("Page.captureScreenshot", format="png",
                 clip={"x": r["x"], "y": r["y"], "width": r["w"], "height": r["h"], "scale": 1})["data"]
    import base64

    return np.asarray(Image.open(io.BytesIO(base64.b64decode(png))).convert("RGB"))


def _not_blank(px: np.ndarray, min_colours: int = 100, min_coloured: float = 0.003) -> None:
    flat = px.reshape(-1, 3).astype(int)
    colours = len(np.unique(flat[:, 0] << 16 | flat[:, 1] << 8 | flat[:, 2]))
    chroma = flat.max(axis=1) - flat.min(axis=1)  # grey text and grid lines have none
    coloured = float(np.mean(chroma > 20))
    assert colours >= min_colours, f"only {colours} distinct colours in the scene"
    assert coloured >= min_coloured, f"only {100 * coloured:.2f} % coloured pixels in the scene"


def test_point_2d_report_in_browser(browser, plan_2d, tmp_path):
    f = write_plan_report(plan_2d, tmp_path / "p2.html")
    _open(browser, f)
    _not_blank(_pixels(browser, "scene"))


def test_point_3d_report_in_browser(browser, plan_3d, tmp_path):
    f = write_plan_report(plan_3d, tmp_path / "p3.html")
    _open(browser, f)
    assert browser.evaluate("document.querySelector('#scene canvas') !== null")  # WebGL scene
    _not_blank(_pixels(browser, "scene"))


def _set_slider(b: Browser, frame: int) -> None:
    b.evaluate(f"(() => {{ const s = document.getElementById('slider'); s.value = '{frame}';"
               " s.dispatchEvent(new Event('input')); })()")
    b.wait_for(f"window.armplanDrawn === {frame}", 20)


def _changed(a: np.ndarray, b: np.ndarray) -> float:
    """Share of pixels that differ visibly between two screenshots."""
    return float(np.mean(np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 30))


def test_arm_report_deep_link_and_slider(browser, plan_arm, tmp_path):
    # one page load for both checks: loading 5 MB of plotly.js is the slow part
    f = write_plan_report(plan_arm, tmp_path / "arm.html")
    _open(browser, f, "#t=1.5")
    assert browser.evaluate("window.armplanTime") == pytest.approx(1.5, abs=0.02)
    frame = browser.evaluate("window.armplanFrame")
    assert int(browser.evaluate("document.getElementById('slider').value")) == frame
    px_link = _pixels(browser, "scene")
    _not_blank(px_link)
    # moving the slider moves the arm on screen, and the joint-curve cursor with it
    _set_slider(browser, 0)
    px0 = _pixels(browser, "scene")
    moved = _changed(px_link, px0)
    assert moved > 0.005, f"the arm did not move on screen ({100 * moved:.3f} % of pixels changed)"
    assert browser.evaluate("document.getElementById('curves').layout.shapes[0].x0") == pytest.approx(0.0)
    assert browser.evaluate("window.location.hash") == "#t=0.00"
    # back to the linked frame: the same picture as the link gave
    _set_slider(browser, frame)
    assert _changed(px_link, _pixels(browser, "scene")) < 0.2 * moved
    n = int(browser.evaluate("document.getElementById('slider').max"))
    _set_slider(browser, n)
    x = browser.evaluate("document.getElementById('curves').layout.shapes[0].x0")
    assert x == pytest.approx(plan_arm["trajectory"]["t"][-1], abs=0.02)
    assert browser.errors() == []


def test_campaign_report_in_browser_and_filter(browser, campaign_store, tmp_path):
    f = write_campaign_report(campaign_store, tmp_path / "c.html")
    _open(browser, f)
    _not_blank(_pixels(browser, "length"), min_colours=50)
    visible = "Array.from(document.querySelectorAll('#summary tr[data-world]')).filter(r => r.style.display !== 'none').length"
    assert browser.evaluate(visible) == 4
    boxes = "document.getElementById('length').data.length"
    assert browser.evaluate(boxes) == 4
    browser.evaluate("(() => { const e = document.querySelector('input.f-planner[value=\"rrt\"]'); e.checked = false;"
                     " e.dispatchEvent(new Event('change')); })()")
    browser.wait_for("window.armplanReady === true", 20)
    assert browser.evaluate(visible) == 2
    assert browser.evaluate(boxes) == 2
    assert browser.errors() == []
