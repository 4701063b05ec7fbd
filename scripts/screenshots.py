"""Screenshots of every dashboard view for the README, and the latencies seen doing it.

Serves the dashboard on loopback (as the browser suite does), opens it in headless Chromium, waits for the
first run, then starts each study with its default range and waits for it to finish, saving
``docs/screenshots/<view>.png`` and printing: page open to the first run finished, and per study Start to its
first point and to done. Run by hand (about 2 minutes): ``.venv/bin/python scripts/screenshots.py``.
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
STUDIES += [("Campbell", "campbell", "campbell_source"), ("bifurcation", "bifurcation", "bifurcation_source")]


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
            page.wait_for_timeout(500)
            page.screenshot(path=os.path.join(out, "single_run.png"), full_page=True)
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
                page.wait_for_timeout(500)
                page.screenshot(path=os.path.join(out, f"{kind}.png"), full_page=True)
            browser.close()
    finally:
        stop_server(srv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
