"""The page's foundation motion in the run-up, frequency-response and bifurcation views (app/kinds/motion.py,
issue 34 item 2): the view's inputs make the spec's ``motion`` the engine runs (the same description the
environment view and the command line's flags make), "none" leaves the sine alone, only the motion's own inputs
are shown, and a link carries the motion but not the PSD table."""

from __future__ import annotations

import pytest
from rotor_dashboard.kinds import kind_view
from rotor_dashboard.session_settings import shared_fields
from rotor_dashboard.studies import StudyStore


@pytest.mark.parametrize("kind", ["runup", "response", "bifurcation"])
def test_the_motion_inputs_make_the_specs_motion(kind):
    store = StudyStore.of(kind)
    assert store.motion_kind == "none" and store.spec().motion == {}  # the paper's studies as they were
    store.param.update(motion_kind="tones", tones="37.3:1e-4")
    assert store.spec().motion == {"tones": "37.3:1e-4"}
    store.param.update(motion_kind="random", tones="", seed=7)
    motion = store.spec().motion
    assert motion["seed"] == 7 and motion["psd_csv"].startswith("frequency_hz,psd_g2_hz") and "tones" not in motion
    view = kind_view(kind)
    assert view.applies(store, "psd_csv") and view.applies(store, "seed") and not view.applies(store, "shock")
    store.motion_kind = "none"
    assert not any(view.applies(store, f) for f in ("tones", "psd_csv", "seed", "shock"))
    assert view.applies(store, "motion_kind")
    carried = shared_fields(kind)
    assert {"motion_kind", "tones", "seed"} <= set(carried) and "psd_csv" not in carried


def test_a_shock_is_offered_in_the_run_up_only():
    assert "shock" in StudyStore.of("runup").param["motion_kind"].objects
    for kind in ("response", "bifurcation"):
        assert "shock" not in StudyStore.of(kind).param["motion_kind"].objects
    store = StudyStore.of("runup")
    store.param.update(motion_kind="shock", shock="haversine:5:8")
    assert store.spec().motion == {"shock": "haversine:5:8"}


def test_the_environment_view_keeps_its_motion():
    store = StudyStore.of("environment")
    assert store.motion_kind == "random"
    store.param.update(motion_kind="tones", tones="21.6:2.66e-4")
    assert store.spec().motion == {"tones": "21.6:2.66e-4"}
    store.motion_kind = "record"
    with pytest.raises(ValueError, match="upload a recorded acceleration"):
        store.spec()
