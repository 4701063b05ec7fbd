"""The study kinds (rotor_core.studies), as the CLI and the dashboard run them: physics of what they report,
streaming, stop and export.

Every case sets its ring law, Rayleigh ratio and imperfection through the preset it names (passive: hysteretic
ring; paper: skew ring), with the operating point given explicitly."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest

from rotor_core import RotorParams
from rotor_core.live import StopRun
from rotor_core.studies import (
    Context,
    StudyCurve,
    StudyDone,
    StudyPoint,
    StudyStarted,
    run_study,
    study_csv,
    study_npz,
    study_spec,
)


def passive(**kw) -> RotorParams:
    return RotorParams.preset(
        "passive", **dict(dict(speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4), **kw)
    )


def run(p, spec, **kw):
    events = list(run_study(p, spec, Context(**kw)))
    assert isinstance(events[0], StudyStarted) and isinstance(events[-1], StudyDone)
    return events


def test_response_transmissibility_is_one_far_below_resonance_and_linear_in_amplitude():
    """At 8 Hz (the first mode is near 57 Hz) the rotor follows its foundation: p-p = 2A, transmissibility 1;
    and it stays 1 when A doubles (a base excitation applied as a force, or p-p scaled wrongly, fails this)."""
    p = passive(base_frequency_hz=8.0)
    events = run(
        p, study_spec("response", 1e-4, 2e-4, 2, variable="base_amplitude_m", duration_s=0.5, harmonic_balance=False)
    )
    rows = events[-1].result["rows"]
    assert [r["value"] for r in rows] == [1e-4, 2e-4]
    for r in rows:
        assert r["status"] == "ok"
        assert r["transmissibility"] == pytest.approx(1.0, abs=0.05)
        assert r["pp_y_m"] == pytest.approx(2 * r["base_amplitude_m"], rel=0.05)
    # the amplitude ratio divides by the fixed-foundation case, the same for both points
    ref = events[-1].result["meta"]["reference"]["pp_y_m"]
    assert [r["amplitude_ratio"] for r in rows] == pytest.approx([r["pp_y_m"] / ref for r in rows])


def test_response_points_stream_one_by_one_and_match_the_report_cases():
    from rotor_core.studies.paper import run_trace_case

    p = passive()
    spec = study_spec("response", 60.0, 140.0, 3, duration_s=0.3, max_discard_s=1.0)
    events = run(p, spec)
    points = [e for e in events if isinstance(e, StudyPoint)]
    assert [e.done for e in points] == [1, 2, 3] and all(len(e.rows) == 1 for e in points)
    # the harmonic-balance curve comes first, and agrees with the time simulations where they meet
    curves = [i for i, e in enumerate(events) if isinstance(e, StudyCurve)]
    assert curves and max(curves) < events.index(points[0]) and events[max(curves)].done
    curve = events[-1].result["meta"]["harmonic_balance"]
    assert len(curve) == spec.hb_points and all(c["converged"] and c["stable"] for c in curve)
    for r in events[-1].result["rows"]:
        hb_pp = np.interp(r["value"], [c["value"] for c in curve], [c["pp_y_m"] for c in curve])
        assert hb_pp == pytest.approx(r["pp_y_m"], rel=0.05)
    rows = events[-1].result["rows"]
    case = run_trace_case(
        dict(
            key=0,
            preset="passive",
            overrides=dict(speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4),
            duration_s=0.3,
            max_discard_s=1.0,
            traces=False,
        )
    )
    assert rows[1]["pp_y_m"] == pytest.approx(case["pp_y_m"], rel=1e-9)
    # near the support resonance (60 Hz) the foundation motion is amplified, above it isolated
    assert rows[0]["transmissibility"] > 1 > rows[2]["transmissibility"]


def test_response_local_processes_give_the_same_numbers():
    p = passive()
    spec = study_spec("response", 80.0, 120.0, 2, duration_s=0.2, max_discard_s=0.5, harmonic_balance=False)
    one = run(p, spec, workers=1)[-1].result["rows"]
    two = run(p, spec, workers=2, tick_s=0.05)[-1].result["rows"]
    assert [r["pp_y_m"] for r in one] == [r["pp_y_m"] for r in two]


def test_response_of_the_paper_ring_reports_growth_as_physics():
    """The paper's skew ring at 100 Hz, Rayleigh 2%, with the tilt imperfection grows at its backward conical
    mode near 122 Hz (MODEL-NOTES; tests/test_stability pins the linear prediction): the point says so."""
    p = RotorParams.preset(
        "paper", speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4, rayleigh_xi1=0.02, rayleigh_xi2=0.02
    )
    p.imperfection_m = 1e-8
    spec = study_spec("response", 100.0, 100.0, 1, duration_s=0.5, max_discard_s=2.0, harmonic_balance=False)
    rows = run(p, spec)[-1].result["rows"]
    r = rows[0]
    assert r["diverged"] and r["status"] != "ok"
    assert r["growth_rate_1_s"] > 0
    assert r["growth_frequency_hz"] == pytest.approx(122.0, rel=0.1)
    assert math.isnan(r["amplitude_ratio"]) and math.isnan(r["transmissibility"])


def test_bifurcation_period_is_the_denominator_of_f_vc_over_f_base():
    """f_vc = 224 Hz: at f_base = 112 Hz the response repeats every base period (f_vc = 2 f_base); at 100 Hz
    f_vc / f_base = 56/25, so it repeats every 25 base periods, not fewer."""
    p = passive()
    assert p.f_vc_hz == pytest.approx(224.0, rel=1e-3)
    rows = run(p, study_spec("bifurcation", 100.0, 112.0, 2, duration_s=1.0, max_discard_s=2.0))[-1].result["rows"]
    kinds = {r["f_base_hz"]: (r["kind"], r["period"]) for r in rows}
    assert kinds == {100.0: ("periodic", 25), 112.0: ("periodic", 1)}
    assert len(rows[1]["poincare_y_m"]) >= 100


def test_campbell_paper_ring_feeds_backward_whirl_and_the_passive_ring_none():
    """With the clearance closed the paper's skew ring has negative-damping backward modes at speed; the causal
    hysteretic ring is passive and has none. At standstill there is no gyroscopic splitting."""
    spec = study_spec("campbell", 0.0, 6000.0, 4)
    paper = run(RotorParams.preset("paper"), spec)[-1].result
    hyst = run(passive(), spec)[-1].result
    unstable = [u for r in paper["rows"] for u in r["closed_clearance_unstable"]]
    assert unstable and all(u["whirl"] == "backward" and u["damping_ratio"] < 0 for u in unstable)
    assert not any(r["closed_clearance_unstable"] for r in hyst["rows"])
    still = np.array(hyst["rows"][0]["frequencies_hz"])
    spinning = np.array(hyst["rows"][-1]["frequencies_hz"])
    assert not np.allclose(still, spinning, rtol=1e-6)  # gyroscopic effects split the modes with speed
    for c in hyst["meta"]["crossings"]:
        order = 1.0 if c["line"] == "1X" else hyst["meta"]["b_n"]
        assert c["freq_hz"] == pytest.approx(order * c["speed_rpm"] / 60)


def test_runup_envelope_peaks_sit_just_above_campbell_crossings():
    """An accelerating unbalanced rotor peaks a little after it crosses a critical speed (1X or the VC line):
    each of the two largest envelope peaks lies within 10% above a crossing the Campbell diagram predicts."""
    events = run(passive(), study_spec("runup", 0.0, 6000.0, 12, accel_rad_s2=300.0))
    meta = events[-1].result["meta"]
    crossings = [c["speed_rpm"] for c in meta["crossings"]]
    for pk in meta["peaks"][:2]:
        assert any(0.98 * c <= pk["speed_rpm"] <= 1.1 * c for c in crossings), (pk, crossings)
    frames = [e for e in events if isinstance(e, StudyPoint)]
    assert len(frames) == 12
    speeds = [f.rows[0]["speed_rpm"] for f in frames]
    assert np.all(np.diff(speeds) > 0)
    assert events[-1].result["params"]["base_amplitude_m"] == 0.0  # the paper's run-ups: fixed foundation


def test_runup_study_envelope_is_run_up_s():
    from rotor_core.simulate import run_up

    spec = study_spec("runup", 0.0, 3000.0, 4, accel_rad_s2=400.0)
    p = passive()
    meta = run(p, spec)[-1].result["meta"]
    ref = run_up(spec.ramped(p), spec.duration_s())
    assert meta["envelope"]["amp_y_m"] == pytest.approx(ref.amp_y_m.tolist(), rel=1e-9)


def test_stop_keeps_the_points_so_far():
    events = run_study(passive(), study_spec("campbell", 0.0, 6000.0, 30))
    seen = []
    for e in events:
        if isinstance(e, StudyPoint):
            seen.append(e)
            if len(seen) == 3:
                break
    done = events.throw(StopRun())
    assert isinstance(done, StudyDone) and done.stopped
    assert len(done.result["rows"]) == 3


def test_export_csv_and_npz_carry_the_assumptions_and_rows(tmp_path):
    done = run(passive(), study_spec("campbell", 0.0, 3000.0, 3))[-1]
    text = study_csv(done.result)
    assert text.startswith("# rotor_core campbell study: hysteretic ring")
    assert len(text.strip().splitlines()) == 2 + 3
    study_npz(done.result, str(tmp_path / "c.npz"))
    with np.load(tmp_path / "c.npz") as z:
        assert z["speed_rpm"].tolist() == [0.0, 1500.0, 3000.0]
        assert json.loads(str(z["study_json"]))["kind"] == "campbell"


def test_study_report_is_offline_and_states_the_assumptions(tmp_path):
    from rotor_core.studies import study_report

    done = run(passive(), study_spec("bifurcation", 112.0, 112.0, 1, duration_s=0.5, max_discard_s=1.0))[-1]
    out = study_report(done.result, str(tmp_path / "b.html"))
    html = open(out["html"]).read()
    assert "hysteretic ring" in html and "periodic, period 1" in html
    assert "cdn.bokeh.org" not in html and "https://" not in html.split("<body")[0]


@pytest.mark.parametrize(
    "args, kw, words",
    [
        (("response", 10.0, 5.0, 3), {}, "to: must not be below"),
        (("response", 0.0, 50.0, 3), {}, "from: the swept"),
        (("response", 10.0, 50.0, 0), {}, "points:"),
        (("response", 10.0, 50.0, 1_000_000), {}, "points:"),
        (("response", 10.0, math.nan, 3), {}, "stop: must be a finite"),
        (("response", 10.0, 50.0, 3), {"duration_s": 0.0}, "steady window"),
        (("response", 10.0, 50.0, 3), {"variable": "speed"}, "variable:"),
        (("bifurcation", 0.0, 50.0, 3), {}, "from: f_base"),
        (("runup", 3000.0, 3000.0, 3), {}, "to: the run-up must end above"),
        (("runup", 0.0, 3000.0, 3), {"accel_rad_s2": 0.0}, "acceleration:"),
        (("runup", 0.0, 3000.0, 3), {"unbalance_kgm": -1.0}, "unbalance:"),
        (("campbell", -5.0, 3000.0, 3), {}, "from: speed"),
        (("campbell", 0.0, 1e9, 3), {}, "speed_rpm"),
        (("fourier", 0.0, 1.0, 3), {}, "unknown kind"),
        (("campbell", 0.0, 3000.0, 3), {"duration_s": 1.0}, "no field duration_s"),
    ],
)
def test_bad_specs_are_refused_before_anything_runs(args, kw, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(")) as e:
        run_study(passive(), study_spec(*args, **kw))
    assert "\n" not in str(e.value)


def test_a_sweep_over_f_base_needs_a_base_amplitude():
    with pytest.raises(ValueError, match="amplitude: must be > 0"):
        run_study(passive(base_amplitude_m=0.0), study_spec("response", 10.0, 50.0, 3))


def test_csv_of_a_response_reads_back(tmp_path):
    import csv

    spec = study_spec("response", 8.0, 8.0, 1, duration_s=0.3, harmonic_balance=False)
    done = run(passive(base_frequency_hz=8.0), spec)[-1]
    rows = list(csv.reader(io.StringIO(study_csv(done.result))))
    header, values = rows[1], rows[2]
    assert float(values[header.index("transmissibility")]) == pytest.approx(1.0, abs=0.05)


def test_golden_ratio_forcing_is_quasi_periodic_not_chaotic():
    """f_vc / f_base = the golden ratio (224 / 138.44 Hz): no period ever; the 0-1 test, on the 1000 samples the
    run records for it, says regular motion (K near 0). A 1 s record (138 samples) had K = 0.42 here."""
    rows = run(passive(), study_spec("bifurcation", 138.44, 138.44, 1, duration_s=1.0))[-1].result["rows"]
    r = rows[0]
    assert r["kind"] == "quasi-periodic" and r["n_samples"] >= 1000 and abs(r["k_01"]) < 0.1


def test_report_says_which_of_the_papers_orbits_are_chaotic(tmp_path):
    """The paper calls Fig. 9e-g chaotic by eye; f_vc = 224 Hz is commensurate with its f_base values, so by
    the test the hysteretic ring's orbits are periodic (100 Hz: period 25; 224 Hz: period 1), and the
    section's sentence counts what was found."""
    from rotor_core.report import studies_report
    from rotor_core.report.sections import chaos_section
    from rotor_core.studies.paper import run_studies

    out = run_studies(quick=True, workers=2, only=["chaos"])
    passive_cases = {c["f_base_hz"]: c for c in out["chaos"] if c["preset"] == "passive"}
    assert (passive_cases[100.0]["kind"], passive_cases[100.0]["period"]) == ("periodic", 25)
    assert (passive_cases[224.0]["kind"], passive_cases[224.0]["period"]) == ("periodic", 1)
    text = chaos_section(out["chaos"]).text
    assert "hysteretic ring (&#x27;passive&#x27;): 2 periodic" in text
    assert "None is chaotic by the test" in text
    assert "chaotic by eye" in open(studies_report(out, str(tmp_path))["html"]).read()


def test_the_harmonic_balance_curve_streams_point_by_point_and_keeps_to_its_budget():
    """Each curve point is its own event (so Stop is seen between points); past its stated budget the curve
    ends, says so, and the time simulations still run."""
    p = passive()
    events = run(p, study_spec("response", 90.0, 110.0, 1, duration_s=0.2, max_discard_s=0.5, hb_points=4))
    curves = [e for e in events if isinstance(e, StudyCurve)]
    assert [len(e.rows) for e in curves] == [1, 1, 1, 1] and curves[-1].done and "budget 60 s" in curves[0].text
    spec = study_spec("response", 90.0, 110.0, 1, duration_s=0.2, max_discard_s=0.5, hb_points=4, hb_budget_s=0.0)
    events = run(p, spec)
    curves = [e for e in events if isinstance(e, StudyCurve)]
    assert sum(len(e.rows) for e in curves) == 1 and [e.done for e in curves] == [False, True]
    assert "stopped after 1 of 4 points" in curves[-1].text
    assert [e for e in events if isinstance(e, StudyPoint)]  # the time simulation followed


def test_a_continuation_stops_at_its_deadline_and_says_so():
    import time

    from rotor_core.frequency import HarmonicBalance
    from rotor_core.frequency.continuation import continuation

    curve = continuation(HarmonicBalance(passive()), "f_base", 90.0, 110.0, deadline=time.perf_counter())
    assert "time budget" in curve.stopped and len(curve.points) <= 1


def test_a_stop_ends_a_harmonic_balance_point_in_hand():
    """The caller's ``interrupt()`` is looked at inside a harmonic-balance point, not only between events: on the
    drive line at 60 Hz the first point is not found from the linear guess (Newton's 40 iterations, then a
    continuation in A: ~50 s), and a Stop asked at the fifth look ends the curve there, saying so, before any
    point is solved. (Before, Stop waited for the point: 52.7 s in the page, measured.)"""
    from rotor_core.model.resolve import bind_model

    p = bind_model(passive(base_frequency_hz=60.0), "tail-rotor-driveline")
    looks = []

    def interrupt() -> bool:
        looks.append(1)
        return len(looks) >= 5

    events = run_study(p, study_spec("response", 60.0, 100.0, 2, duration_s=0.2), Context(interrupt=interrupt))
    assert isinstance(next(events), StudyStarted)
    curve = next(events)
    assert isinstance(curve, StudyCurve) and curve.done and curve.rows == []
    assert "stopped after 0 points" in curve.text
    assert len(looks) < 20  # it ended at the Stop: a few more looks on the way out, not the rest of the point
    events.close()


def test_the_frc_study_point_by_point_is_one_sweep():
    """The frc kind solves its curve a point at a time (so Stop and a budget land between points) and must give
    one sweep's solutions: each point continues from the last two converged ones (the secant) and the last
    factors. Restarting each point from the last solution alone converges to the same branch only to Newton's
    tolerance (1e-6 of the size), and moves where a jump is flagged."""
    from rotor_core.frequency import HarmonicBalance
    from rotor_core.frequency.continuation import sweep

    p = RotorParams.preset("paper", base_amplitude_m=2e-4, base_frequency_hz=30.0, speed_rpm=4200.0)
    done = run(p, study_spec("frc", 30.0, 40.0, 6, stability="none"))[-1]
    one = sweep(HarmonicBalance(p), "f_base", np.linspace(30.0, 40.0, 6))
    pp = [pt.solution.pp() for pt in one.points]
    assert [r["pp_y_m"] for r in done.result["rows"]] == pytest.approx([v[1] for v in pp], rel=1e-12)
    assert [f["value"] for f in done.result["meta"]["coarse"]] == [f["value"] for f in one.coarse]
