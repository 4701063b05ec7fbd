"""The dashboard's study views' state without a browser: a study started from the session's parameters streams
into its store, can be stopped keeping its points, exported, shared by link, and a point opened as a run."""

from __future__ import annotations

import json
from urllib.parse import parse_qs

import numpy as np
import pytest

pytest.importorskip("panel")

from rotor_dashboard.session import DashboardSession  # noqa: E402

from tests.test_app import wait_for  # noqa: E402


@pytest.fixture(scope="module")
def session():
    s = DashboardSession()
    s.auto_run = False
    wait_for(s, lambda: s.worker.ready)
    yield s
    s.close()


def test_campbell_study_streams_and_finishes(session, tmp_path):
    store = session.studies["campbell"]
    store.param.update(start=0.0, stop=6000.0, n=7)
    assert session.start_study("campbell") is None
    assert store.running and session.busy()
    wait_for(session, lambda: not store.running)
    assert store.points == 7 and "done" in store.status
    assert len(store.src.data["speed"]) == 7 * 8  # 8 modes a speed
    assert store.result["assumptions"]["ring_model"] == session.rotor.ring_model
    assert "critical speeds" in store.summary
    for kind in ("csv", "npz", "report"):  # written by the worker, which holds the same study
        session.export(kind, str(tmp_path / f"campbell.{kind}"), study="campbell")
    text = (tmp_path / "campbell.csv").read_text()
    assert text.startswith("# rotor_core campbell study") and len(text.strip().splitlines()) == 9
    with np.load(tmp_path / "campbell.npz") as z:
        assert json.loads(str(z["study_json"]))["rows"][0]["speed_rpm"] == 0.0
    assert b"Campbell diagram and stability" in (tmp_path / "campbell.report").read_bytes()


def test_a_study_is_stopped_keeping_its_points(session):
    store = session.studies["bifurcation"]
    store.param.update(start=60.0, stop=140.0, n=40, duration_s=1.0)
    session.start_study("bifurcation")
    wait_for(session, lambda: store.points >= 1, timeout=120)
    session.stop()
    wait_for(session, lambda: not store.running, timeout=60)
    assert store.result is not None and store.result["stopped"]
    assert 1 <= len(store.result["rows"]) < 40
    assert "stopped" in store.status
    assert not session.busy()


def test_a_run_drops_a_running_study_and_says_so(session):
    store = session.studies["runup"]
    store.param.update(start=0.0, stop=20000.0, n=50, accel_rad_s2=100.0)
    session.start_study("runup")
    wait_for(session, lambda: store.points >= 1, timeout=60)
    session.run_now()
    assert not store.running and "cancelled (a run started)" in store.status
    assert session.view == "single run" and session.running
    wait_for(session, lambda: not session.running)


def test_bad_range_is_refused_in_the_view(session):
    store = session.studies["response"]
    store.param.update(start=300.0, stop=10.0)
    job = session.job
    reason = session.start_study("response")
    assert reason and "to: must not be below from" in reason and store.status.startswith("refused")
    assert session.job == job
    store.param.update(start=10.0, stop=300.0)


def test_response_point_opens_as_a_run_and_the_link_carries_the_view(session):
    store = session.studies["response"]
    store.param.update(start=90.0, stop=110.0, n=2, duration_s=0.2, max_discard_s=0.5)
    session.view = "frequency response"
    session.start_study("response")
    wait_for(session, lambda: not store.running, timeout=120)
    assert store.points == 2 and len(store.src.data["value"]) == 2
    q = parse_qs(session.share_query[1:])
    assert q["view"] == ["frequency response"] and q["response.n"] == ["2"]
    # a copied link opens the same view with the same range
    other = DashboardSession(start_worker=False)
    assert other.apply_query({k: [v[0].encode()] for k, v in q.items()}) == []
    assert other.view == "frequency response" and other.studies["response"].stop == 110.0
    other.close()
    session.auto_run = True
    try:
        session.open_point("response", 110.0)
        assert session.view == "single run" and session.rotor.base_frequency_hz == 110.0 and session.running
        wait_for(session, lambda: not session.running)
    finally:
        session.auto_run = False


def test_clearance_circle_only_at_bearing_nodes(session):
    session.param.update(orbit_node="right bearing", run_seconds=0.3)
    session.start_run()
    wait_for(session, lambda: not session.running)
    assert session.clearance.data["r"] == [pytest.approx(session.rotor.clearance_m * 1e6)]
    x0, y0 = session.clearance.data["x"][0], session.clearance.data["y"][0]
    # the circle is centred where the rings are concentric, and the orbit is drawn about static equilibrium
    # (0, 0): under gravity the shaft rests on the bottom balls, just beyond the clearance below the centre (by
    # the Hertz deflection), not beside it
    c = session.rotor.clearance_m * 1e6
    assert abs(x0) < 0.05 * c and c < y0 < 1.5 * c
    session.param.update(orbit_node="midspan")
    session.start_run()
    wait_for(session, lambda: not session.running)
    assert session.clearance.data["r"] == []


def test_the_studies_run_on_a_model_and_name_it(session):
    """The Campbell and run-up views on the built-in drive line: its criticals (1X forward 4124 and 4646 rpm,
    as `campbell --model tail-rotor-driveline` gives; the paper's machine has none below 6000 rpm) and a run-up
    peak between them; the results name the model. Catches a study that builds the paper's machine whatever
    the page's machine is."""
    session.machine = "tail-rotor-driveline"
    try:
        store = session.studies["campbell"]
        store.param.update(start=0.0, stop=6000.0, n=4)
        assert session.start_study("campbell") is None
        wait_for(session, lambda: not store.running, timeout=120)
        assert "done" in store.status
        assert "1X 4124 rpm (68.7 Hz, forward)" in store.summary and "1X 4646 rpm (77.4 Hz, forward)" in store.summary
        assert store.result["params"]["model"] == "tail-rotor-driveline"
        runup = session.studies["runup"]
        runup.param.update(start=0.0, stop=6000.0, n=20)
        assert session.start_study("runup") is None
        wait_for(session, lambda: not runup.running, timeout=180)
        assert "done" in runup.status
        peak_rpm = float(runup.summary.split(" at ")[1].split(" rpm")[0])
        assert 4100 < peak_rpm < 4700, runup.summary
    finally:
        session.machine = "paper"


def test_the_environment_view_runs_random_motion_and_a_record(session, tmp_path):
    """The environment view's random motion (its default table and tones) runs with the base sine off, fills the
    input and response PSDs and the bearings' table, exports, and a link carries its motion; an uploaded record
    runs too, and a record the reader refuses is refused before any work, naming the line."""
    store = session.studies["environment"]
    store.param.update(motion_kind="random", seed=5, duration_s=0.5, max_discard_s=0.2)
    assert session.start_study("environment") is None
    wait_for(session, lambda: not store.running, timeout=240)
    assert "done" in store.status, store.status
    meta = store.result["meta"]
    assert meta["base_motion"]["kind"] == "random" and meta["base_motion"]["seed"] == 5
    assert len(store.input_src.data["xs"]) == 1 and len(store.response_src.data["xs"]) >= 3
    assert len(store.table_src.data["f"]) == 4
    assert [r["where"] for r in store.table_rows][:2] == ["bearing left", "bearing right"]
    assert "clearance open" in store.summary and "g" in store.summary
    for kind in ("csv", "report"):
        session.export(kind, str(tmp_path / f"env.{kind}"), study="environment")
    assert (tmp_path / "env.csv").read_text().startswith("# rotor_core environment study")
    assert b"foundation acceleration PSD" in (tmp_path / "env.report").read_bytes()
    session.view = "environment"
    query = parse_qs(session.share_query[1:])
    assert query["environment.motion_kind"] == ["random"] and query["environment.seed"] == ["5"]
    session.view = "single run"
    # a record: 0.4 s of a 100 Hz sine in g at 10 kHz
    t = np.arange(4001) / 1e4
    a = -2e-5 * (2 * np.pi * 100) ** 2 * np.sin(2 * np.pi * 100 * t) / 9.80665
    text = "time_s,accel_y_g\n" + "".join(f"{ti:.6f},{ai:.9g}\n" for ti, ai in zip(t, a))
    session.store_record(text.encode(), "flight.csv")  # checked off the loop, then named in the view
    wait_for(session, lambda: store.motion_kind == "record", timeout=30)
    assert "flight.csv" in store.record_name and "4,001 samples" in store.record_name
    kept = store.record_path
    store.param.update(duration_s=0.3, max_discard_s=0.0)
    assert session.start_study("environment") is None
    wait_for(session, lambda: not store.running, timeout=240)
    assert store.result["meta"]["base_motion"]["kind"] == "record", store.status
    bad = (
        "time_s,accel_y_g\n"
        + "".join(f"{k * 1e-3},0\n" for k in range(10))
        + "0.005,1\n"
        + "".join(f"{0.02 + k * 1e-3},0\n" for k in range(20))
    )
    session.store_record(bad.encode(), "bad.csv")  # refused as it arrives, naming the line; nothing stored
    wait_for(session, lambda: store.status.startswith("record refused"), timeout=30)
    assert "line 12" in store.status and store.record_path == kept and not store.running
    from rotor_dashboard.uploads import store as upload_store

    stored = sorted(p.name for p in upload_store().folder(session.session_key).rglob("*") if p.is_file())
    assert len(stored) == 1 and stored[0].endswith(".csv"), stored  # the good record only
