"""The dashboard in real headless Chromium against a real `panel serve`."""

import time
import urllib.request

import pytest  # noqa: E402
from browser_helpers import (
    ORBIT_POINTS_JS,
    _run_number,
    move_slider,
    open_dashboard,
    open_offline,
    open_view,
    set_inputs,
    start,
    status_text,
    wait_points,
    wait_status,
)

pytestmark = pytest.mark.browser


def test_page_loads_without_console_errors(server, browser):
    errors, failed = [], []
    page = open_dashboard(browser, server["url"], errors, failed)
    page.wait_for_timeout(1000)
    assert errors == [] and failed == []
    assert urllib.request.urlopen(server["base"] + "/liveness", timeout=5).status == 200
    page.close()


@pytest.mark.alone  # its time bound
def test_the_page_opens_on_a_finished_meaningful_run(server, browser):
    """Nothing to press: the first run (4200 rpm, f_base = 100 Hz, A = 0.2 mm, hysteretic ring) starts when
    the page connects and finishes within seconds, with its orbit, spectrum labels and tone table drawn."""
    t0 = time.time()
    page = open_dashboard(browser, server["url"])
    took = time.time() - t0
    print(f"page open to first run done: {took:.1f} s")
    assert page.evaluate(ORBIT_POINTS_JS) > 0
    page.locator(".tabulator-row").first.wait_for(timeout=20000)
    labels = page.evaluate("() => Bokeh.documents[0].get_model_by_name('peak_label_source').data.text.length")
    page.close()
    assert labels > 0
    assert took < 30.0


def test_a_value_that_cannot_run_is_refused_at_its_box(server, browser):
    page = open_dashboard(browser, server["url"])
    page.get_by_text("Advanced parameters (Run to apply)").click()
    page.get_by_text("Solver", exact=True).click()
    box = page.locator(".w-newmark_beta input").first
    box.fill("0")
    box.press("Enter")
    page.locator(".w-input-error", has_text="unconditionally stable").first.wait_for(timeout=10000)
    t0 = time.time()
    while box.input_value() not in ("0.25", "0.250") and time.time() - t0 < 5:
        page.wait_for_timeout(100)
    assert float(box.input_value()) == 0.25
    page.close()


def test_a_refused_run_length_or_study_input_shows_the_value_in_force(server, browser):
    """Run seconds -1 and a study's n = 0: the box goes back to the value in force, the status says why."""
    page = open_dashboard(browser, server["url"])
    box = page.locator(".w-run-seconds input").first
    shown = box.input_value()
    for typed in ("-1", "1e9"):
        box.fill(typed)
        box.press("Enter")
        page.locator(".w-status", has_text=f"{float(typed):g} refused").first.wait_for(timeout=10000)
        t0 = time.time()
        while box.input_value() != shown and time.time() - t0 < 5:
            page.wait_for_timeout(100)
        assert box.input_value() == shown, typed
    open_view(page, "Campbell")
    n = page.locator(".w-campbell-n input").first
    before = n.input_value()
    n.fill("0")
    n.press("Enter")
    page.locator(".w-campbell-status", has_text="0 refused").first.wait_for(timeout=10000)
    t0 = time.time()
    while n.input_value() != before and time.time() - t0 < 5:
        page.wait_for_timeout(100)
    assert n.input_value() == before
    page.close()


@pytest.mark.alone  # its time bound
def test_slider_starts_a_run_whose_points_arrive_and_table_fills(server, browser):
    errors, failed = [], []
    page = open_dashboard(browser, server["url"], errors, failed)
    t0 = time.time()
    move_slider(page, 0, 0.25)  # shaft speed to ~5000 rpm
    wait_points(page)
    latency = time.time() - t0
    print(f"slider release to first orbit points: {latency:.2f} s")
    # a bound for "they arrive", not a speed target (1.1-1.6 s here, idle; 4.3 s beside a second browser suite):
    # the README's latencies are the measurement
    assert latency < 30.0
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
    try:
        run_s = page.locator(".w-run-seconds input").first  # 'Run seconds'
        run_s.fill("20")
        run_s.press("Enter")
        move_slider(page, 0, 0.3)
        first = _run_number(page)
        wait_points(page)
        move_slider(page, 2, 0.1)  # base frequency: a new run while the first still goes
        t0 = time.time()
        while _run_number(page) <= first and time.time() - t0 < 10:
            page.wait_for_timeout(50)
        text = status_text(page)
        assert _run_number(page) == first + 1, text
    finally:
        page.get_by_role("button", name="Stop", exact=True).click()  # do not leave a 20 s run behind
        page.close()


WAVE_END_JS = """() => { const s = Bokeh.documents[0].get_model_by_name('wave_source');
  const t = s.data.t; return t.length ? t[t.length - 1] : -1 }"""


def test_run_pressed_as_a_typed_length_is_sent_runs_that_length(server, browser):
    """A run length typed and Run clicked in one instant (the change and the click reach the server together):
    Panel then handles the click on the loop without the document lock; the run's request ended half made
    (_pending_writes RuntimeError in the server's log, the page waiting until the idle worker was replaced: CI,
    stop 29, under load). Each click must run, with the length just typed."""
    page = open_dashboard(browser, server["url"])
    try:
        box = page.locator(".w-run-seconds input").first.element_handle()
        run = page.get_by_role("button", name="Run", exact=True).element_handle()
        first = _run_number(page)
        for i, seconds in enumerate((0.4, 0.6)):
            page.evaluate(
                "([box, run, v]) => { box.value = v; box.dispatchEvent(new Event('change', {bubbles: true}));"
                " run.click() }",
                [box, run, str(seconds)],
            )
            t0 = time.time()
            while f"run {first + 1 + i}: done" not in status_text(page) and time.time() - t0 < 60:
                page.wait_for_timeout(200)
            assert f"run {first + 1 + i}: done" in status_text(page), status_text(page)
            assert abs(page.evaluate(WAVE_END_JS) - seconds) < 0.05, (seconds, page.evaluate(WAVE_END_JS))
    finally:
        page.close()


def test_report_download_opens_offline(server, browser, tmp_path):
    page = open_dashboard(browser, server["url"])  # its first run has finished: report that one
    with page.expect_download(timeout=60000) as dl:
        page.get_by_role("button", name="Report (HTML, offline)").click()
    path = tmp_path / "report.html"
    dl.value.save_as(path)
    page.close()
    assert "Combination-resonance table" in path.read_text()
    seen = open_offline(browser, path)
    assert seen["external"] == [] and seen["errors"] == []
    assert seen["canvases"] > 0  # the plots rendered


def test_a_link_opens_the_tail_rotor_drive_line_drawn_and_run(server, browser):
    """`?machine=tail-rotor-driveline`: the page draws the drive line (its title names the model, five bearings)
    and its first run on it finishes, with the modes line naming the model and the paper's ring choice hidden."""
    page = open_dashboard(browser, server["url"] + "?machine=tail-rotor-driveline")
    title = page.evaluate(
        "() => Bokeh.documents[0].all_models ? [...Bokeh.documents[0].all_models].map(m => m.text)"
        ".filter(t => typeof t === 'string' && t.startsWith('tail-rotor drive line')) : []"
    )
    assert title and "5 bearings" in title[0]
    page.locator(".w-modes", has_text="model 'tail-rotor drive line'").first.wait_for(timeout=60000)
    assert not page.locator(".w-ring-choice").first.is_visible()  # the paper's ring choice: not this machine's
    assert "done" in status_text(page)
    page.close()


def test_a_model_file_uploaded_in_the_page_is_edited_studied_and_not_put_in_a_link(server, browser, tmp_path):
    """The drive line's file dropped on the page's model box: its run names the model, its bearing card edits a
    hanger's clearance (the machine becomes the edited file, which the next run names), the link says it cannot
    carry it, and the Campbell view runs on it and finds the drive line's own critical speeds."""
    from rotor_core.model.resolve import model_path

    path = tmp_path / "my_line.toml"
    path.write_bytes(model_path("tail-rotor-driveline").read_bytes())
    errors = []
    page = open_dashboard(browser, server["url"], errors)
    try:
        page.locator(".card-title", has_text="Open a model file").first.click()  # the box's card, opened
        page.locator(".w-model-upload input[type=file]").first.set_input_files(str(path))
        page.locator(".w-modes", has_text="model 'tail-rotor drive line'").first.wait_for(timeout=120000)
        page.locator(".card-title", has_text="hanger 1: node").first.click()
        box = page.locator(".w-bearing-hanger_1-ball-clearance_m input").first
        box.wait_for(timeout=10000)
        # the card says what its hysteretic ring's 1.5e6 N/m means: storage at 100 Hz, softer to a steady load
        ring = page.locator(".w-bearing-hanger_1-ring-stiffness p").first.inner_text()
        assert "hysteretic ring: static 6.881e+05 N/m; at 100 Hz storage 1.5e+06 N/m" in ring, ring
        box.fill("5e-6")
        box.press("Enter")
        page.locator(".w-modes", has_text="model 'tail-rotor drive line, edited'").first.wait_for(timeout=120000)
        page.locator(".w-share p", has_text="cannot carry").first.wait_for(timeout=20000)
        open_view(page, "Campbell")
        set_inputs(page, "campbell", dict(start=0, stop=6000, n=4))
        start(page, "campbell")
        text = wait_status(page, "campbell", (": done,",), 120)
        assert "4 points" in text
        page.locator(".w-campbell-summary p", has_text="1X 4124 rpm (68.7 Hz, forward)").first.wait_for(timeout=20000)
        assert errors == [], errors[:3]
    finally:
        page.close()
