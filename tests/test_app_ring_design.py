"""The ring designer's page view (issue 38 item 4) without a browser: on an uploaded model it runs the study
engine's ring-design kind from the view's fields, draws the evaluations as they come, and downloads the best
design as a model file that extends the upload by its file name and gives the reported worst transmissibility
when its curve is run again from the shell."""

import contextlib
import io
import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("panel")

from rotor_dashboard.session import DashboardSession  # noqa: E402
from rotor_dashboard.study_views import StudyView  # noqa: E402
from session_helpers import wait_for  # noqa: E402

from rotor_core.cli.main import main  # noqa: E402

BLOWER = Path(__file__).resolve().parents[1] / "docs" / "examples" / "blower.toml"


def test_the_ring_designer_view_finds_and_writes_a_design(tmp_path, monkeypatch):
    s = DashboardSession()
    try:
        wait_for(s, lambda: s.worker.ready)
        s.auto_run = False
        store = s.studies["ring-design"]
        view = StudyView(s, "ring-design")
        assert "ring designer takes a model" in s.start_study("ring-design")  # the paper's machine: said why
        assert s.load_model_file(BLOWER.read_bytes(), "blower.toml") is None
        store.param.update(start=30.0, stop=80.0, n=4, n_stiffness=2, n_loss=2, refine_evaluations=0)
        assert s.start_study("ring-design") is None
        wait_for(s, lambda: store.result is not None and not store.running, timeout=240)
        meta = store.result["meta"]
        assert len(store.rows) == 5 and meta["best"] is not None and meta["best"]["feasible"]
        pane = next(p for p in view.layout.objects if "w-ring-design-plot" in (p.css_classes or []))
        assert pane.object is not None and pane.object.title.text.startswith("ring design: worst transmissibility")
        assert "best: rings of k1" in store.summary
        # the download: the design as the page writes it, extending the upload by its file name
        ((label, _, write, _),) = view.kind_view.downloads(store)
        write(str(tmp_path / "design.toml"))
        text = (tmp_path / "design.toml").read_text()
        assert 'extends = "blower.toml"' in text and "rotor-models-" not in text
        shutil.copy(BLOWER, tmp_path / "blower.toml")
        monkeypatch.chdir(tmp_path)
        out = io.StringIO()
        best = meta["best"]
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            code = main(
                [
                    "frc",
                    "--model",
                    "design.toml",
                    "--f-base",
                    "30:80:4",
                    "--stability",
                    "hill",
                    "--check",
                    "0",
                    "--json",
                ]
            )
        assert code == 0
        curve = json.loads(out.getvalue())
        assert all(r["stable"] for r in curve["rows"])
        assert max(r["transmissibility"] for r in curve["rows"]) == pytest.approx(best["objective"], rel=1e-9)
    finally:
        s.close()
