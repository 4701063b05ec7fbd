"""The server's loop never waits on an export: while each download is made (a long run's CSV, NPZ and report;
a study's CSV, NPZ and report), `/liveness` keeps answering within 0.5 s. Under Panel 1.10+ (which turns on
Tornado's response compression) this caught the downloads being gzipped on the server's loop."""

import subprocess
import sys
import time

import pytest
from browser_helpers import open_dashboard, open_view, set_inputs, start, status_text, wait_status

# bounds on times and load: scripts/test.sh runs these alone, not beside the parallel browser tests
pytestmark = [pytest.mark.browser, pytest.mark.alone]


_PROBE = """
import sys, time, urllib.request
url = sys.argv[1]
while True:
    t0 = time.perf_counter()
    urllib.request.urlopen(url, timeout=10).read()
    print(f"{time.perf_counter() - t0:.4f}", flush=True)
    time.sleep(0.05)
"""


def _liveness_during(base: str, action) -> float:
    """Run ``action`` while another process times /liveness every 50 ms; the worst time [s]. (A probe thread in
    this process would time this process too: Playwright's calls hold its GIL while a download is saved.)"""
    probe = subprocess.Popen([sys.executable, "-c", _PROBE, base + "/liveness"], stdout=subprocess.PIPE, text=True)
    try:
        time.sleep(0.3)  # the probe's first answers: before the export starts
        action()
        time.sleep(0.2)
    finally:
        probe.terminate()
        out, _ = probe.communicate(15)
    times = [float(x) for x in out.split()]
    assert times, "no /liveness answer at all"
    return max(times)


def _download(page, css: str, tmp_path) -> int:
    with page.expect_download(timeout=120000) as dl:
        page.locator(f".{css} button").first.click()
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    return path.stat().st_size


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
