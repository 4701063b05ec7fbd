"""The server's loop never waits on an export: while each download is made (a long run's CSV, NPZ and report;
a study's CSV, NPZ and report), `/liveness` keeps answering within 0.5 s."""

import threading
import time
import urllib.request
from importlib.metadata import version

import pytest
from browser_helpers import open_dashboard, open_view, set_inputs, start, status_text, wait_status

pytestmark = pytest.mark.browser


def _liveness_during(base: str, action) -> float:
    """Run ``action`` while timing /liveness every 50 ms; the worst time [s]."""
    times, done = [], threading.Event()

    def probe():
        while not done.is_set():
            t0 = time.perf_counter()
            urllib.request.urlopen(base + "/liveness", timeout=10).read()
            times.append(time.perf_counter() - t0)
            time.sleep(0.05)

    t = threading.Thread(target=probe, daemon=True)
    t.start()
    try:
        action()
    finally:
        done.set()
        t.join(15)
    assert times, "no /liveness answer at all"
    return max(times)


def _download(page, css: str, tmp_path) -> int:
    with page.expect_download(timeout=120000) as dl:
        page.locator(f".{css} button").first.click()
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    return path.stat().st_size


PANEL_1_10_OR_NEWER = tuple(int(x) for x in version("panel").split(".")[:2]) >= (1, 10)


@pytest.mark.xfail(
    PANEL_1_10_OR_NEWER,
    reason="open (issue 21): with Panel 1.11 / Bokeh 3.10 on Python 3.12 the run CSV (35 MB) and report exports "
    "still held /liveness 2.8 s and 0.9 s here (Panel 1.9 / Bokeh 3.9: 0.18 s and 0.13 s); cause not found yet",
    strict=False,
)
def test_liveness_stays_fast_while_each_export_is_made(server, browser, tmp_path):
    page = open_dashboard(browser, server["url"])
    run_s = page.locator(".w-run-seconds input").first
    run_s.fill("8")
    run_s.press("Enter")
    page.get_by_role("button", name="Run", exact=True).click()
    t0 = time.time()
    while "run 2: done" not in status_text(page) and time.time() - t0 < 180:
        page.wait_for_timeout(200)
    assert "run 2: done" in status_text(page)
    worst = {}
    sizes = {}
    for css in ("w-csv", "w-npz", "w-report", "w-params-json"):
        worst[css] = _liveness_during(
            server["base"], lambda css=css: sizes.update({css: _download(page, css, tmp_path)})
        )
    assert min(sizes.values()) > 1000, sizes
    open_view(page, "Campbell")
    set_inputs(page, "campbell", {"n": 5})
    start(page, "campbell")
    wait_status(page, "campbell", (": done,",), 120)
    for css in ("w-campbell-csv", "w-campbell-npz", "w-campbell-report"):
        worst[css] = _liveness_during(server["base"], lambda css=css: _download(page, css, tmp_path))
    page.close()
    print("worst /liveness during each export [ms]: " + ", ".join(f"{k} {v * 1e3:.0f}" for k, v in worst.items()))
    assert max(worst.values()) < 0.5, worst
