"""The study views in real headless Chromium: each study starts from the page, streams its points into the
figures, stops keeping what it has, and exports; the bifurcation view classifies a periodic and a
non-periodic case; a tapped frequency-response point opens as a run; a shared link opens a study view."""

import csv
import io
import math
import time

import pytest
from browser_helpers import (
    SOURCE_LEN_JS,
    active_tab,
    new_page,
    open_dashboard,
    open_view,
    set_inputs,
    start,
    status_text,
    study_status,
    wait_source,
    wait_status,
)

pytestmark = pytest.mark.browser


def download(page, kind: str, label: str, tmp_path) -> str:
    with page.expect_download(timeout=60000) as dl:
        page.locator(f".w-{kind}-{label} button").first.click()
    path = tmp_path / f"{kind}.{label}"
    dl.value.save_as(path)
    return path.read_text(errors="replace")


@pytest.mark.parametrize(
    "tab, kind, inputs, source, first, per_row",
    [
        # (source drawn, entries it holds after the first points, its entries per CSV row; None: not comparable)
        ("frequency response", "response", dict(start=60, stop=140, n=30, duration_s=0.3), "response_source", 2, 1),
        ("run-up", "runup", dict(start=0, stop=20000, n=50, accel_rad_s2=100), "runup_envelope", 2, None),
        ("Campbell", "campbell", dict(start=0, stop=20000, n=300), "campbell_source", 16, 8),  # 8 modes a speed
        # one entry and one CSV row per Poincare sample, at least 60 a run
        ("bifurcation", "bifurcation", dict(start=60, stop=140, n=30, duration_s=1), "bifurcation_source", 60, 1),
    ],
)
def test_a_study_starts_streams_stops_and_exports(server, browser, tmp_path, tab, kind, inputs, source, first, per_row):
    errors = []
    page = open_dashboard(browser, server["url"], errors)
    try:
        open_view(page, tab)
        set_inputs(page, kind, inputs)
        t0 = time.time()
        start(page, kind)
        wait_source(page, source, first)
        first_points = time.time() - t0
        print(f"{kind}: Start to first points {first_points:.2f} s")
        page.locator(f".w-{kind}-stop-button button").first.click()
        text = wait_status(page, kind, ("stopped",), 60)
        assert "it can be exported" in text or "stopped after" in text, text
        data = download(page, kind, "csv", tmp_path)
        assert data.startswith(f"# rotor_core {kind} study: hysteretic ring") and "(stopped early)" in data
        rows = list(csv.reader(io.StringIO(data)))[2:]
        # the figure shows every exported point: the whole study is sent again when it ends, and under load the
        # page can draw that after the status line (seen once with a CPU hog: 60 of 1062 samples shown at first)
        t1 = time.time()
        shown = page.evaluate(SOURCE_LEN_JS, source)
        while per_row is not None and len(rows) * per_row != shown and time.time() - t1 < 15:
            page.wait_for_timeout(200)
            shown = page.evaluate(SOURCE_LEN_JS, source)
        assert rows and (per_row is None or len(rows) * per_row == shown), (len(rows), shown)
        report = download(page, kind, "report", tmp_path)
        assert "rotor_core" in report and "hysteretic ring" in report
        assert errors == [], errors[:3]
    finally:
        page.close()


def test_bifurcation_view_tells_periodic_from_quasi_periodic(server, browser):
    """f_vc = 224 Hz: at f_base = 112 Hz the response repeats every base period; at 138.44 Hz (f_vc / f_base
    the golden ratio) it never repeats, and the 0-1 test says regular: quasi-periodic, not chaotic."""
    page = open_dashboard(browser, server["url"])
    try:
        open_view(page, "bifurcation")
        set_inputs(page, "bifurcation", dict(start=112, stop=138.44, n=2, duration_s=1))
        start(page, "bifurcation")
        wait_status(page, "bifurcation", (": done,",), 180)
        summary = page.locator(".w-bifurcation-summary p").first.inner_text()
        assert "112 Hz: periodic, period 1" in summary, summary
        assert "138.4 Hz: quasi-periodic" in summary, summary
        # every sample is drawn: 112 base periods of the periodic run and at least 1000 of the other. Waited for,
        # not read once: Panel writes a pane's change (the summary, the status) to the socket at once, while a
        # plain Bokeh source's new data follows the callback, so on busy cores the text can arrive first
        # (seen beside a CPU hog: 112 points when the summary was already there)
        wait_source(page, "bifurcation_source", 112 + 1000, 30)
    finally:
        page.close()


def test_a_tapped_response_point_opens_as_a_run(server, browser):
    page = open_dashboard(browser, server["url"])
    try:
        open_view(page, "frequency response")
        set_inputs(page, "response", dict(start=90, stop=130, n=2, duration_s=0.2))
        start(page, "response")
        wait_status(page, "response", (": done,",), 120)
        before = status_text(page)
        # what a tap on the second point does: select it in the browser (the selection syncs to the server);
        # a selection made while the page re-renders can be lost on a busy machine, so it is made again
        t0 = time.time()
        while time.time() - t0 < 90 and active_tab(page) != "single run":
            page.evaluate(
                """() => { const s = Bokeh.documents[0].get_model_by_name('response_source');
                    s.selected.indices = [1]; }"""
            )
            for _ in range(50):
                if active_tab(page) == "single run":
                    break
                page.wait_for_timeout(200)
        while time.time() - t0 < 90 and not ("done" in status_text(page) and status_text(page) != before):
            page.wait_for_timeout(200)
        assert active_tab(page) == "single run"
        assert "130" in page.locator(".w-base_frequency_hz .bk-slider-title").first.inner_text()
        assert "done" in status_text(page)
    finally:
        page.close()


def test_a_shared_link_opens_the_study_view_and_runs_it(server, browser):
    page = new_page(browser, viewport={"width": 1450, "height": 1200})
    try:
        page.goto(server["url"] + "?view=Campbell&campbell.start=0&campbell.stop=9000&campbell.n=4")
        page.locator(".bk-tab.bk-active", has_text="Campbell").first.wait_for(timeout=60000)
        text = wait_status(page, "campbell", (": done,",), 90)
        assert "4 points" in text
        wait_source(page, "campbell_source", 4 * 8, 30)  # 8 modes at each of the 4 speeds
        assert page.evaluate(SOURCE_LEN_JS, "campbell_source") == 4 * 8
        assert page.locator(".w-campbell-stop input").first.input_value().startswith("9000")
    finally:
        page.close()


@pytest.mark.parametrize(
    "query, kind, words",
    [
        # the curve by harmonic balance is off: on the drive line's five bearings a point takes ~25 s (README)
        (
            "view=frequency+response&response.start=60&response.stop=100&response.n=2&response.duration_s=0.2"
            "&response.harmonic_balance=false",
            "response",
            "largest transmissibility",
        ),
        ("view=run-up&runup.start=0&runup.stop=6000&runup.n=20", "runup", "envelope peaks"),
        (
            "view=bifurcation&bifurcation.start=60&bifurcation.stop=80&bifurcation.n=2&bifurcation.duration_s=0.5",
            "bifurcation",
            "60 Hz:",
        ),
    ],
)
def test_each_study_view_runs_on_the_drive_line_from_a_link(server, browser, query, kind, words):
    """The frequency-response, run-up and bifurcation views on the tail-rotor drive line (the Campbell view is
    run on an uploaded copy in test_dashboard.py): each finishes from a shared link and summarises its points."""
    page = new_page(browser, viewport={"width": 1450, "height": 1200})
    try:
        page.goto(server["url"] + "?machine=tail-rotor-driveline&" + query)
        text = wait_status(page, kind, (": done,",), 300)  # CI's shared cores took over 150 s (stop 27)
        assert "2 points" in text or "20 points" in text, text
        page.locator(f".w-{kind}-summary p", has_text=words).first.wait_for(timeout=20000)
    finally:
        page.close()


def wait_new_status(page, before: str, timeout_s: float = 180.0) -> str:
    """The environment view's next final status (done, failed or refused) after ``before``."""
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        text = study_status(page, "environment")
        if text != before and any(w in text for w in (": done,", "failed", "refused")):
            return text
        page.wait_for_timeout(200)
    raise AssertionError(f"environment: status stayed {study_status(page, 'environment')!r}")


def environment_summary(page) -> str:
    return " ".join(page.locator(".w-environment-summary p").all_inner_texts())


def test_the_environment_view_runs_random_motion_a_shock_and_a_record(server, browser, tmp_path):
    """The environment view from the page: the default sine-on-random runs and draws the input PSD beside its
    table and the response PSDs; a shock runs after choosing it; an uploaded record runs; a PSD table with a
    bad line is refused before any work, naming the line."""
    errors = []
    page = open_dashboard(browser, server["url"], errors)
    try:
        open_view(page, "environment")
        set_inputs(page, "environment", dict(duration_s=0.5, max_discard_s=0.2))
        start(page, "environment")
        text = wait_status(page, "environment", (": done,", "failed", "refused"), 180)
        assert ": done," in text, text
        assert page.evaluate(SOURCE_LEN_JS, "environment_input_psd") == 1
        assert page.evaluate(SOURCE_LEN_JS, "environment_psd_table") == 4
        assert page.evaluate(SOURCE_LEN_JS, "environment_response_psd") >= 3
        summary = environment_summary(page)
        assert "clearance open" in summary and "realised PSD / table" in summary, summary
        # a shock
        page.locator(".w-environment-motion_kind select").first.select_option("shock")
        set_inputs(page, "environment", dict(duration_s=0.1, max_discard_s=0))
        before = study_status(page, "environment")
        start(page, "environment")
        text = wait_new_status(page, before)
        assert "done" in text, text
        assert "SRS" in environment_summary(page)
        # a shock's SRS is drawn (60 natural frequencies), in place of the PSD axes a pulse has no use for
        assert page.evaluate(SOURCE_LEN_JS, "environment_srs") == 60
        shown = """() => { const out = {}; for (const m of Bokeh.documents[0]._all_models.values())
          if (m.type === 'Figure' && m.title) out[m.title.text.slice(0, 14)] = m.visible; return out }"""
        figs = page.evaluate(shown)
        assert figs["shock response"] and not figs["foundation acc"] and not figs["response PSDs "], figs
        # a record, uploaded
        path = tmp_path / "flight.csv"
        lines = ["time_s,accel_y_g"] + [
            f"{k * 1e-4:.4f},{0.1 * math.sin(2 * math.pi * 80 * k * 1e-4):.6f}" for k in range(2001)
        ]
        path.write_text("\n".join(lines) + "\n")
        # the upload box is shown once the motion is a record (each motion shows its own inputs)
        assert not page.locator(".w-environment-record").first.is_visible()
        page.locator(".w-environment-motion_kind select").first.select_option("record")
        page.locator(".w-environment-record").first.wait_for(state="visible", timeout=15000)
        page.locator(".w-environment-shock input").first.wait_for(state="hidden", timeout=15000)
        page.locator(".w-environment-record input[type=file]").first.set_input_files(str(path))
        page.locator(".w-environment-record-name", has_text="flight.csv").first.wait_for(timeout=30000)
        set_inputs(page, "environment", dict(duration_s=0.15, max_discard_s=0))
        before = study_status(page, "environment")
        start(page, "environment")
        text = wait_new_status(page, before)
        assert "done" in text, text
        assert "record flight.csv" in environment_summary(page)
        # a bad table line: refused in the status before a study starts
        page.locator(".w-environment-motion_kind select").first.select_option("random")
        box = page.locator(".w-environment-psd_csv textarea").first
        box.fill("frequency_hz,psd_g2_hz\n10,0.01\n5,0.02\n")
        box.press("Tab")
        page.wait_for_timeout(500)
        page.locator(".w-environment-run button").first.click()
        text = wait_status(page, "environment", ("refused",), 30)
        assert "line 3" in text and "increasing" in text, text
        assert errors == [], errors[:3]
    finally:
        page.close()
