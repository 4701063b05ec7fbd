"""A/B in real headless Chromium (issue 38 item 3): the single run and the frequency-response view each pin a
finished result as A, run B after a change, draw A beneath B in the page's own figures, list what differs, and
download a comparison report that opens offline with both."""

import pytest
from browser_helpers import (
    move_slider,
    open_dashboard,
    open_offline,
    open_view,
    set_inputs,
    start,
    status_text,
    wait_status,
)

pytestmark = pytest.mark.browser

#: how many renderers the page's Bokeh document holds named "pinned", and how many points the first one has
PINNED_JS = """() => { const d = Bokeh.documents[0]; let n = 0, first = -1;
  for (const m of d._all_models.values()) {
    if (m.type === 'GlyphRenderer' && m.name === 'pinned') {
      if (first < 0) { const k = Object.keys(m.data_source.data)[0]; first = m.data_source.data[k].length; }
      n += 1; } }
  return [n, first] }"""


def wait_js(page, js: str, ok, timeout_ms: int = 30000):
    waited = 0
    while waited < timeout_ms:
        value = page.evaluate(js)
        if ok(value):
            return value
        page.wait_for_timeout(200)
        waited += 200
    raise AssertionError(f"{js[:60]}... gave {page.evaluate(js)!r}")


def pane_text(page, css: str, words: str) -> str:
    """A Markdown pane's text (its paragraphs, list items and table cells; the pane's host holds it in a shadow
    root) once it says ``words``."""
    page.locator(f".{css} p", has_text=words).first.wait_for(timeout=30000)
    return "\n".join(page.locator(f".{css} p, .{css} li, .{css} td").all_inner_texts())


def download(page, css: str, tmp_path, name: str):
    with page.expect_download(timeout=90000) as dl:
        page.locator(f".{css} button").first.click()
    path = tmp_path / name
    dl.value.save_as(path)
    return path


def test_a_pinned_run_and_a_pinned_frequency_response_are_drawn_beneath_b(server, browser, tmp_path):
    page = open_dashboard(browser, server["url"])
    try:
        page.locator(".w-pin-run button").first.click()
        # the orbit (1 line) and both spectra (x and y each): 5 pinned renderers, the orbit's with its points
        n, points = wait_js(page, PINNED_JS, lambda v: v[0] >= 5)
        assert n == 5 and points > 100
        move_slider(page, 1, 0.8)  # the loss factor: B runs
        page.locator("pre", has_text="run 2: done").first.wait_for(timeout=90000)
        text = pane_text(page, "w-comparison", "B is run 2")
        assert "A is run 1" in text and "loss_factor: A 0.12" in text and "pp_y [um]" in text, text
        assert "done" in status_text(page)
        report = download(page, "w-compare-report", tmp_path, "run_ab.html")
        html = report.read_text()
        assert "rotor_core comparison: two runs" in html and "loss_factor" in html
        seen = open_offline(browser, report)
        assert seen["canvases"] >= 4 and not seen["external"] and not seen["errors"], seen

        open_view(page, "frequency response")
        set_inputs(page, "response", dict(start=90, stop=110, n=2, duration_s=0.2))
        start(page, "response")
        wait_status(page, "response", (": done,",), 180)
        page.locator(".w-response-pin button").first.click()
        page.locator(".w-response-comparison", has_text="A is study").first.wait_for(timeout=30000)
        set_inputs(page, "response", dict(n=3))
        start(page, "response")
        wait_status(page, "response", (": done,",), 180)
        text = pane_text(page, "w-response-comparison", "values both have")
        assert "study: n: A 2, B 3" in text and "values both have" in text, text
        command = page.locator(".w-response-command pre").first.inner_text()
        assert command.startswith("rotor-core study response ") and "--field n=3" in command
        report = download(page, "w-response-compare", tmp_path, "response_ab.html")
        assert "B - A at the values both studies have" in report.read_text()
    finally:
        page.close()


def test_copy_as_command_puts_the_shown_command_on_the_clipboard(server, browser):
    """ "Copy the run as a command" copies the single run's ``rotor-core simulate`` line the page shows (which
    reproduces its numbers: tests/test_app.py), and a study view's "Copy as command" its ``rotor-core study``
    line (tests/test_compare.py), in the browser, with no round trip."""
    from browser_helpers import new_page

    page = new_page(
        browser, viewport={"width": 1450, "height": 1200}, permissions=["clipboard-read", "clipboard-write"]
    )
    try:
        page.goto(server["url"])
        page.locator("pre", has_text="run 1: done").first.wait_for(timeout=90000)
        # one spectrum at a time: the log/linear switch shows one figure and hides the other (both were drawn)
        spectra = """() => { const out = {}; for (const m of Bokeh.documents[0]._all_models.values()) {
          if (m.type === 'Figure' && m.title && m.title.text.startsWith('amplitude spectrum'))
            out[m.y_scale.type] = m.visible; } return out }"""
        assert page.evaluate(spectra) == {"LogScale": True, "LinearScale": False}
        page.locator(".w-spectrum-scale button", has_text="linear").first.click()
        page.wait_for_timeout(500)
        assert page.evaluate(spectra) == {"LogScale": False, "LinearScale": True}
        shown = page.locator(".w-share code").first.inner_text()
        assert shown.startswith("rotor-core simulate ")
        page.locator(".w-copy-command button").first.click()
        page.wait_for_timeout(300)
        assert page.evaluate("() => navigator.clipboard.readText()") == shown

        open_view(page, "Campbell")
        set_inputs(page, "campbell", dict(start=0, stop=6000, n=4))
        start(page, "campbell")
        wait_status(page, "campbell", (": done,",), 120)
        line = page.locator(".w-campbell-command pre").first.inner_text()
        page.locator(".w-campbell-copy-command button").first.click()
        page.wait_for_timeout(300)
        assert page.evaluate("() => navigator.clipboard.readText()") == line
        assert line.startswith("rotor-core study campbell ") and "--field n=4" in line
    finally:
        page.close()
