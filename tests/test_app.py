"""The dashboard's session state without a browser: params in, runs started and cancelled, data streamed."""

import time

import pytest

pytest.importorskip("panel")

from app.session import DashboardSession  # noqa: E402
from app.views import parameter_widgets  # noqa: E402


def wait_for(session, cond, timeout=60.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        session.poll()
        if cond():
            return time.time() - t0
        time.sleep(0.02)
    raise AssertionError(f"timed out; status: {session.status!r}, alert: {session.alert_text!r}")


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
    latency = wait_for(session, lambda: len(session.orbit.data["x"]) > 0)
    assert latency < 1.0  # first points within a second of the request
    wait_for(session, lambda: not session.running)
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


def test_exports_and_comparison_set(session):
    session.auto_run = False
    session.rotor.param.update(ring_model="viscous", base_amplitude_m=2e-4, base_frequency_hz=100.0)
    session.run_seconds = 0.6
    session.start_run()
    wait_for(session, lambda: not session.running)
    csv = session.export_csv().getvalue().decode()
    assert csv.startswith("# rotor_core run") and csv.count("\n") > 100
    assert session.export_npz().getvalue()[:2] == b"PK"
    html = session.export_report().getvalue().decode()
    assert "<script" in html and "cdn.bokeh.org" not in html
    session.keep_orbit()
    assert len(session.overlays.data["xs"]) == 1
    session.run_comparison_set()  # added to the kept orbit, not replacing it
    wait_for(session, lambda: len(session.overlays.data["xs"]) == 5 and not session.running, timeout=120)
    assert all(len(x) > 10 for x in session.overlays.data["xs"])


def test_closing_ends_the_worker():
    s = DashboardSession()
    wait_for(s, lambda: s.worker.ready)
    proc = s.worker.process
    s.close()
    assert not proc.is_alive()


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
