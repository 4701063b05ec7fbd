"""Screenshots of every dashboard view for the README (issue 38 item 6), and the latencies seen doing it.

Serves the dashboard on loopback (as the browser suite does), opens it in headless Chromium, waits for the
first run, then starts each study with its default range and waits for it to finish, saving each view at a
1280 and a 1920 px wide window (``docs/screenshots/<view>_<width>.png``, the whole page) and printing: page open
to the first run finished, and per study Start to its first point and to done. One command refreshes them all
(about 3 minutes): ``.venv/bin/python scripts/screenshots.py``. The ring designer needs a model and is not shot.
"""

from __future__ import annotations

import os
import shutil
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "browser"))

from browser_helpers import CHROMIUM_ARGS, open_dashboard, start_server, stop_server  # noqa: E402
from test_studies import SOURCE_LEN_JS, open_view, start, study_status  # noqa: E402

STUDIES = [("frequency response", "response", "response_source"), ("run-up", "runup", "runup_source")]
STUDIES += [("Campbell", "campbell", "campbell_source"), ("critical speeds", "criticals", "criticals_bode")]
STUDIES += [
    ("bifurcation", "bifurcation", "bifurcation_source"),
    ("environment", "environment", "environment_input_psd"),
]
WIDTHS = (1280, 1920)
#: the height the page's content needs: the header and the taller of the sidebar and the main area [px]
TALL_JS = """() => {
  const h = (id) => { const e = document.getElementById(id); return e ? e.scrollHeight : 0; };
  const head = document.getElementById('header');
  return Math.ceil((head ? head.offsetHeight : 0) + Math.max(h('sidebar'), h('main'), document.body.scrollHeight));
}"""


def shoot(page, out: str, name: str) -> None:
    """The page as it is, at each of WIDTHS (the window resized, the layout given time to settle)."""
    for width in WIDTHS:
        page.set_viewport_size({"width": width, "height": 1000})
        page.wait_for_timeout(800)
        # the template scrolls its sidebar and main area inside a window-high page: a window as tall as they are
        tall = page.evaluate(TALL_JS)
        page.set_viewport_size({"width": width, "height": max(1000, tall)})
        page.wait_for_timeout(800)
        page.screenshot(path=os.path.join(out, f"{name}_{width}.png"), full_page=True)
    page.set_viewport_size({"width": WIDTHS[0], "height": 1000})


def main() -> int:
    from playwright.sync_api import sync_playwright

    out = os.path.join(ROOT, "docs", "screenshots")
    os.makedirs(out, exist_ok=True)
    srv = start_server()
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS)
            t0 = time.time()
            page = open_dashboard(browser, srv["url"])
            print(f"single run: page open to the first run finished {time.time() - t0:.1f} s")
            shoot(page, out, "single_run")
            for tab, kind, source in STUDIES:
                open_view(page, tab)
                t0 = time.time()
                start(page, kind)
                while page.evaluate(SOURCE_LEN_JS, source) < 1:
                    page.wait_for_timeout(50)
                first = time.time() - t0
                while ": done," not in study_status(page, kind) and time.time() - t0 < 600:
                    page.wait_for_timeout(200)
                print(
                    f"{tab}: Start to first point {first:.1f} s, to done {time.time() - t0:.1f} s "
                    f"({study_status(page, kind)})"
                )
                shoot(page, out, kind)
            browser.close()
    finally:
        stop_server(srv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
