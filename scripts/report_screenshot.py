"""Screenshot of an armplan HTML report in headless Chromium (the README's picture of the arm report).

    python scripts/report_screenshot.py arm.html docs/img/arm-report.png [--t 1.5] [--width 1280 --height 1500]

Opens ``arm.html#t=T`` from the file system (network off) and writes a PNG of the page's top.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from armplan.report.browser import Browser


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report")
    ap.add_argument("png")
    ap.add_argument("--t", type=float, default=None, help="open the report at this time (s), arm reports only")
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=1500)
    a = ap.parse_args()
    url = Path(a.report).resolve().as_uri() + ("" if a.t is None else f"#t={a.t}")
    with Browser(a.width, a.height) as b:
        b.open(url, timeout_s=120)
        b.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        errors = b.errors()
        b.screenshot(a.png)
    if errors:
        print("console errors: " + "; ".join(errors), file=sys.stderr)
        return 1
    print(f"wrote {a.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
