"""Load on loopback: 8 concurrent sessions, each running simulations; slider-to-first-points latency per
session, a server that answers throughout, and workers that end with their sessions. Bounded: 8 sessions x
2 runs, every wait has a timeout. The sessions' sliders are moved one after another and every moved session is
looked at after each move, so a latency is an upper bound by at most one other session's slider move (before,
the sessions were looked at only after all eight moves: the first one's latency held all of them, 30-37 s on
this machine with 0.5's code as with today's)."""

import statistics
import time
import urllib.request

import psutil
import pytest  # noqa: E402
from browser_helpers import ORBIT_POINTS_JS, move_slider, open_dashboard

# bounds on times and load: scripts/test.sh runs these alone, not beside the parallel browser tests
pytestmark = [pytest.mark.browser, pytest.mark.alone]

SESSIONS = 8
ROUNDS = 2


def liveness_ms(base) -> float:
    t0 = time.perf_counter()
    assert urllib.request.urlopen(base + "/liveness", timeout=5).status == 200
    return (time.perf_counter() - t0) * 1e3


def workers(proc) -> int:
    """The server's worker processes (spawned children; not multiprocessing's resource tracker)."""
    n = 0
    for c in proc.children(recursive=True):
        try:
            n += "spawn_main" in " ".join(c.cmdline())
        except psutil.Error:
            pass
    return n


@pytest.fixture(scope="module")
def wide_server():
    """The cap raised to 8 workers: this test measures 8 sessions running at once, not the queue."""
    from browser_helpers import start_server, stop_server

    srv = start_server(env={"ROTOR_MAX_WORKERS": str(SESSIONS)})
    yield srv
    stop_server(srv)


def test_eight_concurrent_sessions(wide_server, browser):
    server = wide_server
    proc = psutil.Process(server["proc"].pid)
    pages = [open_dashboard(browser, server["url"]) for _ in range(SESSIONS)]
    try:
        # one worker each (an earlier test's closed tab may still be winding down its own)
        assert workers(proc) >= SESSIONS
        latencies, live = [], []
        for rnd in range(ROUNDS):
            moved, first = {}, {}

            def look(moved=moved, first=first) -> None:  # every moved session's first points, as soon as seen
                for j in moved:
                    if j not in first and pages[j].evaluate(ORBIT_POINTS_JS) > 0:
                        first[j] = time.perf_counter() - moved[j]

            for i, page in enumerate(pages):
                # away from the handle (at 0.21 first, then where round 0 put it)
                moved[i] = time.perf_counter()
                # a click's run shows within 15 s on a quiet machine; beside a CPU hog, eight pages took longer
                move_slider(page, 0, (0.4 if rnd == 0 else 0.1) + 0.06 * i, timeout_s=45.0)
                look()  # between moves too: an early session's latency is not the time to move all the others
            # /liveness while the runs go on: at least once a round (on a fast machine every session's first points
            # were already seen during the moves, the loop below never ran, and there was no figure: CI, stop 31)
            live.append(liveness_ms(server["base"]))
            deadline = time.perf_counter() + 120
            while len(first) < SESSIONS and time.perf_counter() < deadline:
                look()
                live.append(liveness_ms(server["base"]))
            assert len(first) == SESSIONS, f"round {rnd}: only {len(first)} sessions got points"
            latencies += list(first.values())
            # let this round's runs finish before the next (each session's status says done)
            deadline = time.perf_counter() + 120
            for page in pages:
                while "done" not in page.locator("pre").first.inner_text() and time.perf_counter() < deadline:
                    page.wait_for_timeout(100)
        print(
            f"\n{SESSIONS} sessions x {ROUNDS} runs: slider-to-first-points median "
            f"{statistics.median(latencies):.2f} s, max {max(latencies):.2f} s; /liveness median "
            f"{statistics.median(live):.0f} ms, max {max(live):.0f} ms"
        )
        # 2 cores shared by 8 workers, the server and 8 pages: a bound that catches a session left behind (its run
        # queued after the others', a loop frozen), not a speed figure (those are printed): CI's shared machine gave
        # a 42 s maximum (median about 20 s) at stop 27, where the bound was 30 s
        assert max(latencies) < 60.0
        assert max(live) < 2000
    finally:  # a failed round must not leave eight pages running into the next test (seen at stop 28)
        for page in pages:
            if not page.is_closed():
                page.close()
    t0 = time.time()  # closed tabs end their workers, even right after a busy test: none left within 5 s
    while workers(proc) > 0 and time.time() - t0 < 5:
        time.sleep(0.1)
    print(f"all workers gone {time.time() - t0:.1f} s after the last tab closed")
    assert workers(proc) == 0
    assert liveness_ms(server["base"]) < 2000
