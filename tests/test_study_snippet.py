"""A study's Python snippet (issue 38 item 5): the notebook API code a study view and a study report show runs
that study on the same parameters to the last bit, whatever machine, preset and knobs it was made from."""

from __future__ import annotations

import pytest

import rotor_core as rc
from rotor_core.api import Rotor
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from rotor_core.studies import run_to_end, study_spec
from rotor_core.studies.snippet import study_snippet


def _ran(snippet: str, monkeypatch) -> tuple:
    """What the snippet's ``rotor.study`` call would run: its parameters and its spec."""
    seen = {}

    def study(self, kind, op=None, workers=1, **fields):
        seen.update(params=self.params(op), spec=study_spec(kind, **fields))
        return None

    monkeypatch.setattr(Rotor, "study", study)
    exec(compile(snippet, "snippet", "exec"), {})
    return seen["params"], seen["spec"]


def _passive():
    p = RotorParams.preset("passive", speed_rpm=3100.0, base_frequency_hz=87.5, loss_factor=0.21)
    p.rayleigh_xi1 = 0.015
    return p


def _blower():
    p = bind_model(RotorParams.preset("paper"), "docs/examples/blower.toml")
    p.param.update(speed_rpm=3300.0, imperfection_m=0.0)
    return p


def _still_line():
    p = bind_model(RotorParams.preset("paper"), "tail-rotor-driveline")
    p.param.update(base_amplitude_m=0.0, base_frequency_hz=77.0)
    return p


@pytest.mark.parametrize("make", [_passive, _blower, _still_line], ids=["paper-passive", "blower", "drive-line"])
def test_the_snippet_runs_the_study_on_the_same_parameters(make, monkeypatch):
    """Every knob the study ran with is the snippet's, value for value (a knob left out, a sine written at the
    wrong frequency, the file's [operating] table re-applied over a changed speed: each differs)."""
    p = make()
    spec = study_spec("campbell", 0.0, 6000.0, 13, n_modes=6)
    params, made = _ran(study_snippet(p, spec.to_dict(), model_arg=p.model), monkeypatch)
    assert params.values() == p.values()
    assert made.to_dict() == spec.to_dict()


def test_the_snippet_reproduces_the_studys_rows():
    """Run as written, the snippet's study gives the rows the study gave (to the eigensolver's round-off)."""
    p = _passive()
    spec = study_spec("campbell", 0.0, 6000.0, 7, n_modes=4)
    direct = run_to_end(p, spec)
    scope: dict = {}
    exec(compile(study_snippet(p, spec.to_dict()), "snippet", "exec"), scope)
    rows = scope["result"].rows
    assert [r["speed_rpm"] for r in rows] == [r["speed_rpm"] for r in direct["rows"]]
    for a, b in zip(rows, direct["rows"]):
        assert a["frequencies_hz"] == pytest.approx(b["frequencies_hz"], rel=1e-9)
    assert isinstance(scope["rotor"], rc.Rotor)


def test_the_report_and_the_page_show_the_snippet(tmp_path):
    """A finished study's offline report and its page view carry the snippet (escaped once in the report's
    HTML; a model file named by its name alone, not the server's path to it)."""
    import html
    import json
    import re

    from rotor_dashboard.session import DashboardSession
    from rotor_dashboard.study_views import StudyView

    from rotor_core.studies import run_study, study_report
    from rotor_core.studies.snippet import result_snippet

    model = tmp_path / "fan <a>.toml"
    model.write_text(open("docs/examples/blower.toml").read())
    p = bind_model(RotorParams.preset("paper"), str(model))
    result = run_to_end(p, study_spec("campbell", 0.0, 3000.0, 3, n_modes=2))
    snippet = result_snippet(result)
    assert "rc.load_rotor('fan <a>.toml')" in snippet and str(tmp_path) not in snippet
    report = tmp_path / "r.html"
    study_report(result, str(report))
    # the page's document as Bokeh embeds it (its JSON escaped for the script tag): the Divs' texts
    embedded = re.search(r'<script type="application/json"[^>]*>(.*?)</script>', report.read_text(), re.S)
    texts = []

    def walk(node) -> None:
        if isinstance(node, dict):
            texts.extend(v for k, v in node.items() if k == "text" and isinstance(v, str))
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(json.loads(html.unescape(embedded.group(1))))
    assert any(html.escape(snippet) in t for t in texts)
    s = DashboardSession(start_worker=False)
    StudyView(s, "campbell")
    store = s.studies["campbell"]
    spec = study_spec("campbell", 0.0, 3000.0, 3, n_modes=2)
    store.begin(1, spec, 0, "this process")
    for e in run_study(s.rotor, spec):
        store.on_event(e)
    assert store.snippet == result_snippet(store.result) and store.snippet.startswith("import rotor_core as rc")
