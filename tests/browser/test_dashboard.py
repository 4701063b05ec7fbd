"""The dashboard in real headless Chromium against a real `panel serve`."""

import time
import urllib.request

import pytest  # noqa: E402
from browser_helpers import (
    ORBIT_POINTS_JS,
    click_run,
    move_slider,
    open_dashboard,
    open_offline,
    status_text,
    wait_points,
)

pytestmark = pytest.mark.browser


def test_page_loads_without_console_errors(server, browser):
    errors, failed = [], []
    page = open_dashboard(browser, server["url"], errors, failed)
    page.wait_for_timeout(1000)
    assert errors == [] and failed == []
    assert urllib.request.urlopen(server["base"] + "/liveness", timeout=5).status == 200
    page.close()


def test_slider_starts_a_run_whose_points_arrive_and_table_fills(server, browser):
    errors, failed = [], []
    page = open_dashboard(browser, server["url"], errors, failed)
    assert page.evaluate(ORBIT_POINTS_JS) == 0
    t0 = time.time()
    move_slider(page, 0, 0.25)  # shaft speed to ~5000 rpm
    wait_points(page)
    latency = time.time() - t0
    print(f"slider release to first orbit points: {latency:.2f} s")
    assert latency < 3.0
    page.locator(".tabulator-row").first.wait_for(timeout=60000)
    assert page.locator(".tabulator-row").count() > 0
    page.wait_for_function("() => true")
    t0 = time.time()
    while "done" not in status_text(page) and time.time() - t0 < 60:
        page.wait_for_timeout(100)
    assert "done" in status_text(page)
    assert errors == [], f"console errors {errors[:3]}; failed requests {sorted(set(failed))[:5]}"
    page.close()


def test_second_slider_move_cancels_the_first(server, browser):
    page = open_dashboard(browser, server["url"])
    run_s = page.locator(".w-run-seconds input").first  # 'Run seconds'
    run_s.fill("20")
    run_s.press("Enter")
    move_slider(page, 0, 0.3)
    wait_points(page)
    move_slider(page, 2, 0.1)  # base frequency: a new run while the first still goes
    page.wait_for_timeout(300)
    text = status_text(page)
    assert "cancelled" in text or "run 2" in text, text
    t0 = time.time()
    while "run 2" not in status_text(page) and time.time() - t0 < 10:
        page.wait_for_timeout(50)
    assert "run 2" in status_text(page)
    page.get_by_role("button", name="Stop", exact=True).click()  # do not leave a 20 s run behind
    page.close()


def test_report_download_opens_offline(server, browser, tmp_path):
    page = open_dashboard(browser, server["url"])
    run_s = page.locator(".w-run-seconds input").first
    run_s.fill("0.5")
    run_s.press("Enter")
    page.wait_for_timeout(300)
    click_run(page)
    t0 = time.time()
    while "done" not in status_text(page) and time.time() - t0 < 120:
        page.wait_for_timeout(100)
    assert "done" in status_text(page)
    with page.expect_download(timeout=60000) as dl:
        page.get_by_role("button", name="Report (HTML, offline)").click()
    path = tmp_path / "report.html"
    dl.value.save_as(path)
    page.close()
    assert "Combination-resonance table" in path.read_text()
    seen = open_offline(browser, path)
    assert seen["external"] == [] and seen["errors"] == []
    assert seen["canvases"] > 0  # the plots rendered
