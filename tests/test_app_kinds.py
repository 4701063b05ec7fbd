"""A study kind written in a test file gets a dashboard store and view without editing the package: the view's
part (:class:`rotor_dashboard.kinds.KindView`) registers beside the engine's kind, and the one generic store and
view take it. The kind is tests/test_study_engine.py's (free-free bending against Young's modulus, whose
frequencies scale with sqrt(E) exactly), so rows put in the wrong source column or out of order fail."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import param
import pytest
from rotor_dashboard.kinds import KIND_VIEWS, KindView
from rotor_dashboard.kinds import register as register_view
from rotor_dashboard.session_settings import shared_fields
from rotor_dashboard.studies import StudyStore
from test_study_engine import FreeFreeBending, shaft

from rotor_core.studies import KINDS, register, run_study


class BendingView(KindView):
    kind = "free_free_bending"
    view_name = "free-free bending"
    title = "Free-free bending against Young's modulus"
    help = "The bare shaft's first bending frequency at each modulus."
    fields = {"start": "From E", "stop": "To E", "n": "Values", "in_gpa": "From and To in GPa"}
    defaults = {"start": 3.4e10, "stop": 13.6e10, "n": 3}

    def parameters(self) -> dict:  # a field of this kind's own, which no other store has
        return {"in_gpa": param.Boolean(False, doc="From and To typed in GPa (else Pa)")}

    def scale(self, store) -> float:
        return 1e9 if store.in_gpa else 1.0

    def form(self, store) -> dict:
        return {}  # in_gpa is the view's unit, not a spec field

    def sources(self) -> dict:
        return {"src": ("source", dict(e_pa=[], f_hz=[]))}

    def points(self, store, e) -> None:
        store.src.stream(
            dict(e_pa=[r["youngs_modulus_pa"] for r in e.rows], f_hz=[r["first_bending_hz"] for r in e.rows])
        )


@pytest.fixture
def bending():
    register(FreeFreeBending())
    register_view(BendingView)
    yield "free_free_bending"
    del KIND_VIEWS["free-free bending"]
    del KINDS["free_free_bending"]


def test_a_kind_from_a_test_file_fills_its_store(bending):
    store = StudyStore.of(bending)
    assert (store.start, store.stop, store.n) == (3.4e10, 13.6e10, 3)
    assert store.src.name == "free_free_bending_source"
    spec = store.spec()
    store.begin(1, spec, 0, "this process")
    for e in run_study(shaft(), spec):
        store.on_event(e)
    e_pa, f_hz = np.array(store.src.data["e_pa"]), np.array(store.src.data["f_hz"])
    assert e_pa.tolist() == [3.4e10, 8.5e10, 13.6e10]
    np.testing.assert_allclose(f_hz / f_hz[0], np.sqrt(e_pa / e_pa[0]), rtol=1e-9)
    assert store.points == 3 and not store.running
    assert store.status.startswith("study 1: done, 3 points") and store.summary.startswith("first bending")
    store.begin(2, spec, 0, "this process")  # a new start empties the source
    assert store.src.data["e_pa"] == []


def test_a_kind_from_a_test_file_declares_its_own_fields(bending):
    store = StudyStore.of(bending)
    store.param.update(in_gpa=True, start=34.0, stop=136.0)
    spec = store.spec()
    assert (spec.start, spec.stop) == (3.4e10, 13.6e10)
    assert "in_gpa" in shared_fields(bending)  # a link carries it
    assert "in_gpa" not in StudyStore.of("response").param and "variable" not in store.param
    with pytest.raises(TypeError, match="StudyStore.of"):
        StudyStore(bending)


def test_a_kind_from_a_test_file_gets_a_view(bending):
    pn = pytest.importorskip("panel")
    from rotor_dashboard.study_views import StudyView

    store = StudyStore.of(bending)
    session = SimpleNamespace(
        studies={bending: store}, start_study=lambda kind: None, stop=lambda: None, export=None, export_failed=None
    )
    view = StudyView(session, bending)
    css = {c for w in view.inputs.objects for c in getattr(w, "css_classes", [])}
    assert {"w-free_free_bending-start", "w-free_free_bending-stop", "w-free_free_bending-n"} <= css
    (box,) = [w for w in view.inputs.objects if "w-free_free_bending-in_gpa" in w.css_classes]
    assert isinstance(box, pn.widgets.Checkbox)  # a Boolean field gets a checkbox without the view naming one
    assert view.figures == [] and "Free-free bending" in view.layout.objects[0].object
