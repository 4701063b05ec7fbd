"""A real `panel serve` of the dashboard on loopback and Debian's headless Chromium driven by Playwright."""

import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import pytest
from rotor_dashboard.session import WEBSOCKET_MAX_MESSAGE_BYTES

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: the ways the dashboard is served: the README's console script, ``python -m panel`` and the container's script
SERVE_WAYS = ("console", "module", "script")


#: every server log of this run: a traceback written to one during a test fails that test (conftest)
SERVER_LOGS: list = []


#: a page that went away mid-exchange (tests close and reload pages mid-run), each beside Bokeh's "Failed sending
#: message as connection was closed": Tornado's write task to it fails and asyncio logs it unretrieved; or, on a
#: loaded machine, Bokeh still handles a message of a connection it has detached (its ``session`` asserts)
CLOSED_PAGE = (
    lambda record: record.rstrip().endswith("tornado.websocket.WebSocketClosedError"),
    lambda record: "bokeh/server/connection.py" in record and "assert self._session is not None" in record,
)


def server_log_tracebacks(offsets: dict) -> list[str]:
    """The tracebacks written to each server log after ``offsets`` (path -> size at the test's start; a log not
    in it, from a server started during the test, is read from its beginning)."""
    found = []
    for path in SERVER_LOGS:
        try:
            with open(path, errors="replace") as fh:
                fh.seek(offsets.get(path, 0))
                text = fh.read()
        except OSError:
            continue
        for record in re.split(r"\n(?=\d{4}-\d\d-\d\d \d\d:\d\d:\d\d)", text):  # one per log line
            if "Traceback (most recent call last):" in record and not any(gone(record) for gone in CLOSED_PAGE):
                found.append(record[-1500:])
    return found


def start_server(extra_args=(), env=None, script=False, how: str = "console", cwd: str = ROOT) -> dict:
    """`panel serve` of the dashboard on a free loopback port: ``how`` is "console" (the `panel` console script
    beside this Python, as the README serves it), "module" (``python -m panel serve``, which also puts the working
    directory on sys.path) or "script" (scripts/serve.sh, the container's command with its own flags, configured by
    ``env``; ``script=True`` means the same); waits for /liveness. Returns {url, base, proc}. The suite's servers
    keep no warm worker (ROTOR_WARM_WORKERS=0: its tests count worker processes) unless ``env`` asks for one."""
    env = {"ROTOR_WARM_WORKERS": "0", **(env or {})}
    port = free_port()
    how = "script" if script else how
    if how == "script":
        env = dict(env or {}, ADDRESS="127.0.0.1", PORT=str(port), ALLOWED_ORIGIN=f"127.0.0.1:{port}")
        env["PYTHON"] = sys.executable
    serve = (
        [os.path.join(os.path.dirname(sys.executable), "panel")]
        if how == "console"
        else [sys.executable, "-m", "panel"]
    )
    cmd = (
        ["sh", "scripts/serve.sh"]
        if how == "script"
        else [
            *serve,
            "serve",
            "app/dashboard.py",
            "--address",
            "127.0.0.1",
            "--port",
            str(port),
            "--allow-websocket-origin",
            f"127.0.0.1:{port}",
            "--liveness",
            "--check-unused-sessions",
            "1000",
            "--unused-session-lifetime",
            "1000",
            "--plugins",
            "rotor_dashboard.downloads",
            "--websocket-max-message-size",
            str(WEBSOCKET_MAX_MESSAGE_BYTES),
            *extra_args,
        ]
    )
    # the log goes to a file: a pipe nobody reads fills up over a long test and stalls the server
    log = tempfile.NamedTemporaryFile("w+", prefix="panel-serve-", suffix=".log", delete=False)
    proc = subprocess.Popen(
        cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, text=True, env=dict(os.environ, **(env or {}))
    )
    proc.log_path = log.name
    SERVER_LOGS.append(log.name)
    base = f"http://127.0.0.1:{port}"
    t0 = time.time()
    while time.time() - t0 < 60:
        try:
            if urllib.request.urlopen(base + "/liveness", timeout=2).status == 200:
                break
        except OSError:
            time.sleep(0.3)
    else:
        proc.kill()
        raise RuntimeError("panel serve did not come up: " + open(log.name).read()[-3000:])
    return dict(url=base + "/dashboard", base=base, proc=proc)


def stop_server(srv: dict) -> None:
    srv["proc"].terminate()
    try:
        srv["proc"].wait(10)
    except subprocess.TimeoutExpired:
        srv["proc"].kill()


@pytest.fixture(scope="session")
def server():
    srv = start_server()
    yield srv
    stop_server(srv)


#: every request a page made to anything but loopback (blocked); the suite fails on any (conftest)
EXTERNAL_REQUESTS: list = []
LOCAL_PREFIXES = ("http://127.0.0.1:", "ws://127.0.0.1:", "http://localhost:", "ws://localhost:", "data:", "blob:")


def _block_external(route) -> None:
    url = route.request.url
    if url.startswith(LOCAL_PREFIXES) or url.startswith("file:"):
        route.continue_()
    else:
        EXTERNAL_REQUESTS.append(url)
        route.abort()


def new_page(browser, **kw):
    """A page in its own context with every non-loopback request blocked and recorded."""
    ctx = browser.new_context(**kw)
    ctx.route("**/*", _block_external)
    page = ctx.new_page()
    # a page's load waits for the server's document; on CI's two shared cores, right after a test that ran eight
    # sessions, one took longer than Playwright's 30 s default (stop 27): a wait, not a figure under test
    page.set_default_navigation_timeout(90000)
    page.on("close", lambda _: ctx.close())
    return page


@pytest.fixture(scope="session")
def browser():
    from playwright.sync_api import sync_playwright

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        yield b
        b.close()


ORBIT_POINTS_JS = """() => { const d = (window.Bokeh && Bokeh.documents[0]); if (!d) return -1;
  const s = d.get_model_by_name('orbit_source'); return s ? s.data.x.length : -1 }"""


def open_dashboard(browser, url, errors=None, failed=None, wait_first_run=True):
    page = new_page(browser, viewport={"width": 1450, "height": 1200})
    if errors is not None:
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
    if failed is not None:
        page.on("requestfailed", lambda r: failed.append(r.url))
    page.goto(url)
    page.get_by_role("button", name="Run", exact=True).wait_for(timeout=60000)
    if wait_first_run:  # the page starts its first run by itself: wait until it has finished
        page.locator("pre", has_text="run 1: done").first.wait_for(timeout=90000)
    return page


def status_text(page) -> str:
    return page.locator("pre").first.inner_text() if page.locator("pre").count() else ""


def _run_number(page) -> int:
    import re

    m = re.search(r"run (\d+)", status_text(page))
    return int(m.group(1)) if m else 0


def move_slider(page, index: int, fraction: float, timeout_s: float = 15.0):
    """Click a slider's track at a fraction of its width (one 'release', i.e. one throttled change) and wait
    until the status shows the new run; a click that lands while the page re-renders is repeated."""
    track = page.locator(".noUi-target").nth(index)
    before = _run_number(page)
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        box = track.bounding_box()
        page.mouse.click(box["x"] + fraction * box["width"], box["y"] + box["height"] / 2)
        for _ in range(30):
            if _run_number(page) > before:
                return
            page.wait_for_timeout(100)
    raise AssertionError(f"slider {index} did not start a run: {status_text(page)!r}")


def wait_points(page, timeout_s=60.0) -> float:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        if page.evaluate(ORBIT_POINTS_JS) > 0:
            return time.time() - t0
        page.wait_for_timeout(20)
    raise AssertionError("no orbit points arrived")


def click_run(page, timeout_s=20.0):
    """Press Run until the status shows a run started (a click landing during a re-render can be lost)."""
    button = page.get_by_role("button", name="Run", exact=True)
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        button.click()
        for _ in range(30):
            if "run " in status_text(page):
                return
            page.wait_for_timeout(100)
    raise AssertionError(f"Run did not start a run: {status_text(page)!r}")


def open_offline(browser, path, settle_ms: int = 1500) -> dict:
    """Open a saved report in a fresh context with every non-file request blocked and recorded; returns what
    happened: {canvases, errors (console), external (requests that left the file), failed}."""
    ctx = browser.new_context()
    page = ctx.new_page()
    seen = dict(errors=[], external=[], failed=[])
    page.on("console", lambda m: seen["errors"].append(m.text) if m.type == "error" else None)
    page.on("requestfailed", lambda r: seen["failed"].append(r.url))

    def route(r):
        if r.request.url.startswith("file:"):
            r.continue_()
        else:
            seen["external"].append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.goto(path.as_uri())
    page.wait_for_timeout(settle_ms)
    seen["canvases"] = page.locator("canvas").count()
    ctx.close()
    return seen


# ---------------------------------------------------------------------------------------------- study views
SOURCE_LEN_JS = """(name) => { const d = (window.Bokeh && Bokeh.documents[0]); if (!d) return -1;
  const s = d.get_model_by_name(name); if (!s) return -1; const k = Object.keys(s.data)[0];
  return k === undefined ? 0 : s.data[k].length }"""


def tab(page, name: str):
    return page.locator(".bk-tab", has_text=name).filter(has_text=name).first


def open_view(page, name: str) -> None:
    tab(page, name).click()
    page.wait_for_timeout(300)


def active_tab(page) -> str:
    return page.locator(".bk-tab.bk-active").first.inner_text()


def set_inputs(page, kind: str, values: dict) -> None:
    for name, value in values.items():
        box = page.locator(f".w-{kind}-{name} input").first
        box.fill(str(value))
        box.press("Enter")
    page.wait_for_timeout(300)  # the last value reaches the server before Start


def study_status(page, kind: str) -> str:
    loc = page.locator(f".w-{kind}-status pre")
    return loc.first.inner_text() if loc.count() else ""


def wait_status(page, kind: str, words: tuple, timeout_s: float = 120.0) -> str:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        text = study_status(page, kind)
        if any(w in text for w in words):
            return text
        page.wait_for_timeout(200)
    raise AssertionError(f"{kind}: status {study_status(page, kind)!r} never showed {words}")


def start(page, kind: str) -> float:
    """Press Start (again if a click lands during a re-render) until the status shows the study started."""
    t0 = time.time()
    while time.time() - t0 < 20:
        page.locator(f".w-{kind}-run button").first.click()
        for _ in range(30):
            if "study " in study_status(page, kind):
                return time.time() - t0
            page.wait_for_timeout(100)
    raise AssertionError(f"Start did not start the {kind} study: {study_status(page, kind)!r}")


def wait_source(page, name: str, at_least: int, timeout_s: float = 120.0) -> float:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        if page.evaluate(SOURCE_LEN_JS, name) >= at_least:
            return time.time() - t0
        page.wait_for_timeout(100)
    raise AssertionError(f"{name} never reached {at_least} points")
