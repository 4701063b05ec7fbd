"""No script from a link, a box or a file: a shared link carrying markup in every parameter's value (each of
rotor_core's FIELDS, the session's and every study view's settings) and in its keys, markup typed into every
parameter box, and an uploaded parameters file with markup in a key and a value. None of it runs; the page shows
the refused values as text at its top and keeps running; bad bytes in a query are refused, not fatal."""

import json
import time
from urllib.parse import quote

import pytest
from browser_helpers import open_dashboard

from rotor_core import RotorParams
from rotor_core.params import FIELDS, GROUPS, live_params

pytestmark = pytest.mark.browser

MARK = 'x"><img src=x onerror="window.__xss=(window.__xss||0)+1"><script>window.__xss=99</script>'
SESSION_KEYS = ("preset", "run_seconds", "orbit_node", "view")
STUDY_KEYS = ("response.start", "response.variable", "campbell.n", "runup.accel_rad_s2", "bifurcation.stop")


def ran(page) -> int:
    return page.evaluate("() => window.__xss || 0")


def notice(page) -> str:
    loc = page.locator(".w-link-notice p")  # the Markdown's paragraph, inside the pane's shadow root
    loc.first.wait_for(timeout=20000)
    return loc.first.inner_text()


def test_a_link_with_markup_in_every_value_and_key_runs_nothing(server, browser):
    live = list(live_params())  # first: the notice lists the first refusals with their values
    keys = [*live, *(k for k in FIELDS if k not in live), *SESSION_KEYS, *STUDY_KEYS]
    query = "&".join(f"{quote(k)}={quote(MARK)}" for k in keys)
    query += f"&{quote('campbell.' + MARK)}=1&{quote(MARK)}=2"
    page = open_dashboard(browser, server["url"] + "?" + query)  # the first run still finishes
    text = notice(page)
    assert "<img src=x" in text  # shown as the characters it is
    assert f"{len(keys) + 2} value(s)" in text
    assert ran(page) == 0
    page.close()


def test_the_address_bar_carries_the_checked_link_and_follows_the_view(server, browser):
    """The address bar is the view's share link (Panel's Location): after a link with markup and a good value
    it holds the values the page runs with, none of the markup; a slider moved puts its value there; a reload
    opens the same operating point."""
    from urllib.parse import parse_qs, urlparse

    from browser_helpers import move_slider

    page = open_dashboard(browser, server["url"] + f"?speed_rpm=3000&base_frequency_hz={quote(MARK)}")

    def query() -> dict:
        return {k: v[0] for k, v in parse_qs(urlparse(page.url).query).items()}

    t0 = time.time()
    while "onerror" in page.url and time.time() - t0 < 20:
        page.wait_for_timeout(200)
    assert "onerror" not in page.url and "script" not in page.url
    assert float(query()["speed_rpm"]) == 3000 and float(query()["base_frequency_hz"]) == 100
    move_slider(page, 0, 0.8)  # the speed slider
    t0 = time.time()
    while float(query()["speed_rpm"]) == 3000 and time.time() - t0 < 20:
        page.wait_for_timeout(200)
    speed = float(query()["speed_rpm"])
    assert speed != 3000
    page.reload()
    page.locator("pre", has_text="run 1: done").first.wait_for(timeout=90000)
    # the reloaded session runs at that speed: its own share link (made from its state) says so
    href = page.locator(".w-share a").first.get_attribute("href")
    assert float(parse_qs(urlparse(href).query)["speed_rpm"][0]) == speed
    assert ran(page) == 0
    page.close()


def test_bad_bytes_in_a_query_are_refused_not_fatal(server, browser):
    page = open_dashboard(browser, server["url"] + "?base_frequency_hz=%ff%fe&speed_rpm=3000")
    text = notice(page)
    assert "base_frequency_hz: not UTF-8" in text and "1 value(s)" in text  # speed_rpm=3000 was taken
    assert "speed_rpm = 3000" in text  # what the page runs with instead
    page.close()


def test_markup_typed_into_every_box_runs_nothing(server, browser):
    page = open_dashboard(browser, server["url"])
    # each card's boxes are built when it first opens (147 models on the server's loop): on CI's two shared cores
    # beside another browser test a click waited past Playwright's 30 s default (a CPU hog beside it, this stop)
    page.get_by_text("Advanced parameters (Run to apply)").click(timeout=90_000)
    for group in GROUPS:  # each component's card
        page.get_by_text(group.capitalize(), exact=True).first.click(timeout=90_000)
    page.wait_for_timeout(500)
    typed = 0
    for name in FIELDS:
        box = page.locator(f".w-{name} input")
        if box.count() == 0 or not box.first.is_visible():
            continue
        box.first.fill(MARK)
        box.first.press("Enter")
        typed += 1
    page.wait_for_timeout(1500)
    assert typed >= 10, typed
    assert ran(page) == 0
    page.close()


def test_an_uploaded_file_with_markup_in_a_key_and_a_value_runs_nothing(server, browser, tmp_path):
    page = open_dashboard(browser, server["url"])
    page.locator(".card-title", has_text="Load parameters").first.click()  # the box's card, opened
    box = page.locator(".w-params-upload input[type=file]").first
    big = tmp_path / "big.json"
    big.write_text("[" * 20_000_000)  # 20 MB: refused in the browser, never sent (it dropped the websocket)
    box.set_input_files(str(big))
    page.wait_for_timeout(1500)
    previous = ""
    for i, content in enumerate(
        [{"parameters": {MARK: 1}}, {"parameters": {"ring_model": MARK}}, {"speed_rpm": True}, "[" * 50000]
    ):
        path = tmp_path / f"p{i}.json"
        path.write_text(content if isinstance(content, str) else json.dumps(content))
        box.set_input_files(str(path))
        t0 = time.time()
        text = ""
        while time.time() - t0 < 10:  # each file's refusal (each says something else) replaces the last one
            text = (
                page.locator(".w-link-notice p").first.inner_text() if page.locator(".w-link-notice p").count() else ""
            )
            if "uploaded file was refused" in text and text != previous:
                break
            page.wait_for_timeout(200)
        assert "uploaded file was refused" in text and text != previous, (i, text)  # alive after the 20 MB file
        previous = text
    # a good file just under the page's stated limit passes the server's websocket message limit (set to match)
    from rotor_dashboard.session import MAX_UPLOAD_BYTES

    rotor = RotorParams.preset("paper")
    rotor.speed_rpm = 3123.0
    good = rotor.to_json()
    path = tmp_path / "padded.json"
    path.write_text(good + " " * (MAX_UPLOAD_BYTES - 100 - len(good)))
    box.set_input_files(str(path))
    page.locator(".w-share a[href*='speed_rpm=3123']").first.wait_for(timeout=20000)
    assert ran(page) == 0
    page.close()


def test_a_link_value_of_5000_digits_is_refused_and_the_page_builds(server, browser):
    """Panel parses every query value when it serves a page; 5000 nines raised Python's 4300-digit integer limit
    there, before this page's code, and the page never built. The page's own Location leaves such a value out
    and the link guard says so."""
    page = open_dashboard(browser, server["url"] + "?speed_rpm=" + "9" * 5000 + "&base_frequency_hz=80")
    text = notice(page)
    assert "speed_rpm: a value of 5,000 characters (at most 200)" in text
    assert "9" * 300 not in page.url and "base_frequency_hz=80" in page.url
    page.close()
