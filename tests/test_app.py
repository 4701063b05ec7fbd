"""The dashboard's session state without a browser: params in, runs started and cancelled, data streamed."""

import json
import os
import time

import numpy as np
import pytest

pytest.importorskip("panel")

from rotor_dashboard.session import DashboardSession  # noqa: E402
from rotor_dashboard.views import parameter_widgets  # noqa: E402
from session_helpers import wait_for  # noqa: E402

from rotor_core import SimulationResult  # noqa: E402


@pytest.fixture(scope="module")
def session():
    s = DashboardSession()
    wait_for(s, lambda: s.worker.ready)
    yield s
    s.close()


def test_widgets_carry_the_solver_bounds(session):
    w = parameter_widgets(session)
    sp = w["speed_rpm"]
    assert (sp.start, sp.end) == session.rotor.param["speed_rpm"].softbounds
    assert set(w["ring_model"].options) == {"skew", "viscous", "hysteretic", "none"}


def test_param_change_starts_a_run_that_streams(session):
    job0 = session.job
    session.rotor.speed_rpm = 3000.0  # what a slider release does
    assert session.job == job0 + 1 and session.running
    wait_for(session, lambda: len(session.orbit.data["x"]) > 0)
    wait_for(session, lambda: not session.running)
    # it streamed: the run came in several chunks (how soon the first one lands is measured by the browser
    # suite and the README's latencies, not asserted here: CI shares two cores)
    assert session.chunks_received > 1
    assert session.progress == 100 and "done" in session.status
    assert len(session.spectrum.data["f"]) > 10 and len(session.table_rows) > 0
    assert any(r["relation"] == "f_vc" for r in session.table_rows)
    assert session.last_done.steady.pp_x_m > 0  # the finished run's SteadyState, as the CLI would report it
    assert "Hz" in session.modes_text
    assert session.last_result is not None and session.last_result.params["speed_rpm"] == 3000.0


def test_second_change_cancels_the_first(session):
    session.run_seconds = 5.0  # long enough to still be running when the second move lands
    session.rotor.base_amplitude_m = 1e-4
    first = session.job
    wait_for(session, lambda: session.chunks_received > 0)
    session.rotor.ring_model = "viscous"
    second = session.job
    assert second == first + 1 and session.runs_cancelled >= 1
    wait_for(session, lambda: first in session.worker_cancelled_jobs, timeout=10)
    session.run_seconds = 1.0
    session.start_run()
    wait_for(session, lambda: not session.running)
    assert session.last_result.params["ring_model"] == "viscous"


def test_divergence_is_explained(session):
    session.auto_run = False
    session.rotor.param.update(ring_model="skew", base_amplitude_m=2e-4, base_frequency_hz=80.0)
    session.auto_run = True
    session.run_seconds = 1.0
    session.start_run()
    wait_for(session, lambda: not session.running)
    assert "DIVERGED" in session.status
    assert "backward" in session.alert_text and "viscous" in session.alert_text


def test_exports_and_comparison_set(session, tmp_path):
    session.auto_run = False
    session.rotor.param.update(ring_model="viscous", base_amplitude_m=2e-4, base_frequency_hz=100.0)
    session.run_seconds = 0.6
    session.start_run()
    wait_for(session, lambda: not session.running)
    for kind in ("csv", "npz", "report"):  # written by the worker, which holds the same run
        session.export(kind, str(tmp_path / f"run.{kind}"))
    csv = (tmp_path / "run.csv").read_text()
    assert csv.startswith("# rotor_core run") and csv.count("\n") > 100
    loaded = SimulationResult.load(tmp_path / "run.npz")
    assert loaded.t[0] == session.last_result.t[0] and loaded.values.shape == session.last_result.values.shape
    assert csv.count("\n") == len(loaded.t) + 2  # the parameters line, the header, one row a sample
    html = (tmp_path / "run.report").read_text()
    assert "<script" in html and "cdn.bokeh.org" not in html
    # a worker started since the run (the old one released) does not hold it: it is sent the run, writes the same
    session.give_up_worker("test")
    assert session.start_worker()
    wait_for(session, lambda: session.worker.ready)
    session.export("csv", str(tmp_path / "again.csv"))
    assert (tmp_path / "again.csv").read_text() == csv
    session.keep_orbit()
    assert len(session.overlays.data["xs"]) == 1
    session.run_comparison_set()  # added to the kept orbit, not replacing it
    wait_for(session, lambda: len(session.overlays.data["xs"]) == 5 and not session.running, timeout=120)
    assert all(len(x) > 10 for x in session.overlays.data["xs"])


def _gone(proc, timeout_s: float) -> bool:
    """Whether the process has ended within the timeout, looked at by polling: the pool's close thread joins it
    too, and a join here racing that one's reap can see it alive once (Python 3.12, CI)."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout_s:
        if not proc.is_alive():
            return True
        time.sleep(0.02)
    return not proc.is_alive()


def test_closing_ends_the_worker():
    """A ready worker reads Stop and exits by itself (exit code 0, not a signal), within the first 0.5 s wait."""
    s = DashboardSession()
    wait_for(s, lambda: s.worker.ready)
    proc = s.worker.process
    s.close()
    assert _gone(proc, 5.0) and proc.exitcode == 0


def test_a_worker_handle_pushes_each_arrival_and_waits_until_it_is_read():
    """The watcher (issue 17: results pushed, not polled) calls its owner when a message waits, and not again
    until the owner has read it: the first push comes with the worker's Ready, a read ends it, and a request's
    answer brings the next push."""
    import threading

    from rotor_dashboard import protocol as msg
    from rotor_dashboard.worker import WorkerHandle

    w = WorkerHandle()
    pushed = threading.Semaphore(0)
    calls = []
    w.watch(lambda: (calls.append(time.perf_counter()), pushed.release()))
    try:
        assert pushed.acquire(timeout=60)  # Ready arrived
        time.sleep(0.3)
        assert len(calls) == 1  # unread: pushed once, not once per watcher turn
        assert any(isinstance(m, msg.Ready) for m in w.messages())
        assert not pushed.acquire(timeout=0.5)  # read, and nothing new: no push
        w.send(msg.Cancel(1))
        w.send(msg.Stop())
        assert pushed.acquire(timeout=10)  # its end (the pipe closing) is pushed too
    finally:
        w.close()


def test_app_never_imports_the_command_line():
    import ast
    from pathlib import Path

    for path in Path(__file__).resolve().parents[1].joinpath("app").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else ([node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            )
            assert not any(n.startswith("rotor_core.cli") for n in names), path.name


class FakeWorker:
    """Stands in for a worker process in the pool's bookkeeping tests."""

    def __init__(self):
        self.sent, self.closed, self.alive, self.ready, self.exitcode = [], False, True, True, None

    def send(self, m):
        self.sent.append(m)
        return True

    def messages(self):
        return []

    def rss_mb(self):
        return 100.0

    def close(self):
        self.closed, self.alive = True, False

    end = close  # the real one's close in a thread; here at once, so the bookkeeping is seen in order


def test_the_pool_hands_out_its_warm_worker_and_starts_the_next():
    """A pool that keeps one warm worker: it is started ahead, the first session gets it (no new process at
    that moment), the next spare is started then; a spare that died is not handed out; a second session still
    waits behind the cap (the spare does not count as a slot)."""
    from rotor_dashboard.worker import WorkerPool

    made = []

    def factory():
        made.append(FakeWorker())
        return made[-1]

    pool = WorkerPool(cap=1, factory=factory, warm=1)
    pool.prepare()
    assert len(made) == 1 and pool.spare is made[0]
    a, b = DashboardSession(pool=pool, start_worker=False), DashboardSession(pool=pool, start_worker=False)
    assert a.start_worker() and a.worker is made[0] and pool.spare is made[1] and len(made) == 2
    assert not b.start_worker() and len(made) == 2  # the cap: b waits; the spare is not a slot
    made[1].alive = False  # the spare died
    pool.release(a)
    assert b.start_worker() and b.worker is made[2] and made[1].closed and pool.spare is made[3]


def test_the_pool_caps_workers_queues_sessions_and_says_so():
    """Cap 2: a third session's run waits (the status says so, nothing is lost), starts when a slot frees up;
    an idle session gives its worker up to a waiting one."""
    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=2, factory=FakeWorker)
    pool.idle_reclaim_s = 3600.0
    a, b, c = (DashboardSession(pool=pool, start_worker=False) for _ in range(3))
    for s in (a, b, c):
        s.rotor.speed_rpm = 3000.0  # a run request each
    assert len(pool) == 2 and a.worker and b.worker and c.worker is None
    assert "waiting for a simulation worker: all 2 are busy" in c.status and c.running
    a.close()
    c.poll()
    assert c.worker is not None and c.worker.sent and c.worker.sent[-1].job == c.job
    pool.idle_reclaim_s = 0.0  # b is idle (its run 'finished'): it yields to a newcomer
    b.running = False
    b._idle_since = 0.0
    b.status = f"run {b.job}: done, settled"
    d = DashboardSession(pool=pool, start_worker=False)
    assert d.start_worker() and b.worker is None
    # the page still says how its run ended, and that its worker went (once, however often it goes)
    assert b.status == f"run {b.job}: done, settled; worker released (another session was waiting for a worker); " + (
        "the next run starts a new one"
    )
    b.start_worker()
    b.give_up_worker("test")
    assert b.status == f"run {b.job}: done, settled; worker released (test); the next run starts a new one"
    for s in (b, c, d):
        s.close()
    assert len(pool) == 0 and not pool.queue


def test_a_closed_page_gives_its_worker_back_at_the_second_poll_that_sees_it():
    from rotor_dashboard.supervision import GONE_S
    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=1, factory=FakeWorker)
    attached = [True]
    from rotor_dashboard.uploads import store

    s = DashboardSession(pool=pool, connected=lambda: attached[0])
    w = s.worker
    uploaded = store().put(s.session_key, "m/fan.toml", b"name = 'fan'")  # as an upload leaves it
    s.poll()
    assert s.worker is w and not w.closed  # attached: kept
    attached[0] = False  # the tab closed: no websocket
    s.poll()
    assert s.worker is w and uploaded.exists()  # one look: kept
    time.sleep(GONE_S)
    s.poll()
    assert s.worker is None and w.closed and len(pool) == 0 and GONE_S <= 0.5  # the next 500 ms poll
    assert not uploaded.exists()  # and its uploads gone with it, not when the server discards the session


def test_a_worker_closed_before_it_is_ready_is_terminated_without_waiting_for_stop():
    """A worker still importing reads no Stop: close() terminates it at once instead of waiting its timeout
    first (the tab closed during start-up, the browser suite's two-second case)."""
    import signal

    from rotor_dashboard.worker import WorkerHandle

    w = WorkerHandle()
    assert not w.ready
    t0 = time.perf_counter()
    w.close(timeout=3.0)
    took = time.perf_counter() - t0
    assert not w.process.is_alive() and w.process.exitcode == -signal.SIGTERM and took < 2.0, (took, w.process)


def test_releasing_a_worker_that_does_not_answer_never_holds_the_caller():
    """A worker that cannot read Stop (stopped here by SIGSTOP, as one busy importing or compiling does not
    answer either): the pool's release returns at once and the process is still gone within seconds (Stop, then
    terminate, then kill, in a thread). A release that closed it in the caller's thread held the server's loop
    for the two 0.5 s waits before the kill."""
    import signal

    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=1)
    s = DashboardSession(pool=pool, start_worker=False)
    assert s.start_worker()
    w = s.worker
    wait_for(s, lambda: w.ready)
    os.kill(w.process.pid, signal.SIGSTOP)
    t0 = time.perf_counter()
    s.close()
    held = time.perf_counter() - t0
    assert held < 0.5 and _gone(w.process, 10.0) and w.process.exitcode == -signal.SIGKILL, (held, w.process)
    assert len(pool) == 0


def test_a_worker_over_its_memory_limit_is_stopped_and_reported():
    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=1, factory=FakeWorker, max_mb=50.0)  # the fake reports 100 MB
    s = DashboardSession(pool=pool)
    s.poll()
    assert s.worker is None and "above this server's limit of 50 MB" in s.alert_text


def test_a_dead_worker_is_reported_and_the_next_run_restarts_one():
    s = DashboardSession()
    wait_for(s, lambda: s.worker.ready)
    s.worker.process.kill()  # as the OOM killer would
    s.worker.process.join(5)
    s.poll()
    assert "stopped unexpectedly (exit code -9)" in s.alert_text and s.worker is None
    s.run_seconds = 0.3
    s.start_run()
    wait_for(s, lambda: not s.running)
    assert "done" in s.status and s.last_result is not None
    s.close()


def test_a_run_whose_request_never_reached_the_worker_is_said_to_be_that():
    """The session counts a run as going but its request was never sent (how the Run button's request was lost
    half made, stop 29): the idle worker is replaced after the stall limit and the message says it was waiting
    for a request (its kernel wait channel), not computing."""
    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=1)
    pool.stall_s = 2.0
    s = DashboardSession(pool=pool)
    s.auto_run = False
    wait_for(s, lambda: s.worker.ready)
    s.job += 1
    s.running = True  # as start_run leaves it just before it sends
    wait_for(s, lambda: s.worker is None, 30)
    assert "no message and no CPU time" in s.alert_text
    assert "process state S" in s.alert_text and "it was waiting for a request" in s.alert_text, s.alert_text


def test_a_worker_that_stops_answering_is_replaced_and_the_open_study_says_why():
    """SIGSTOP the worker during a study: no message and no CPU time for the pool's stall limit, so it is ended;
    the study's own status says why, and the next run works."""
    import os
    import signal

    from rotor_dashboard.worker import WorkerPool

    pool = WorkerPool(cap=1)
    pool.stall_s = 2.0
    s = DashboardSession(pool=pool)
    s.auto_run = False
    wait_for(s, lambda: s.worker.ready)
    store = s.studies["bifurcation"]
    store.param.update(start=60.0, stop=140.0, n=17)
    assert s.start_study("bifurcation") is None
    wait_for(s, lambda: store.points >= 1 or "study" in store.status and store.running, 60)
    pid = s.worker.process.pid
    os.kill(pid, signal.SIGSTOP)
    took = wait_for(s, lambda: s.worker is None, 30)
    assert 2.0 <= took < 10.0, took
    assert "stopped answering" in s.alert_text and "process state T" in s.alert_text
    assert not store.running and "stopped answering" in store.status
    s.run_seconds = 0.3
    s.start_run()
    wait_for(s, lambda: not s.running)
    assert "done" in s.status
    s.close()


def test_the_first_view_is_the_paper_machine_shaken_with_the_recommended_ring():
    s = DashboardSession(start_worker=False)
    p = s.rotor
    assert (p.speed_rpm, p.base_frequency_hz, p.base_amplitude_m) == (4200.0, 100.0, 2e-4)
    assert s.preset == "passive" and p.ring_model == "hysteretic"
    s.auto_run = False
    s.preset = "paper"  # the paper's ring, one click away: the operating point stays
    assert p.ring_model == "skew" and (p.speed_rpm, p.base_frequency_hz, p.base_amplitude_m) == (4200.0, 100.0, 2e-4)
    assert "operating point kept" in s.status
    s.close()


def test_a_shared_link_opens_the_same_view():
    a = DashboardSession(start_worker=False)
    a.auto_run = False
    a.rotor.param.update(speed_rpm=3600.0, base_frequency_hz=75.0, ring_model="viscous")
    a.param.update(run_seconds=2.5, orbit_node="left bearing")
    from urllib.parse import parse_qs

    b = DashboardSession(start_worker=False)
    b.auto_run = False
    assert b.apply_query({k: [v.encode() for v in vs] for k, vs in parse_qs(a.share_query[1:]).items()}) == []
    for name in ("speed_rpm", "base_frequency_hz", "base_amplitude_m", "ring_model", "loss_factor"):
        assert getattr(b.rotor, name) == getattr(a.rotor, name), name
    assert (b.run_seconds, b.orbit_node) == (2.5, "left bearing")
    refused = b.apply_query({"speed_rpm": [b"1e9"], "base_frequency_hz": [b"abc"]})  # a tampered link
    assert len(refused) == 2 and b.rotor.speed_rpm == 3600.0
    a.close()
    b.close()


def test_a_run_streams_a_fine_spectrum_the_bearing_orbit_and_a_stop_keeps_its_data(session, tmp_path):
    """1.6 s at f_base = 100 Hz (viscous ring, Rayleigh 1 %; the ring set here: this test took it from the tests
    before it, and run alone, on the passive preset's hysteretic ring, the 24 Hz line is not among the labelled
    tones): after the 0.5 s start-up the spectrum is over
    the whole steady record (resolution under 1 Hz), which tells 24, 76 and 124 Hz apart and labels them; the
    Poincare section has one point per base period; the orbit is the left bearing node's, relative to its
    housing. Then a long run stopped midway keeps what it computed, and it can be exported."""
    session.auto_run = False
    session.preset = "passive"
    session.rotor.param.update(
        speed_rpm=4200.0,
        base_frequency_hz=100.0,
        base_amplitude_m=2e-4,
        rayleigh_xi1=0.01,
        rayleigh_xi2=0.01,
        ring_model="viscous",
    )
    session.param.update(run_seconds=1.6, orbit_node="left bearing")
    session.start_run()
    wait_for(session, lambda: not session.running)
    assert session.spectrum_resolution_hz < 1.0
    relations = {r["relation"] for r in session.table_rows}
    assert {"f_vc - 2 f_base", "3 f_base - f_vc", "f_vc - f_base"} <= relations
    assert set(session.peak_labels.data["text"]) <= relations and session.peak_labels.data["text"]
    assert abs(len(session.poincare.data["x"]) - 1.1 * 100) <= 2
    r = session.last_result
    # bearing node, relative to its outer ring (the clearance is between them), no start-up
    assert r.node == 0 and "outer_ring_left.x" in r.dof_names and r.t[0] >= 0.5
    session.run_seconds = 20.0
    session.start_run()
    wait_for(session, lambda: session.progress >= 5)
    session.stop()
    wait_for(session, lambda: not session.running, timeout=20)
    assert "stopped at" in session.status and "exported" in session.status
    assert session.last_done.stopped and 0.04 <= session.last_done.progress < 1.0
    session.export("csv", str(tmp_path / "stopped.csv"))
    assert (tmp_path / "stopped.csv").read_text().count("\n") > 100
    session.param.update(run_seconds=1.0, orbit_node="midspan")


def test_parameters_save_and_load_as_json(tmp_path):
    a = DashboardSession(start_worker=False)
    a.auto_run = False
    a.rotor.param.update(speed_rpm=3100.0, clearance_m=25e-6, ring_model="viscous")
    a.export_params(str(tmp_path / "p.json"))
    data = (tmp_path / "p.json").read_bytes()
    b = DashboardSession(start_worker=False)
    b.auto_run = False
    assert b.load_params(data) is None and b.rotor.values() == a.rotor.values()
    assert b.load_params(b'{"speed_rpm": -1}') and b.rotor.speed_rpm == 3100.0 and "speed_rpm" in b.input_error
    assert b.load_params(b"not json") and "not JSON" in b.input_error
    # a model path in an upload is refused before the server looks at the path (the page runs the paper's machine)
    assert b.load_params(b'{"model": "/etc/passwd"}') and "only the paper's machine" in b.input_error
    assert b.rotor.model == "paper"
    a.close()
    b.close()


def test_the_startup_heap_is_frozen_once_so_no_session_objects_are():
    """Full collections skip what the imports made (app/heap.py); a second call (a later session) must not
    freeze that session's objects, which would then never be collected."""
    import gc

    from rotor_dashboard import heap

    heap._frozen = False
    try:
        first = heap.freeze_startup_heap()
        assert first > 1000  # the imported modules' objects
        session_objects = [{"i": i} for i in range(5000)]  # noqa: F841 - alive during the second call
        assert heap.freeze_startup_heap() == first
    finally:
        gc.unfreeze()
        heap._frozen = False


def test_text_from_outside_is_shown_as_the_characters_it_is():
    """What the panes get: Markdown (markdown-it, Panel's renderer) of plain_markdown(s) shows s itself, no tag,
    no link, no emphasis; plain(s) in a <pre> is s once the browser decodes the entities."""
    import html
    import re

    from markdown_it import MarkdownIt
    from rotor_dashboard.text import plain, plain_markdown

    for s in [
        '<img src=x onerror="alert(1)">',
        "<script>alert(1)</script> & &amp; &lt;",
        "[a link](javascript:alert(1)) **bold** _em_ `code` # heading",
        "1. list\n- item\n> quote | a | b |",
        "speed_rpm: cannot read 'x\"><svg onload=alert(1)>'",
    ]:
        rendered = MarkdownIt("gfm-like").render(plain_markdown(s))
        assert (
            "<img" not in rendered and "<script" not in rendered and "<a " not in rendered and "<strong" not in rendered
        )
        shown = html.unescape(re.sub(r"<[^>]+>", "", rendered)).strip()
        assert shown.split() == s.split(), (s, shown)
        assert html.unescape(plain(s)) == s and "<" not in plain(s)


def test_a_box_never_shows_a_value_not_in_force():
    """Run seconds and a study's inputs: a refused value (outside the bounds, none at all) puts the box back to the
    value in force and says why where the box is; a value set elsewhere (a link, a file) shows in the box."""
    import panel as pn
    from rotor_dashboard.study_views import StudyView
    from rotor_dashboard.views import ParamBox

    s = DashboardSession(start_worker=False)
    s.auto_run = False
    box = ParamBox(
        s, "run_seconds", pn.widgets.FloatInput(label="Run seconds"), refused=lambda r: setattr(s, "status", r)
    )
    for typed in (-1.0, 1e9, None):
        box.widget.value = typed
        assert s.run_seconds == 1.5 and box.widget.value == 1.5, typed
        assert "run_seconds" in s.status if typed is None else f"{typed:g} refused" in s.status
    box.widget.value = 4.0
    assert s.run_seconds == 4.0
    s.run_seconds = 2.0  # from a link
    assert box.widget.value == 2.0
    view = StudyView(s, "campbell")
    store = s.studies["campbell"]
    n = store.n
    view.boxes["n"].widget.value = 0
    assert store.n == n and view.boxes["n"].widget.value == n and "0 refused" in store.status
    view.boxes["stop"].widget.value = 5000.0
    assert store.stop == 5000.0


def test_the_tail_rotor_drive_line_runs_in_the_page_and_its_paper_knobs_are_off():
    """The machine selector: the built-in drive line runs at the page's operating point (its own five hangers,
    their rings, its unbalance), the orbit can be drawn at a hanger relative to its outer ring, the modes line
    names the model, the paper's knobs are disabled, and the link carries the machine; back to the paper's
    machine, its knobs and bearings return."""
    from rotor_dashboard.views import ParameterPanel

    s = DashboardSession()
    panel = ParameterPanel(s)
    try:
        wait_for(s, lambda: s.worker.ready)
        s.machine = "tail-rotor-driveline"
        assert "machine=tail-rotor-driveline" in s.share_query
        assert panel.widgets["loss_factor"].disabled and panel.inputs["clearance_m"].widget.disabled
        assert not panel.widgets["speed_rpm"].disabled
        s.param.update(run_seconds=0.6)
        s.orbit_node = "hanger 3"
        wait_for(s, lambda: not s.running and s.last_done is not None and "done" in s.status, timeout=120)
        done = s.last_done
        assert s.last_result.params["model"] == "tail-rotor-driveline"
        assert s.last_result.node == 10 and "outer_ring_hanger_3.x" in s.last_result.dof_names
        assert done.steady.pp_x_m > 0 and "model 'tail-rotor drive line'" in s.modes_text
        s.machine = "paper"
        assert s.rotor.model == "paper" and s.rotor.clearance_m == 2e-5 and s.orbit_node == "midspan"
        assert not panel.widgets["loss_factor"].disabled
    finally:
        s.close()


def test_an_uploaded_model_and_its_bearing_edits_run_as_files_and_no_link_carries_them(tmp_path):
    """A model file uploaded to the page becomes the machine (kept as a file on the server, so the worker reads
    it), its bearing panel edits a station (the machine becomes a file extending the upload: its own name, digest
    and notes; earlier edits kept), a bad edit or a bad upload is refused with the reason and changes nothing, the
    link leaves the machine out and says why, and the downloaded edit runs beside the uploaded file."""
    import shutil

    from rotor_dashboard.bearing_panel import BearingPanel
    from rotor_dashboard.dashboard import _copy_model_file, _share_text

    from rotor_core.model.files import load_model
    from rotor_core.model.resolve import model_path, resolve_model

    s = DashboardSession()
    try:
        wait_for(s, lambda: s.worker.ready)
        s.auto_run = False
        text = model_path("tail-rotor-driveline").read_bytes()
        assert s.load_model_file(text, "my line.toml") is None
        upload = s.machine
        assert upload.endswith("my_line.toml") and s.param.machine.names["upload: tail-rotor drive line"] == upload
        assert "machine=" not in s.share_query and "cannot carry" in _share_text(s)
        panel = BearingPanel(s)
        assert len(panel._layout.objects) == 1 + 5  # a heading and a card per hanger

        assert s.edit_bearing("hanger 1", "ball", "clearance_m", 5e-6) is None
        assert s.edit_bearing("hanger 5", "ring", "loss_factor", 0.4) is None
        edited = resolve_model(s.machine)
        base = resolve_model(upload)
        assert edited.bearings[0].law.clearance_m == 5e-6 and edited.bearings[4].ring.loss_factor == 0.4
        assert edited.bearings[1:4] == base.bearings[1:4] and edited.shafts == base.shafts
        assert edited.name == "tail-rotor drive line, edited" and edited.digest() != base.digest()
        assert "hanger 1 ball.clearance_m = 5e-06" in edited.notes and "hanger 5 ring.loss_factor = 0.4" in edited.notes

        refusals = s.edit_refusals
        assert "clearance_m" in s.edit_bearing("hanger 2", "ball", "clearance_m", -1e-6)
        assert s.edit_refusals == refusals + 1 and resolve_model(s.machine) == edited
        assert "names a file on this server" in s.load_model_file(b'extends = "/etc/x.toml"\n', "x.toml")
        assert "not valid TOML" in s.load_model_file(b"name = \n", "x.toml")
        assert resolve_model(s.machine) == edited

        # the download: the edit's file, which runs beside the uploaded file it extends by name
        shutil.copyfile(upload, tmp_path / "my_line.toml")
        _copy_model_file(s, str(tmp_path / "edited.toml"))
        assert load_model(tmp_path / "edited.toml").bearings == edited.bearings

        s.run_seconds = 0.3
        s.start_run()
        wait_for(s, lambda: not s.running and s.last_done is not None and "done" in s.status, timeout=120)
        assert s.last_result.params["model"] == s.machine
        # another session's link cannot name this server's files
        other = DashboardSession(start_worker=False)
        assert any(r.startswith("machine") for r in other.apply_query({"machine": [s.machine.encode()]}))
        assert other.machine == "paper"
        other.close()
    finally:
        s.close()


def test_an_uploaded_models_page_shows_its_own_knobs_and_draws_its_disk(tmp_path):
    """An engineer's overhung fan uploaded: the paper's knobs (loss factor, clearance box) are hidden, not only
    disabled, and left out of the parameters download; the orbit can be drawn at the overhung impeller (before:
    midspan and the bearings only), and the run is made there; the title names what the orbit is relative to
    (no outer ring at the disk: the fan's two supports' mean), and the run's line under the status gives the p-p
    three ways, each named for its reference."""
    from pathlib import Path

    from rotor_dashboard.views import OrbitView, ParameterPanel

    from rotor_core.model.resolve import resolve_model

    s = DashboardSession()
    panel = ParameterPanel(s)
    try:
        wait_for(s, lambda: s.worker.ready)
        s.auto_run = False
        fan = Path(__file__).parent / "data" / "models" / "overhung_fan.toml"
        assert s.load_model_file(fan.read_bytes(), "fan.toml") is None
        assert not panel.widgets["loss_factor"].visible and not panel.inputs["clearance_m"].widget.visible
        assert panel.widgets["speed_rpm"].visible
        model = resolve_model(s.machine)
        disk = model.disks[0].node
        assert (
            "disk impeller" in s.param.orbit_node.objects and f"node {model.n_nodes - 1}" in s.param.orbit_node.objects
        )
        view = OrbitView(s)
        s.param.update(orbit_node="disk impeller", run_seconds=0.6)
        assert "impeller" in view.figure.title.text and "the 2 supports' mean" in view.figure.title.text
        s.run_now()
        wait_for(s, lambda: not s.running and s.last_done is not None and "done" in s.status, timeout=120)
        assert s.last_result.node == disk, s.status
        st = s.last_done.steady
        assert f"Node {disk} p-p [um]" in s.measures_text and "relative to the 2 supports' mean" in s.measures_text
        assert f"absolute: x {st.pp_x_m * 1e6:.4g}, y {st.pp_y_m * 1e6:.4g}" in s.measures_text
        s.export_params(str(tmp_path / "p.json"))  # the model in force: no paper's shaft or balls, no server path
        saved = json.loads((tmp_path / "p.json").read_text())["parameters"]
        assert "length_m" not in saved and "n_balls" not in saved and saved["model"] == "fan.toml"
        assert saved["speed_rpm"] == s.rotor.speed_rpm
        s.machine = "paper"
        assert panel.widgets["loss_factor"].visible and s.orbit_node == "midspan"
    finally:
        s.close()


def test_a_model_with_an_operating_table_opens_the_page_at_its_duty_point():
    """The fan's file with [operating] (2950 rpm, 60 Hz, 50 um) uploaded: the page's operating point is the
    file's and the status says where it came from; a bearing edit then keeps the page's speed (an edit is the
    same machine at the point the user is looking at)."""
    from pathlib import Path

    fan = Path(__file__).parent / "data" / "models" / "overhung_fan.toml"
    text = fan.read_text() + "\n[operating]\nspeed_rpm = 2950\nbase_frequency_hz = 60\nbase_amplitude_m = 5e-5\n"
    s = DashboardSession()
    try:
        wait_for(s, lambda: s.worker.ready)
        s.auto_run = False
        assert s.rotor.speed_rpm == 4200.0
        assert s.load_model_file(text.encode(), "fan.toml") is None
        assert (s.rotor.speed_rpm, s.rotor.base_frequency_hz, s.rotor.base_amplitude_m) == (2950.0, 60.0, 5e-5)
        assert "from its file's [operating] table (speed_rpm 2950" in s.status
        s.rotor.speed_rpm = 3100.0
        assert s.edit_bearing("fan drive end", "ring", "loss_factor", 0.3) is None
        assert s.rotor.speed_rpm == 3100.0
    finally:
        s.close()


def test_the_pages_command_line_reproduces_its_run(capsys):
    """The line the page shows for its single run, run from the command line, measures what the page's run
    measured: the same p-p at the node, absolute, to the last bit (measured: equal)."""
    import shlex

    from rotor_core.cli import main

    s = DashboardSession()
    try:
        wait_for(s, lambda: s.worker.ready)
        s.auto_run = False
        s.param.update(run_seconds=0.9, orbit_node="left bearing")
        s.rotor.param.update(speed_rpm=3900.0, base_frequency_hz=95.0)
        s.run_now()
        wait_for(s, lambda: not s.running and s.last_done is not None and "done" in s.status, timeout=120)
        line = s.command_line()
        assert "--node 0" in line and "--discard 0.3" in line and "--duration 0.6" in line
        assert main([*shlex.split(line)[1:], "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        page = s.last_done.steady
        assert out["node"] == page.node == 0
        assert out["pp_y_m"] == pytest.approx(page.pp_y_m, rel=1e-12)
        assert out["pp_x_m"] == pytest.approx(page.pp_x_m, rel=1e-12)
    finally:
        s.close()


def test_a_campbell_mode_tapped_draws_its_shape_along_the_shaft():
    """The Campbell view: a point tapped while the study streams draws that speed's mode (the row and mode
    behind the point, not another's), the same shape as the modes at that speed give directly; its title names
    it with its strain energy; a new study clears it. Catches a streamed point mapped to the wrong row (its index
    counted within the chunk instead of the study)."""
    from rotor_dashboard.study_views import StudyView

    from rotor_core.analysis.mode_shapes import mode_shape
    from rotor_core.assembly import build_system
    from rotor_core.modal import coupled_modes, linearise
    from rotor_core.studies import run_study, study_spec

    s = DashboardSession(start_worker=False)
    view = StudyView(s, "campbell")
    store = s.studies["campbell"]
    fig = view.figures[1]  # the shape, under the diagram
    spec = study_spec("campbell", start=0.0, stop=3000.0, n=4, n_modes=6)
    store.begin(1, spec, 0, "this process")
    events = run_study(s.rotor, spec)
    for e in events:
        store.on_event(e)
        if len(store.rows) == 3:  # tap while streaming: the third speed's fifth mode
            break
    data = store.src.data
    tap = next(i for i, (r, m) in enumerate(zip(data["row"], data["mode"])) if (r, m) == (2, 4))
    store.src.selected.indices = [tap]
    system = build_system(s.rotor)
    lin = linearise(system)
    speed = store.rows[2]["speed_rpm"]
    direct = mode_shape(system, lin, coupled_modes(s.rotor, speed, system, lin), 4)
    np.testing.assert_allclose(store.shape_src.data["envelope"], direct["semi_major"], rtol=1e-9)
    assert store.shape_src.data["z"] == pytest.approx(direct["node_z_m"])
    assert fig.title.text.startswith(f"mode 4: {direct['freq_hz']:.2f} Hz {direct['whirl']}")
    assert fig.above[0].text.startswith("strain energy: ")
    events.close()
    store.begin(2, spec, 0, "this process")
    assert store.shape_src.data["z"] == [] and fig.title.text.startswith("mode shape: tap a mode")


def test_motion_is_typed_in_um_and_unbalance_in_g_mm_while_the_solver_stays_si():
    """Issue 38 item 7: the amplitude slider reads um and the unbalance slider g mm; a release sets the SI
    parameter (350 um is 3.5e-4 m, 25 g mm is 2.5e-5 kg m, exactly as typed), and a value set elsewhere (a link,
    a file) moves the slider in its unit."""
    s = DashboardSession(start_worker=False)
    s.auto_run = False
    w = parameter_widgets(s)
    amp, unb = w["base_amplitude_m"], w["unbalance_kgm"]
    assert amp.name.endswith("[um]") and unb.name.endswith("[g mm]")
    assert amp.value == pytest.approx(s.rotor.base_amplitude_m * 1e6)
    lo, hi = s.rotor.param["base_amplitude_m"].softbounds
    assert (amp.start, amp.end) == (lo * 1e6, hi * 1e6)
    amp.value = 350.0
    unb.value = 25.0
    assert s.rotor.base_amplitude_m == 3.5e-4 and s.rotor.unbalance_kgm == 2.5e-5
    s.rotor.base_amplitude_m = 1.2e-4
    assert amp.value == 120.0


def test_spectrum_labels_keep_their_distance_strongest_first():
    """Issue 38 item 7: the peak labels round f_base drew over each other. Labels go to the strongest explained
    peaks, none nearer a stronger labelled one than 2.5 % of the plotted range (17.5 Hz of 700 Hz here); an
    unexplained peak gets none."""
    from rotor_dashboard.results import _spread_labels

    f = np.linspace(0.0, 700.0, 1401)
    table = [
        dict(freq_hz=100.0, amplitude_m=1e-4, relation="f_base"),
        dict(freq_hz=124.0, amplitude_m=5e-7, relation="f_vc - f_base"),
        dict(freq_hz=76.0, amplitude_m=2e-6, relation="3 f_base - f_vc"),
        dict(freq_hz=130.0, amplitude_m=9e-7, relation="2 f_vc - 3 f_base"),
        dict(freq_hz=500.0, amplitude_m=1e-6, relation="5 f_base"),
        dict(freq_hz=300.0, amplitude_m=1e-3, relation=""),
    ]
    labelled = [r["freq_hz"] for r in _spread_labels(table, f)]
    assert labelled == [100.0, 76.0, 500.0, 130.0]  # 124 Hz is 6 Hz from 130 Hz's stronger label
