"""One result vocabulary for every run (issue 34 item 3): a node's p-p, RMS and peak, absolute and relative to
the foundation, under the same keys whether the foundation's motion is the knobs' sine or tones, held to the
base-excited oscillator's closed forms; an environment run writes --out and --report as a sine run does."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rotor_core.analysis.measures import measure_keys, node_measures
from rotor_core.cli import main
from tests.rotors import disk_on_shaft

E, D, L, M = 2.0e11, 0.012, 0.6, 10.0
K = 48 * E * (math.pi * D**4 / 64) / L**3  # mid-span stiffness of a simply supported shaft [N/m]
FN_HZ = math.sqrt(K / M) / (2 * math.pi)  # 10.70 Hz
ZETA = 0.1


def _jeffcott(tmp_path) -> str:
    """The disk on a light shaft, its bearings rigid on stiff, light, damped supports (the foundation moves the
    rotor through them), Rayleigh damping 10 % at the first mode and at twice it, and gravity: the disk sags
    m g / k = 2.2 mm, eight times the motion a 1 mm tone makes relative to the foundation."""
    path = tmp_path / "jeffcott.toml"
    path.write_text(
        disk_on_shaft(
            youngs_modulus_pa=E,
            diameter_m=D,
            length_m=L,
            disk_kg=M,
            bearing="rigid = {}\nsupport = { mass_kg = 0.01, stiffness_n_m = [1e9, 1e9], damping_ns_m = [2e3, 2e3] }",
            tail=f'[damping]\nkind = "rayleigh_ratios"\nxi = [{ZETA}, {ZETA}]\nat_hz = [{FN_HZ!r}, {2 * FN_HZ!r}]\n',
        ).replace("gravity_m_s2 = 0.0", "gravity_m_s2 = 9.81")
    )
    return str(path)


def _json(capsys, args: list[str]) -> dict:
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def test_a_base_excited_jeffcott_rotor_measures_the_oscillators_absolute_and_relative_motion(tmp_path, capsys):
    """A tone of A = 1 mm at r = 5 Hz / f_n moves the disk by A r^2 / D relative to the foundation and by
    A sqrt(1 + (2 zeta r)^2) / D absolutely (D = sqrt((1 - r^2)^2 + (2 zeta r)^2)): 0.277 A and 1.276 A, p-p twice
    that; a sinusoid's RMS is its amplitude / sqrt(2) and its peak from rest its amplitude. Catches: relative and
    absolute swapped, the base added instead of subtracted (1 - 1.276 / ... ), RMS not about the mean, a peak
    measured from zero instead of the static position."""
    model = _jeffcott(tmp_path)
    a = 1e-3
    run = ["simulate", "--model", model, "--speed-rpm", "0", "--unbalance", "0", "--node", "3"]
    out = _json(capsys, [*run, "--base-tones", f"5:{a}", "--discard", "2", "--duration", "0.4", "--json"])
    r = 5.0 / FN_HZ
    den = math.hypot(1 - r * r, 2 * ZETA * r)
    relative, absolute = a * r * r / den, a * math.hypot(1.0, 2 * ZETA * r) / den
    assert out["pp_y_relative_to_base_m"] == pytest.approx(2 * relative, rel=3e-3)
    assert out["pp_y_m"] == pytest.approx(2 * absolute, rel=1e-3)
    assert out["rms_y_relative_to_base_m"] == pytest.approx(relative / math.sqrt(2), rel=3e-3)
    assert out["rms_y_m"] == pytest.approx(absolute / math.sqrt(2), rel=1e-3)
    assert out["peak_y_relative_to_base_m"] == pytest.approx(relative, rel=3e-3)
    assert out["pp_x_m"] < 1e-9 * out["pp_y_m"]  # nothing shakes X


def test_the_knobs_sine_and_the_same_tone_report_the_same_keys_and_numbers(capsys):
    """`simulate --base-tones 100:2e-4` is the run `--f-base 100 --amplitude 2e-4` makes (both settle window by
    window by default): every measure under the same key, to 1e-9. Before, the tone run gave
    midspan.y.peak_relative_to_base_m and no pp_y_m, and took a fixed 0.5 s lead-in."""
    run = ["simulate", "--preset", "passive", "--duration", "0.2", "--json"]
    tone = _json(capsys, [*run, "--base-tones", "100:2e-4"])
    sine = _json(capsys, [*run, "--f-base", "100", "--amplitude", "2e-4"])
    assert tone["discard_s"] == sine["discard_s"] and tone["settled"] and sine["settled"]
    for key in measure_keys():
        assert tone[key] == pytest.approx(sine[key], rel=1e-9), key
    # the foundation moves in y only: relative and absolute x agree, relative y is the larger at 100 Hz here
    assert sine["pp_x_relative_to_base_m"] == sine["pp_x_m"]
    assert sine["pp_y_relative_to_base_m"] > 1.5 * sine["pp_y_m"]


def test_an_environment_run_writes_its_record_and_report_and_they_hold_its_numbers(tmp_path, capsys):
    """--out and --report were silently dropped for an environment run (exit 0, no file). Now the record holds
    every DOF with the foundation's displacement beside it, and the measures recomputed from the file are the
    printed ones; the report holds the environment's figures."""
    from rotor_core.results import SimulationResult

    npz, report = tmp_path / "run.npz", tmp_path / "run.html"
    args = ["simulate", "--preset", "passive", "--base-tones", "100:2e-4", "--duration", "0.2", "--discard", "0.2"]
    out = _json(capsys, [*args, "--out", str(npz), "--report", str(report), "--json"])
    assert out["out"] == str(npz) and out["report"] == str(report)
    saved = SimulationResult.load(npz)
    assert len(saved.all_dof_names) == len(saved.dof_names)  # every DOF
    t = saved.t
    assert t[0] > 0.2 and t[-1] == pytest.approx(0.4, abs=2 * saved.dt_s)
    np.testing.assert_allclose(saved.base_displacement[:, 1], 2e-4 * np.sin(2 * np.pi * 100 * t), atol=1e-15)
    assert np.all(saved.base_displacement[:, 0] == 0.0)
    j = saved.all_dof_names.index("shaft[10].x")
    again = node_measures(
        np.column_stack(saved.orbit(10)), saved.base_displacement, saved.static_displacement[j : j + 2]
    )
    for key in measure_keys():
        assert again[key] == pytest.approx(out[key], rel=1e-12), key
    text = report.read_text()
    assert "Foundation environment" in text and "response PSDs" in text
    data = json.loads(report.with_suffix(".json").read_text())
    assert data["environment"]["pp_y_m"] == pytest.approx(out["pp_y_m"], rel=1e-6)  # the report keeps 7 digits


def test_a_tone_run_that_diverges_reports_the_sine_runs_growth(capsys):
    """The paper's skew ring at 80 Hz diverges (its backward whirl grows); given as a tone it is the same run and
    its growth is fitted the same way: the same rate, frequency and predicted mode. Before, the environment run
    fitted the largest relative motion anywhere (another number for the same run)."""
    run = ["simulate", "--preset", "paper", "--json"]
    assert main([*run, "--base-tones", "80:2e-4"]) == 3
    tone = json.loads(capsys.readouterr().out)
    assert main([*run, "--f-base", "80", "--amplitude", "2e-4"]) == 3
    sine = json.loads(capsys.readouterr().out)
    assert tone["diverged"] and sine["diverged"]
    assert tone["diverged_at_s"] == sine["diverged_at_s"]
    for key in ("growth_rate_1_s", "growth_frequency_hz", "predicted_growth_rate_1_s"):
        assert tone[key] == pytest.approx(sine[key], rel=1e-9), key
    assert tone["predicted_growth_mode"]["whirl"] == "backward"
