"""Serving for real: a closed tab's worker ends within 2 s, the server's memory stays flat over 10 sessions,
the worker cap queues sessions and says so, an unauthenticated browser never reaches the dashboard, and the
health check answers while runs go."""

import time
import urllib.request

import psutil
import pytest
from browser_helpers import new_page, open_dashboard, start_server, status_text, stop_server, wait_points

# bounds on times and load: scripts/test.sh runs these alone, not beside the parallel browser tests
pytestmark = [pytest.mark.browser, pytest.mark.alone]


def worker_pids(proc) -> set:
    """The server's worker processes (spawned children; not multiprocessing's resource tracker)."""
    out = set()
    for c in proc.children(recursive=True):
        try:
            if "spawn_main" in " ".join(c.cmdline()) and "resource_tracker" not in " ".join(c.cmdline()):
                out.add(c.pid)
        except psutil.Error:
            pass
    return out


def wait_until(cond, timeout_s: float, step_s: float = 0.05) -> float:
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout_s:
        if cond():
            return time.perf_counter() - t0
        time.sleep(step_s)
    raise AssertionError(f"not within {timeout_s} s")


def ended(pid: int) -> bool:
    """The process is gone or a zombie. One query: a check that it exists and then a second look could see it
    reaped in between (psutil.NoSuchProcess: the local CI run at stop 33)."""
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


def test_a_closed_tabs_worker_ends_within_two_seconds(server, browser):
    proc = psutil.Process(server["proc"].pid)
    wait_until(lambda: not worker_pids(proc), 20)  # earlier tests' workers gone
    page = open_dashboard(browser, server["url"], wait_first_run=False)
    wait_until(lambda: len(worker_pids(proc)) == 1, 20)
    (pid,) = worker_pids(proc)
    page.close()
    t0 = time.perf_counter()
    wait_until(lambda: ended(pid), 10)
    took = time.perf_counter() - t0
    print(f"closed tab -> worker gone in {took:.2f} s")
    assert took < 2.0


CYCLES = 10


def test_server_memory_is_flat_over_ten_sessions(server, browser):
    """10 times: open the page (its document built, its worker started on connect), close it. The server's
    resident memory after them against after the first 5 (warm-up: imports, caches, the first documents).
    Ten, not fifty as before stop 33: fifty took 16 min of CI's 90 (each cycle starts a worker); a kept
    document (~20 MB) still shows as 200 MB over ten, against the bound's 40 MB."""
    proc = psutil.Process(server["proc"].pid)

    def cycle():
        page = new_page(browser, viewport={"width": 1450, "height": 1200})
        page.goto(server["url"])
        page.get_by_role("button", name="Run", exact=True).wait_for(timeout=60000)
        page.close()

    # how soon one closed tab's worker ends is the test above's; here the wait only has to outlast five workers
    # started and closed in a row on two shared cores (over 20 s on CI at stop 27)
    for _ in range(5):
        cycle()
    wait_until(lambda: not worker_pids(proc), 60)
    time.sleep(2.5)  # sessions discarded (--unused-session-lifetime 1 s)
    rss0 = proc.memory_info().rss / 2**20
    t0 = time.perf_counter()
    for _ in range(CYCLES):
        cycle()
    wait_until(lambda: not worker_pids(proc), 60)
    time.sleep(2.5)
    rss1 = proc.memory_info().rss / 2**20
    print(
        f"\nserver RSS after 5 sessions {rss0:.0f} MB, after {CYCLES} more {rss1:.0f} MB ({rss1 - rss0:+.1f} MB, "
        f"{(rss1 - rss0) / CYCLES * 1024:.0f} kB a session; {time.perf_counter() - t0:.0f} s)"
    )
    # flat: under 40 MB over the ten (stop 33: +0.2 MB over twenty cycles idle, +5.0 MB over ten beside a CPU
    # hog; a one-off growth weighs more over ten cycles than over fifty), against ~200 MB if documents were kept
    assert rss1 - rss0 < 40.0
    assert not worker_pids(proc)


def test_the_worker_cap_queues_a_session_and_says_so(browser):
    srv = start_server(env={"ROTOR_MAX_WORKERS": "1", "ROTOR_IDLE_RECLAIM_S": "3600"})
    try:
        proc = psutil.Process(srv["proc"].pid)
        first = open_dashboard(browser, srv["url"])
        second = new_page(browser, viewport={"width": 1450, "height": 1200})
        second.goto(srv["url"])  # its first run asks for a worker: it waits, and says so
        wait_until(lambda: "waiting for a simulation worker" in status_text(second), 30, 0.2)
        assert len(worker_pids(proc)) == 1
        first.close()  # its worker goes; the waiting run starts on a new one
        wait_points(second, 60)
        assert len(worker_pids(proc)) == 1
        second.close()
    finally:
        stop_server(srv)


SECRET = "test-cookie-secret-0123456789-abcdef"  # 36 bytes: serve.sh asks for at least 32


def test_an_unauthenticated_browser_does_not_reach_the_dashboard(browser):
    """Served by scripts/serve.sh (the container's command) with ROTOR_BASIC_AUTH set: a plain request and a
    browser without the password get the login page (which loads nothing from outside), never the dashboard;
    a wrong password stays there; the right one gets in; the health check stays open."""
    srv = start_server(env={"ROTOR_BASIC_AUTH": "s3cret-pass-2026", "ROTOR_COOKIE_SECRET": SECRET}, script=True)
    try:
        with urllib.request.urlopen(srv["url"], timeout=10) as r:  # follows the redirect
            body = r.read().decode(errors="replace")
            assert "/login" in r.url and "orbit_source" not in body and "Combination-resonance" not in body
        page = new_page(browser)
        page.goto(srv["url"])
        page.locator("input[type=password]").wait_for(timeout=20000)
        assert page.get_by_role("button", name="Run", exact=True).count() == 0
        page.locator("input[type=password]").fill("wrong")
        page.locator("input[name=username]").fill("engineer")
        page.locator("input[type=password]").press("Enter")
        page.wait_for_timeout(1500)
        assert page.get_by_role("button", name="Run", exact=True).count() == 0
        page.goto(srv["url"])
        page.locator("input[name=username]").fill("engineer")
        page.locator("input[type=password]").fill("s3cret-pass-2026")
        page.locator("input[type=password]").press("Enter")
        page.get_by_role("button", name="Run", exact=True).wait_for(timeout=60000)  # the right password gets in
        page.close()
        assert urllib.request.urlopen(srv["base"] + "/liveness", timeout=5).status == 200  # health check open
    finally:
        stop_server(srv)


def test_health_check_answers_fast_while_runs_go(server, browser):
    page = open_dashboard(browser, server["url"])
    run_s = page.locator(".w-run-seconds input").first
    run_s.fill("10")
    run_s.press("Enter")
    page.get_by_role("button", name="Run", exact=True).click()
    wait_points(page)
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        assert urllib.request.urlopen(server["base"] + "/liveness", timeout=5).status == 200
        times.append(time.perf_counter() - t0)
        time.sleep(0.05)
    page.get_by_role("button", name="Stop", exact=True).click()
    page.close()
    median = sorted(times)[len(times) // 2]
    print(f"/liveness during a run: median {median * 1e3:.0f} ms, max {max(times) * 1e3:.0f} ms")
    # The health check builds no document: a call that did (`?endpoint=`) took ~1.1 s each, every call. One
    # call can still wait for a full garbage collection of a closed session's objects (0.15-0.46 s measured
    # here, 0.96 s once in CI on shared cores; app/heap.py), so the typical call is held tight, the worst loosely.
    assert median < 0.1
    assert max(times) < 2.0
