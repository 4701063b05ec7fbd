"""A/B in the page without a browser (issue 38 item 3): a finished run or study pinned as A stays drawn, grey,
beneath what runs next, with what differs and B - A listed; the comparison report holds both; a study view
shows the shell command that reruns it."""

import json

import pytest

pytest.importorskip("panel")

from rotor_dashboard.session import DashboardSession  # noqa: E402
from rotor_dashboard.study_views import StudyView  # noqa: E402
from rotor_dashboard.views import OrbitView, SpectrumView  # noqa: E402
from session_helpers import wait_for  # noqa: E402


@pytest.fixture(scope="module")
def session():
    s = DashboardSession()
    wait_for(s, lambda: s.worker.ready, timeout=90)
    s.run_seconds = 1.0
    yield s
    s.close()


def pinned(fig) -> list:
    return [r for r in fig.renderers if r.name == "pinned"]


def test_a_pinned_run_stays_beneath_the_next_and_the_differences_are_listed(session, tmp_path):
    orbit, spectrum = OrbitView(session), SpectrumView(session)
    session.start_run()
    wait_for(session, lambda: not session.running and session.last_done is not None, timeout=90)
    a_job, a_y = session.last_result_job, list(session.orbit.data["y"])
    a_pp = session.last_done.steady.to_dict()["pp_y_m"]
    # the results strip (issue 38 item 7) holds the drawn p-p with its reference, and the modes' verdict
    strip = session.results_strip
    assert strip["motion"] == pytest.approx((session.drawn_pp_m[0] * 1e6, session.drawn_pp_m[1] * 1e6))
    assert strip["reference"] == f"relative to {session.drawn_against}" and strip["verdict"] in ("stable", "UNSTABLE")
    assert session.pin_run() is None
    (copy,) = pinned(orbit.figure)
    assert list(copy.data_source.data["y"]) == a_y and copy.data_source is not session.orbit
    assert all(len(pinned(f)) == 2 for f in spectrum.figures.values())  # its x and y lines

    session.rotor.loss_factor = 0.31  # the slider: B runs
    wait_for(session, lambda: not session.running and session.last_result_job != a_job, timeout=90)
    b_pp = session.last_done.steady.to_dict()["pp_y_m"]
    assert a_pp != b_pp and list(session.orbit.data["y"]) != a_y
    assert list(pinned(orbit.figure)[0].data_source.data["y"]) == a_y  # A is what it was
    text = session.comparison_text
    assert f"A is run {a_job}" in text and f"B is run {session.last_result_job}" in text
    assert "loss\\_factor: A 0\\.12, B 0\\.31" in text
    row = next(line for line in text.splitlines() if line.startswith("| pp_y [um] |"))
    assert row == f"| pp_y [um] | {a_pp * 1e6:.4g} | {b_pp * 1e6:.4g} | {(b_pp - a_pp) * 1e6:.4g} |"

    path = tmp_path / "ab.html"
    session.export("compare", str(path))
    html = path.read_text()
    assert "rotor_core comparison: two runs" in html and "loss_factor" in html
    # its tables show motion in um (issue 38 item 7), the JSON beside it SI
    assert "pp_y [um]" in html
    data = json.loads(path.with_suffix(".json").read_text())
    pp = next(m for m in data["measures"] if m["name"] == "pp_y_m")
    assert pp["a"] == pytest.approx(a_pp, rel=1e-6)
    session.clear_run_pin()
    assert not pinned(orbit.figure) and session.comparison_text == ""
    with pytest.raises(LookupError, match="nothing pinned"):
        session.export("compare", str(path))


def test_a_pinned_study_and_the_command_that_reruns_it(session, tmp_path):
    view = StudyView(session, "campbell")
    store = session.studies["campbell"]
    store.param.update(start=0.0, stop=6000.0, n=4)
    session.start_study("campbell")
    wait_for(session, lambda: store.result is not None and not store.running, timeout=90)
    assert store.command.startswith("rotor-core study campbell ") and "--field stop=6000.0" in store.command
    assert store.pin() is None
    figures = [f for f in view.figures if pinned(f)]
    assert figures, "the Campbell diagram draws A"
    first = figures[0]
    a_data = [dict(r.data_source.data) for r in pinned(first)]
    session.rotor.loss_factor = 0.2
    session.start_study("campbell")
    wait_for(
        session, lambda: store.result is not None and not store.running and store.job != store.pinned_job, timeout=90
    )
    assert [dict(r.data_source.data) for r in pinned(first)] == a_data
    assert f"A is study {store.pinned_job}" in store.comparison_text
    assert "B - A at the 4 values both have" in store.comparison_text
    assert "loss\\_factor" in store.comparison_text
    path = tmp_path / "ab_campbell.html"
    session.export("compare", str(path), "campbell")
    assert "B - A at the values both studies have" in path.read_text()
