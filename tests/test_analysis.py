"""Analyses: spectra, combination tones, run-up against the Campbell diagram, reports."""

import json

import numpy as np
import pytest

from rotor_core import RotorParams, Simulation
from rotor_core.analysis import (
    amplitude_spectrum,
    campbell_crossings,
    combination_table,
    relation_text,
    response_peaks,
    result_combination_table,
    runup_envelope,
    spectral_peaks,
)
from rotor_core.modal import campbell


def test_spectrum_amplitude_convention():
    t = np.arange(0, 2.0, 1e-4)
    x = 3e-6 * np.sin(2 * np.pi * 50 * t) + 1e-6 * np.cos(2 * np.pi * 120 * t) + 7.0
    f, a = amplitude_spectrum(t, x)
    peaks = spectral_peaks(f, a)
    assert [round(p["freq_hz"]) for p in peaks] == [50, 120]
    assert peaks[0]["amplitude"] == pytest.approx(3e-6, rel=1e-3)
    assert peaks[1]["amplitude"] == pytest.approx(1e-6, rel=1e-3)


def test_relation_text():
    assert relation_text(-2, 1, 0) == "f_vc - 2 f_base"
    assert relation_text(3, -1, 0) == "3 f_base - f_vc"
    assert relation_text(1, 1, 0) == "f_vc + f_base"
    assert relation_text(0, 2, 0) == "2 f_vc"
    assert relation_text(1, 0, -1) == "f_base - f_rot"


def test_synthetic_combination_tones_are_labelled_exactly():
    f_base, f_vc = 100.0, 224.0
    truth = {
        (0, 1): 3e-6,
        (1, 0): 2e-6,
        (-2, 1): 4e-7,
        (3, -1): 6e-7,
        (-1, 1): 8e-7,
        (1, 1): 3e-7,
        (0, 2): 5e-7,
        (2, 0): 2e-7,
    }
    t = np.arange(0, 1.0, 1 / 8000)
    rng = np.random.default_rng(3)
    x = sum(a * np.sin(2 * np.pi * (m * f_base + n * f_vc) * t + rng.uniform(0, 6)) for (m, n), a in truth.items())
    x = x + 1e-9 * rng.standard_normal(len(t))
    f, a = amplitude_spectrum(t, x)
    rows = combination_table({"x": spectral_peaks(f, a, rel_height=0.02)}, f_base, f_vc, None, tol_hz=1.0)
    got = {(r["m"], r["n"]): r for r in rows}
    assert set(got) == set(truth)
    for (m, n), amp in truth.items():
        assert got[(m, n)]["amplitude_m"] == pytest.approx(amp, rel=0.02)
        assert got[(m, n)]["k"] == 0
    assert got[(-2, 1)]["relation"] == "f_vc - 2 f_base" and got[(-2, 1)]["freq_hz"] == pytest.approx(24.0, abs=0.1)


def test_unexplained_peak_is_marked():
    rows = combination_table({"y": [{"freq_hz": 37.3, "amplitude": 1e-6}]}, 100.0, 224.0, None, tol_hz=0.5)
    assert rows[0]["relation"] is None and rows[0]["m"] is None


def test_simulated_base_excitation_tones_are_explained():
    """Paper Table 1 at f_base = 100 Hz, 4200 rpm, with a stable (passive) ring."""
    p = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=100.0)
    r = Simulation(p).run(duration_s=1.0)
    assert r.settled
    rows = result_combination_table(r)
    x_rows = {round(row["freq_hz"]): row for row in rows if row["direction"] == "x"}
    for f, rel in ((24, "f_vc - 2 f_base"), (76, "3 f_base - f_vc"), (124, "f_vc - f_base")):
        assert x_rows[f]["relation"] == rel
    top = sorted(x_rows.values(), key=lambda row: -row["amplitude_m"])[:4]
    assert all(row["relation"] for row in top)  # the strongest tones are all combination tones
    assert sum(1 for row in rows if row["relation"]) >= 0.7 * len(rows)


def test_runup_peaks_where_campbell_crosses():
    """Passive ring, 10 g mm unbalance, ramp 2400 -> 6000 rpm at 105 rad/s^2: the Y envelope peaks at the 1X
    crossing of the Y-dominant isolation mode."""
    p = RotorParams.preset(
        "passive", speed_rpm=2400.0, angular_accel_rad_s2=105.0, final_speed_rpm=6000.0, unbalance_kgm=1e-5
    )
    sim = Simulation(p, record_every=4)
    parts = [c for c in sim.stream(3.6, chunk_s=1.0)]
    t = np.concatenate([c.t for c in parts])
    y = np.concatenate([c.values[:, 1] for c in parts])
    rpm = sim.system.speed.rpm(t)
    s, a = runup_envelope(t, y, rpm, 0.05)
    peak = response_peaks(s, a)[0]["speed_rpm"]
    camp = campbell(RotorParams.preset("passive"), np.linspace(2000, 7000, 26), n_modes=6)
    crossings = [c["speed_rpm"] for c in campbell_crossings(camp.speeds_rpm, camp.frequencies_hz, 1.0)]
    nearest = min(crossings, key=lambda c: abs(c - peak))
    assert abs(peak - nearest) / nearest < 0.06
    assert 3000 < peak < 5500


def test_run_report_is_written(tmp_path):
    from rotor_core.report import run_report

    r = Simulation(RotorParams.preset("passive", base_amplitude_m=1e-4, base_frequency_hz=80.0)).run(duration_s=0.3)
    paths = run_report(r, str(tmp_path / "run.html"))
    text = open(paths["html"]).read()
    assert "<script" in text and "cdn.bokeh.org" not in text and "Combination-resonance table" in text
    data = json.load(open(paths["data"]))
    assert data["summary"]["f_vc_hz"] == pytest.approx(224.0)


def test_quick_studies_report_states_only_what_was_computed(tmp_path):
    """`reproduce --quick` on two studies: the report is written, and its text carries the run's own numbers
    (the modes section quotes the first natural frequency the modal study computed)."""
    from rotor_core.report import studies_report
    from rotor_core.studies.paper import run_studies

    studies = run_studies(quick=True, workers=2, only=["fig9", "fig11"])
    paths = studies_report(studies, str(tmp_path))
    text = open(paths["html"]).read()
    f1 = studies["modes"]["paper"]["summary"]["first_natural_hz"]
    assert f"first natural frequency {f1:.1f} Hz" in text
    fixed = next(
        c for c in studies["fig11"] if c["ring_model"] == "hysteretic" and c["overrides"]["base_amplitude_m"] == 0
    )
    assert f"fixed-foundation p-p y {fixed['pp_y_m'] * 1e6:.3f} um" in text
    for frozen in ("13400 rpm", "exactly periodic", "linear to 1%", "73-77 Hz"):
        assert frozen not in text
    data = json.load(open(paths["data"]))
    assert data["meta"]["quick"] is True and set(data) >= {"fig9", "fig11", "modes"}
