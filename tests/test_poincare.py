"""The Poincare classification against motions whose kind is known by construction, and the bifurcation
command on the model (hysteretic ring, Rayleigh 1 %, A = 0.2 mm, 4200 rpm: f_vc = 224 Hz)."""

import json

import numpy as np
import pytest

from rotor_core.analysis import classify, poincare_samples, zero_one_test

F = 100.0  # the sampling (base) frequency [Hz]
T = np.arange(0.0, 12.0, 1e-4)  # 1200 base periods: enough for the 0-1 test


def section(signal_x, signal_y=None):
    return poincare_samples(T, signal_x, signal_x if signal_y is None else signal_y, F)


def test_a_response_at_the_base_period_is_one_point():
    kind = classify(*section(np.sin(2 * np.pi * F * T) + 0.3 * np.cos(2 * np.pi * 3 * F * T)), scale=2.0)
    assert kind["kind"] == "periodic" and kind["period"] == 1


def test_a_subharmonic_of_order_three_has_period_three():
    kind = classify(*section(np.sin(2 * np.pi * F * T) + 0.5 * np.sin(2 * np.pi * F / 3 * T + 0.4)), scale=3.0)
    assert kind["kind"] == "periodic" and kind["period"] == 3


def test_two_incommensurate_tones_are_quasi_periodic():
    """f and f sqrt(2): the section is a closed curve, never repeating; the 0-1 test says regular (K ~ 0)."""
    x = np.sin(2 * np.pi * F * T) + 0.5 * np.sin(2 * np.pi * F * np.sqrt(2) * T)
    kind = classify(*section(x, np.cos(2 * np.pi * F * np.sqrt(2) * T)), scale=3.0)
    assert kind["kind"] == "quasi-periodic" and abs(kind["k_01"]) < 0.2


def test_a_short_record_is_not_called_chaotic():
    """The 0-1 test on ~100 samples of this model's quasi-periodic responses gave K up to 0.92; on fewer than
    MIN_SAMPLES_01 samples a non-periodic section is "too short" (with the number needed), never chaotic."""
    from rotor_core.analysis.poincare import MIN_SAMPLES_01

    x = np.sin(2 * np.pi * F * T) + 0.5 * np.sin(2 * np.pi * F * np.sqrt(2) * T)
    px, py = section(x, np.cos(2 * np.pi * F * np.sqrt(2) * T))
    kind = classify(px[:120], py[:120], scale=3.0)
    assert kind["kind"] == "too short" and kind["needed"] == MIN_SAMPLES_01


def test_the_logistic_map_at_r_4_is_chaotic():
    """x -> 4 x (1 - x) is chaotic (Lyapunov exponent ln 2): the 0-1 test gives K near 1."""
    x = np.empty(1200)
    x[0] = 0.3
    for i in range(1, len(x)):
        x[i] = 4 * x[i - 1] * (1 - x[i - 1])
    assert zero_one_test(x) > 0.8
    assert classify(x, np.roll(x, 1))["kind"] == "chaotic"


def test_bifurcation_command_tells_the_period_from_commensurability(capsys):
    """f_base = 112 Hz = f_vc / 2: periodic at the base period; 60 Hz (f_vc / f_base = 56 / 15): period 15;
    100 Hz (56 / 25): period 25. Named with the test and the assumptions. Catches: a tolerance that calls the
    small VC modulation 'period 1', or a section sampled at the wrong period."""
    from rotor_core.cli import main

    rc = main(
        ["bifurcation", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "60,100,112", "--duration", "3"]
        + ["--workers", "1", "--no-progress", "--json"]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["n_points"] == 3 and "0-1 test" in d["meta"]["test"]
    assert d["assumptions"]["ring_model"] == "hysteretic" and d["assumptions"]["imperfection_m"] == 1e-8
    by_f = {round(p["f_base_hz"]): p for p in d["rows"]}
    assert (by_f[112]["kind"], by_f[112]["period"]) == ("periodic", 1)
    assert (by_f[60]["kind"], by_f[60]["period"]) == ("periodic", 15)
    assert (by_f[100]["kind"], by_f[100]["period"]) == ("periodic", 25)
    assert len(by_f[60]["poincare_x_m"]) >= 150


@pytest.mark.parametrize(
    "argv",
    [
        ["bifurcation", "--f-base", "10,20"],  # no amplitude
        ["bifurcation", "--f-base", "0,20", "--amplitude", "2e-4"],
        ["bifurcation", "--f-base", "a,b", "--amplitude", "2e-4"],
        ["bifurcation", "--f-base", "10:300:100000", "--amplitude", "2e-4"],
        ["bifurcation", "--f-base", "10", "--amplitude", "2e-4", "--out", "/no/such/x.json"],
    ],
)
def test_bifurcation_bad_input_exits_2(argv, capsys):
    from rotor_core.cli import main

    assert main(argv) == 2 and capsys.readouterr().err.startswith("error: ")


def test_a_near_commensurate_quasi_periodic_section_is_not_called_periodic():
    """A section sampled once per base period of motion modulated at f_vc = 224 Hz: at f_base = 100 Hz the ratio is
    56/25 and the section repeats every 25 samples (period 25); at 100.002 Hz it drifts by about 0.7 % of its own
    spread every 25 samples, but only by 4e-5 of the orbit's size, which a tolerance against the orbit took for a
    repeat. The tolerance is the section's spread."""
    k = np.arange(400)
    for f_base, periodic in ((100.0, True), (100.002, False)):
        phase = 2 * np.pi * 224.0 * k / f_base
        px, py = 1e-4 * (1 + 0.01 * np.cos(phase)), 1e-6 * np.sin(phase)
        out = classify(px, py, scale=2e-4)  # the orbit: 0.2 mm p-p
        assert (out["kind"] == "periodic") == periodic, (f_base, out)
        if periodic:
            assert out["period"] == 25
