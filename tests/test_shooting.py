"""The monodromy matrix along the integrated orbit (rotor_core.frequency.shooting): the common period in closed
form, and its verdicts against a long Newmark run and against Hill's method where both are settled.

Model cases: 4200 rpm, A = 0.2 mm along y, Rayleigh 1%, B_N from the bearing geometry (the presets' defaults),
the harmonic balance at its default orders."""

from __future__ import annotations

import pytest

from rotor_core import RotorParams
from rotor_core.frequency import HarmonicBalance, hill_stability
from rotor_core.frequency.check import newmark_from
from rotor_core.frequency.shooting import common_period, monodromy_stability


@pytest.mark.parametrize(
    "freqs, period",
    [
        ((80.0, 224.0), 1 / 16),  # gcd 16 Hz
        ((112.0, 224.0), 1 / 112),
        ((100.0, 224.0), 1 / 4),
        ((70.0, 224.0, 35.0), 1 / 7),
        ((150.0, 224.0), None),  # gcd 2 Hz: 0.5 s, beyond the default 0.25 s
        ((100.0 + 1e-4 * 2**0.5, 224.0), None),  # not rational with a small denominator
        ((0.0, 224.0), None),
        # a rational ratio of irrational frequencies (B_N 3.2 at 1234.5678 rpm): periodic, T = 5 / f_rot
        ((3.2 * 1234.5678 / 60, 1234.5678 / 60), 5 * 60 / 1234.5678),
    ],
)
def test_the_common_period_is_one_over_the_frequencies_greatest_common_divisor(freqs, period):
    got = common_period(freqs)
    assert got == (None if period is None else pytest.approx(period, rel=1e-12))


def test_a_longer_allowed_period_is_found():
    assert common_period((150.0, 224.0), max_period_s=1.0) == pytest.approx(0.5, rel=1e-12)


def _solution(preset: str, f_base: float):
    p = RotorParams.preset(preset, speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=f_base)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    return sol


def test_the_cost_estimate_counts_the_monodromy_of_each_periodic_point():
    """The paper's machine at 4200 rpm (f_vc = 224 Hz, time step 1 / 44800 s) over integer f_base 50-150 Hz: the
    response is periodic with T = 1 / gcd(f_base, 224) s, so a monodromy is run where that gcd is at least 4
    (T <= 0.25 s), 4 * 44800 / gcd steps (each integrator step split in four), and the default's step cap
    (48,000) keeps them all; Hill's stability alone runs none and its estimate is the curve's alone. Catches an
    estimate that prices those points like any other (7.6 s where they take minutes)."""
    from math import gcd

    from rotor_core.studies.frc import FrcSpec

    p = RotorParams.preset("paper", speed_rpm=4200.0, base_amplitude_m=2e-4)
    spec = FrcSpec(start=50.0, stop=150.0, n=101)
    expected = [4 * 44800 // gcd(f, 224) if gcd(f, 224) >= 4 else 0 for f in range(50, 151)]
    assert spec.monodromy_steps(p) == expected and sum(1 for s in expected if s) == 35
    hill = FrcSpec(start=50.0, stop=150.0, n=101, stability="hill")
    assert spec.estimated_s(69, p) > 20 * hill.estimated_s(69, p)
    # a longer period allowed: 150 Hz (T = 0.5 s, 89,600 steps) with the monodromy alone, not under the default's cap
    longer = dict(start=150.0, stop=150.0, n=1, monodromy_period_s=0.5)
    assert FrcSpec(**longer, stability="monodromy").monodromy_steps(p) == [89600]
    assert FrcSpec(**longer).monodromy_steps(p) == [0]


def test_monodromy_finds_the_passive_ring_stable_where_a_long_newmark_run_stays_on_the_orbit():
    """The passive ring at f_base = f_vc / 2 = 112 Hz (period 8.9 ms): every multiplier inside the unit circle,
    settled in the step (the half-step product within 1 1/s), and a 2 s Newmark run from the steady state stays on
    it (its deviation ends below 5 % of the p-p and never grows). The tangent taken along the harmonic-balance
    orbit instead, whose truncated harmonics ring where balls hit, gave +4.3 1/s here (docs/model.md)."""
    sol = _solution("passive", 112.0)
    m = monodromy_stability(sol)
    assert m["method"] == "monodromy" and m["period_s"] == pytest.approx(1 / 112, rel=1e-12)
    assert m["stable"] and m["growth_rate_1_s"] < -2.0, m
    assert abs(m["growth_rate_1_s"] - m["growth_rate_half_steps_1_s"]) < 1.0
    assert m["orbit_closure"] < 0.01
    run = newmark_from(sol, duration_s=2.0)
    assert run["bounded"] and run["growth_rate_1_s"] is None and run["final_deviation_ratio"] < 0.05, run


def test_monodromy_and_hill_agree_on_the_skew_rings_growth_at_80_hz():
    """The paper's skew ring at 80 Hz (period 62.5 ms): Hill's method in frequency (truncated in harmonics, its
    modes below a cutoff) and the monodromy matrix in time (no truncation in either) give the leading growth
    within 5 % (31.4 and 31.0 1/s when written). A coupling of the wrong sign, the tangent about zero instead of
    its torus mean, or the cage angle off would part them."""
    sol = _solution("paper", 80.0)
    h = hill_stability(sol)
    m = monodromy_stability(sol)
    assert not h["stable"] and m["stable"] is False
    assert m["growth_rate_1_s"] == pytest.approx(h["growth_rate_1_s"], rel=0.05), (m, h["growth_rate_1_s"])
    assert abs(m["growth_rate_1_s"] - m["growth_rate_half_steps_1_s"]) < 0.05 * m["growth_rate_1_s"]


def test_a_point_without_a_short_common_period_gets_no_verdict_and_says_why():
    sol = _solution("paper", 150.0)
    m = monodromy_stability(sol)
    assert m["stable"] is None and "no common period up to 0.25 s" in m["reason"] and "f_base 150 Hz" in m["reason"]
    assert "theirs is 0.5 s" in m["reason"]  # 150 and 224 Hz: gcd 2 Hz


def test_the_longest_monodromy_period_reaches_each_verdict_that_takes_one():
    """f_base = 147 Hz with f_vc = 224 Hz: T = 1/7 s. Allowed 0.1 s, neither the monodromy alone nor the default
    (Hill's then) takes a monodromy, and both say the point's own period; no monodromy is run, so this is cheap."""
    from rotor_core.frequency.continuation import Curve, CurvePoint, curve_rows, stability

    sol = _solution("paper", 147.0)
    alone = stability(sol, "monodromy", monodromy_period_s=0.1)
    assert alone["stable"] is None and "no common period up to 0.1 s" in alone["reason"]
    assert "theirs is 0.1429 s" in alone["reason"]
    default = stability(sol, "hill+monodromy", monodromy_period_s=0.1)
    assert default["method"] == "hill" and "theirs is 0.1429 s" in default["monodromy"]["reason"]
    curve = Curve("f_base", points=[CurvePoint(147.0, sol, 0.0, 0)])
    (row,) = curve_rows(curve, sol.params(), None, 1, stability_method="monodromy", monodromy_period_s=0.1)
    assert row["stable"] is None and "no common period up to 0.1 s" in row["verdict_by"]


def test_at_f_base_half_f_vc_the_default_verdict_is_the_orbit_s_own_not_the_torus_s():
    """The skew ring at f_base = f_vc / 2 = 112 Hz: k = (2, -1) has k . f = 0, so the torus is a family of
    periodic orbits that differ in the phase between base motion and ball pass, and Hill's method on the torus
    (which treats the frequencies as independent) gives 18.9 1/s at 118.7 Hz, where the perturbed time runs grow
    at 35.0 1/s at 112.5 Hz. The default stability (hill+monodromy) takes the monodromy along the orbit the
    runs follow: within 15 % of them, the torus's figure kept beside it. Catches the torus's Hill used as the
    verdict at such a point."""
    from rotor_core.frequency.check import perturbed_growth
    from rotor_core.frequency.continuation import stability

    sol = _solution("paper", 112.0)
    st = stability(sol, "hill+monodromy")
    run = perturbed_growth(sol, duration_s=1.0, amplitude_m=1e-9, seed=0)
    assert st["method"] == "monodromy" and not st["stable"] and st["agrees"]
    assert run["growth_rate_1_s"] > 10.0 and run["freq_hz"] == pytest.approx(112.0, rel=0.02)
    assert st["growth_rate_1_s"] == pytest.approx(run["growth_rate_1_s"], rel=0.15)
    assert st["hill"]["growth_rate_1_s"] < 0.7 * run["growth_rate_1_s"]  # the torus's exponent is another one


def test_the_monodromy_reports_the_ring_s_relaxation_apart_from_the_oscillatory_margin():
    """The passive (hysteretic) ring at A = 0.5 mm, f_base = f_vc / 2 = 112 Hz: the largest multipliers are the
    ring's internal relaxation (a real exponent, -9.93 1/s, several rings alike), which hid the oscillatory
    modes' margin. It is reported apart, at the rate Hill's method gives its relaxation pole, and the margin is
    the leading oscillatory multiplier's, within 10 % of Hill's oscillatory one (-34 1/s). Catches the margin
    read off every multiplier (-9.93) and a relaxation test that takes oscillatory multipliers too."""
    p = RotorParams.preset("passive", speed_rpm=4200.0, base_amplitude_m=5e-4, base_frequency_hz=112.0)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    m = monodromy_stability(sol)
    h = hill_stability(sol)
    assert m["stable"] and h["stable"] and h["relaxation"] is not None
    assert m["relaxation"]["growth_rate_1_s"] == pytest.approx(h["relaxation"]["growth_rate_1_s"], abs=0.1)
    assert m["growth_rate_1_s"] < m["relaxation"]["growth_rate_1_s"] - 10.0
    assert m["growth_rate_1_s"] == pytest.approx(h["growth_rate_1_s"], rel=0.1)


@pytest.mark.parametrize("preset, f_base", [("paper", 80.0), ("passive", 112.0)])
def test_the_lyapunov_exponent_of_a_periodic_orbit_is_its_monodromy_s_leading_exponent(preset, f_base):
    """At a periodic point (the skew ring at 80 Hz, growing at about 31 1/s; the passive ring at 112 Hz,
    decaying) the orbit's leading Lyapunov exponent, carried on four random directions with QR every chunk
    (``lyapunov_stability``, up to 1 s), is the monodromy's leading ln|rho| / T: the same sign and within 15 % (or
    2 1/s). Two ways to the same tangent, one a product over a period, the other an average over the run: a
    renormalisation left out of the sum, a QR in modal instead of physical coordinates (complex directions), or
    the directions' alignment counted in the mean would part them."""
    from rotor_core.frequency.shooting import lyapunov_stability

    sol = _solution(preset, f_base)
    m = monodromy_stability(sol)
    ly = lyapunov_stability(sol, duration_s=1.0)
    assert ly["method"] == "lyapunov" and ly["stable"] == m["stable"], (ly, m)
    # a growing orbit's own run leaves it (its truncation error grows too: the 80 Hz one within 0.4 s), and the
    # tangent is carried only while it stays
    assert ly["departed_at_s"] is None if m["stable"] else ly["departed_at_s"] < 1.0
    assert ly["duration_s"] == pytest.approx(1.0) if m["stable"] else ly["duration_s"] > 0.1
    assert abs(ly["growth_rate_1_s"] - m["growth_rate_1_s"]) <= max(2.0, 0.15 * abs(m["growth_rate_1_s"])), (ly, m)
    assert ly["settled"] and len(ly["exponents_1_s"]) == 4
