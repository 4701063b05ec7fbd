"""Multi-frequency harmonic balance (rotor_core.frequency): the lattice, the exact linear condensation against the
closed-form frequency response, the clearance/Hertz case against time integration, stability against Newmark
runs started from the solution, continuation through folds, and the frc command.

Operating point everywhere: 4200 rpm, A = 0.2 mm along y, imperfection as the preset's (the harmonic balance
has none), Rayleigh 1% unless set."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from rotor_core import RotorParams
from rotor_core.elements.cubic_spring import CubicSpring
from rotor_core.elements.protocol import LinkSet
from rotor_core.frequency import HarmonicBalance, Lattice
from rotor_core.frequency.continuation import continuation, sweep

OP = dict(speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4)


def with_springs(p: RotorParams, k1: float, k3: float, order: int = 4) -> HarmonicBalance:
    """The model with its bearings replaced by springs g = -(k1 u + k3 u^3) on the same link coordinates."""
    hb = HarmonicBalance(p, order=order)
    coords = [c for lk in hb.system.links.links for c in lk.coordinates()]
    spring = CubicSpring([a for a, _ in coords], [b for _, b in coords], k1, k3)
    return HarmonicBalance(p, order=order, system=dataclasses.replace(hb.system, links=LinkSet([spring])))


def test_lattice_projection_inverts_the_basis_and_counts_combination_tones():
    lat = Lattice(2, 5)
    assert lat.n_harmonics == 1 + (2 * 5 * 5 + 2 * 5) // 2  # half of the |k|_1 <= 5 diamond, plus the mean
    np.testing.assert_allclose(lat.projection() @ lat.basis(), np.eye(lat.n_coefficients), atol=1e-12)
    f = lat.frequencies([100.0, 224.0])
    assert 24.0 in np.abs(f) and 76.0 in np.abs(f) and 124.0 in np.abs(f)  # the paper's Table 1 tones


@pytest.mark.parametrize("preset", ["paper", "passive", "viscous"])
def test_linear_links_give_the_closed_form_frequency_response(preset):
    """With linear links (g = -k u) the condensed harmonic balance must give X = (D(w) + k S^T S)^-1 F at every
    harmonic, for the skew ring's non-symmetric stiffness and the hysteretic ring's massless nodes too. A sign
    error in the link force, a wrong complex convention or a projection scaled wrongly fails this."""
    p = RotorParams.preset(preset, **OP)
    k1 = 2e8
    hb = with_springs(p, k1, 0.0)
    lin = hb.linear_parts()
    sol = hb.solve(lin, guess=np.zeros(hb.n_u * hb.lattice.n_coefficients))
    assert sol.converged
    s = hb.system
    S = s.selection
    X = sol.dof_harmonics()
    loads = hb._loads(hb.base_hz(), p.base_amplitude_m, p.omega_rad_s)
    for h, w in enumerate(lin.omegas):
        D = s.stiffness + k1 * S.T @ S - w * w * s.mass + 1j * w * (s.damping + p.omega_rad_s * s.gyroscopic)
        exact = np.linalg.solve(D, loads[h])
        scale = max(np.max(np.abs(exact)), 1e-30)
        assert np.max(np.abs(X[h] - exact)) <= 1e-9 * scale + 1e-18, (h, hb.lattice.ks[h])
    # the response at f_base is the large one; at the mean, the static sag on the springs
    assert np.max(np.abs(X[hb.lattice.ks.tolist().index([1, 0])])) > 1e-5


def test_clearance_case_matches_time_integration():
    """The Hertzian bearings with clearance and VC, the hysteretic ring, at f_base = 100 Hz, the default orders
    (f_base 16, f_vc 4): the midspan p-p in y and the 100 Hz line within 1% of the Newmark run's settled steady
    state; two more orders in each frequency move the p-p by < 0.5%."""
    from rotor_core import Simulation
    from rotor_core.analysis import steady_state

    p = RotorParams.preset("passive", **OP)
    hb = HarmonicBalance(p)
    assert hb.orders == {"f_base": 16, "f_vc": 4}
    sol = hb.solve(hb.linear_parts())
    hb2 = HarmonicBalance(p, orders={"f_base": 18, "f_vc": 6})
    sol2 = hb2.solve(hb2.linear_parts())
    assert sol.converged and sol2.converged and sol.residual < 1e-9
    r = Simulation(p).run(duration_s=1.0)
    st = steady_state(r)
    assert st.settled
    pp, pp2 = sol.pp()[1], sol2.pp()[1]
    assert pp == pytest.approx(st.pp_y_m, rel=0.01)
    assert abs(pp2 - pp) / pp < 0.005
    tones = sol.tones()
    line = next(t for t in tones if t["k"] == {"f_base": 1, "f_vc": 0})
    assert line["freq_hz"] == pytest.approx(100.0) and line["relation"] == "f_base"
    assert line["amplitude_y_m"] == pytest.approx(st.spectrum.line("y", 100.0), rel=0.01)
    # labelled as the time-domain table labels them: |100 - 224| = 124 Hz is 'f_vc - f_base'
    side = next(t for t in tones if t["k"] == {"f_base": 1, "f_vc": -1})
    assert side["freq_hz"] == pytest.approx(124.0) and side["relation"] == "f_vc - f_base" and side["order"] == 2


def test_jacobian_from_the_tangent_spectrum_is_the_derivative():
    """The Jacobian read from the tangent's Fourier coefficients at k_p -+ k_q equals central differences of the
    link forces' harmonics, on a lattice with different orders per frequency (a swapped sum and difference, a
    lost factor 1/2 on the mean's row or a sign on the sine rows fails this)."""
    p = RotorParams.preset("passive", **OP)
    hb = HarmonicBalance(p, orders={"f_base": 5, "f_vc": 2})
    sol = hb.solve(hb.linear_parts())
    _, J = hb.link_forces(sol.c)
    rng = np.random.default_rng(1)
    for j in rng.choice(len(sol.c), 12, replace=False):
        h = 1e-9
        e = np.zeros(len(sol.c))
        e[j] = h
        fd = (hb.link_forces(sol.c + e, False)[0] - hb.link_forces(sol.c - e, False)[0]) / (2 * h)
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(J)))


def test_lattice_with_orders_per_frequency():
    """sum_j |k_j| / H_j <= 1: (4, 0), (2, 1) and (0, 2) are in for orders (4, 2), (3, 1) is not; the grid is 16
    by 16 and the projection inverts the basis on it; the FFT spectrum of cos(k . theta) is 1/2 at +-k."""
    lat = Lattice(2, (4, 2))
    ks = {tuple(k) for k in lat.ks}
    assert {(4, 0), (2, 1), (2, -1), (0, 2), (1, -1)} <= ks and (3, 1) not in ks and (0, -2) not in ks
    assert lat.shape == (16, 16)
    np.testing.assert_allclose(lat.projection() @ lat.basis(), np.eye(lat.n_coefficients), atol=1e-12)
    h = lat.ks.tolist().index([2, 1])
    F = lat.spectrum(lat.basis()[:, h])
    assert F[lat.index(np.array([2, 1]))] == pytest.approx(0.5)
    assert F[lat.index(np.array([-2, -1]))] == pytest.approx(0.5)
    assert np.sum(np.abs(F)) == pytest.approx(1.0)


def duffing(m=1.0, k=1e6, zeta=0.01, k3=2.7e10, A=1e-4) -> tuple[HarmonicBalance, dict]:
    """A mass on a spring and damper to a foundation that moves A sin(w t), with a hardening cubic spring:
    m x'' + c x' + k x + k3 x^3 = k y + c y' (a support element and a cubic link, no rotor)."""
    from rotor_core.assembly import CoupledSystem, DofMap
    from rotor_core.elements.support import Support
    from rotor_core.excitation import BaseExcitation, SpeedProfile

    c = 2 * zeta * np.sqrt(k * m)
    sup = Support(m, np.array([k, k]), np.array([c, c]), side="left")
    dofs = DofMap(sup.bodies())
    M, C, G, K, _ = dofs.scatter(sup.blocks())
    link = CubicSpring(["support_left.y"], [None], 0.0, k3)
    p = RotorParams.preset("passive", base_amplitude_m=A, base_frequency_hz=120.0, base_direction="y")
    system = CoupledSystem(
        dofs,
        M,
        C,
        G,
        K,
        np.zeros(2),
        dofs.selection(link.coordinates()),
        LinkSet([link]),
        [sup],
        BaseExcitation(A, 120.0, "y"),
        SpeedProfile(p.omega_rad_s),
        0.0,
        0,
    )
    return HarmonicBalance(p, order=5, system=system), dict(m=m, k=k, c=c, k3=k3, A=A)


def test_continuation_goes_round_the_duffing_folds_on_its_backbone():
    """A hardening Duffing oscillator under base excitation: the curve bends over, the arclength continuation
    walks back between its two folds, the resonance peak sits on the backbone w^2 = w0^2 + 3/4 (k3/m) a^2 at
    the amplitude energy balance gives, a = F0 / (c w) with F0 = A sqrt(k^2 + (c w)^2), and sweeping up and
    down lands on different branches between the folds (the jump)."""
    hb, d = duffing()
    curve = continuation(hb, "f_base", 120.0, 260.0, max_step=1 / 80, max_points=800)
    assert not curve.stopped and len(curve.folds) == 2
    values = np.array([pt.value for pt in curve.points])
    assert np.any(np.diff(values) < 0) and values[-1] >= 260.0 - 1e-9
    h1 = hb.lattice.ks.tolist().index([1, 0])
    amp = np.array([abs(pt.solution.link_harmonics()[h1, 0]) for pt in curve.points])
    i = int(np.argmax(amp))
    w, a = 2 * np.pi * values[i], amp[i]
    backbone = np.sqrt(d["k"] / d["m"] + 0.75 * d["k3"] / d["m"] * a**2)
    assert w == pytest.approx(backbone, rel=0.005)
    assert a == pytest.approx(d["A"] * np.hypot(d["k"], d["c"] * w) / (d["c"] * w), rel=0.02)
    upper, lower = max(f["value"] for f in curve.folds), min(f["value"] for f in curve.folds)
    assert upper == pytest.approx(values[i], rel=0.005) and lower < upper
    mid = 0.5 * (upper + lower)
    up = sweep(hb, "f_base", np.linspace(120.0, mid, 60)).points[-1].solution
    down = sweep(hb, "f_base", np.linspace(260.0, mid, 80)).points[-1].solution
    a_up, a_down = abs(up.link_harmonics()[h1, 0]), abs(down.link_harmonics()[h1, 0])
    assert a_up > 2 * a_down  # the upper branch from below, the lower from above


def test_frc_command_prints_the_curve(capsys):
    from rotor_core.cli import main

    rc = main(["frc", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "95:105:3", "--json", "--no-progress"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    meta = out["meta"]  # the study engine's frc result
    assert out["n_points"] == 3 and meta["harmonics"]["frequencies"] == ["f_base", "f_vc"]
    pt = out["rows"][1]
    assert set(pt) >= {"f_base_hz", "pp_x_m", "pp_y_m", "amplitude_ratio", "transmissibility", "stable"}
    assert pt["transmissibility"] == pytest.approx(pt["pp_y_m"] / 4e-4)
    assert out["assumptions"]["ring_model"] == "hysteretic" and meta["folds"] == []


def test_frc_at_one_value_is_the_curve_s_point_there(capsys):
    """--f-base F alone: the one operating point's state and verdict, the same as the curve's point at F (the
    branch is unique there, so continuing from neighbours or starting at F finds one solution)."""
    from rotor_core.cli import main

    argv = ["frc", "--preset", "passive", "--amplitude", "2e-4", "--json", "--no-progress", "--f-base"]
    assert main(argv + ["100"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(argv + ["95:105:3"]) == 0
    curve = json.loads(capsys.readouterr().out)
    assert one["n_points"] == 1 and one["rows"][0]["f_base_hz"] == 100.0
    point, same = one["rows"][0], curve["rows"][1]
    for k in ("pp_x_m", "pp_y_m"):
        assert point[k] == pytest.approx(same[k], rel=1e-5)  # Newton's tolerance: measured 2e-6 apart
    assert point["stable"] == same["stable"]


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--f-base", "ten"], "--f-base: expected A, A:B"),
        (["--f-base", "0"], "need 0 < A <= "),
        (["--f-base", "100", "--arclength"], "arclength: needs a range"),
        (["--f-base", "300:10"], "need 0 < A < B"),
        (["--f-base", "10:300:1"], "N=1"),
        (["--f-base", "10:nan"], "need 0 < A < B"),
        (["--f-base", "10:300", "--harmonics", "0"], "--harmonics"),
        (["--f-base", "10:300", "--amplitude", "0"], "--amplitude: must be > 0"),
        (["--speed-rpm", "100:2000", "--amplitude", "0"], "--unbalance"),
        (["--speed-rpm", "fast", "--f-base", "10:300"], "--speed-rpm: expected a number"),
        (["--speed-rpm", "1000:2000", "--f-base", "10:300"], "exactly one range"),
        ([], "exactly one range"),
        (["--f-base", "10:300", "--harmonics", "f_bse=4"], "frequencies are f_base"),
        (["--f-base", "10:300", "--harmonics", "f_base=x"], "--harmonics: expected"),
        (["--f-base", "10:300", "--check", "-1"], "--check"),
        (["--f-base", "10:300", "--node", "99"], "--node"),
    ],
)
def test_frc_bad_input_is_refused_in_one_line(argv, words, capsys):
    from rotor_core.cli import main

    base = ["frc", "--preset", "passive"] + ([] if "--amplitude" in argv else ["--amplitude", "2e-4"])
    assert main(base + argv) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and "\n" not in err


def test_frc_over_speed_with_unbalance_and_its_newmark_checks(capsys):
    """--speed-rpm A:B with unbalance and a fixed foundation: the torus of f_vc and f_rot, the vertical p-p
    growing with speed below the first critical (the unbalance force goes as speed squared), and the Newmark
    checks agreeing with Hill's verdict."""
    from rotor_core.cli import main

    argv = ["frc", "--preset", "passive", "--amplitude", "0", "--unbalance", "1e-5", "--speed-rpm", "3000:4200:3"]
    rc = main(argv + ["--check", "2", "--json", "--no-progress"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    meta, rows = out["meta"], out["rows"]
    assert meta["harmonics"]["frequencies"] == ["f_vc", "f_rot"] and meta["variable"] == "speed_rpm"
    assert [pt["speed_rpm"] for pt in rows] == [3000.0, 3600.0, 4200.0]
    assert all(pt["converged"] and pt["stable"] for pt in rows)
    pp_y = [pt["pp_y_m"] for pt in rows]
    assert pp_y[0] < pp_y[1] < pp_y[2]
    assert len(meta["checks"]) == 2 and all(c["agrees"] for c in meta["checks"])
    assert all(pt["amplitude_ratio"] is None or not np.isfinite(pt["amplitude_ratio"]) for pt in rows)


def test_a_check_that_disagrees_with_the_verdict_is_said_so(capsys):
    """Passive ring, unbalance 1e-5 kg m, 1900 rpm: Hill at its default orders (f_vc 1, f_rot 2) calls the point
    stable, while the twin Newmark runs from its state grow (about 12 1/s at 100 Hz; the converged ladder gives
    +13.2 1/s, README). With Hill's verdict alone (``--stability hill``) and ``--no-lyapunov``, the check's line and
    the lines after the checks say that the two disagree and that the verdict's truncation was not raised; the JSON
    carries both."""
    from rotor_core.cli import main

    argv = ["frc", "--preset", "passive", "--amplitude", "0", "--unbalance", "1e-5", "--speed-rpm", "1900:2100:3"]
    argv += ["--stability", "hill", "--no-lyapunov"]
    assert main(argv + ["--check", "1", "--json", "--no-progress"]) == 0
    (check,) = json.loads(capsys.readouterr().out)["meta"]["checks"]
    assert check["value"] == 1900.0 and check["stable"] and check["newmark_growth_rate_1_s"] > 5.0
    assert check["agrees"] is False and check["truncation_converged"] is None and check["lyapunov"] is None
    assert main(argv + ["--check", "1", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "THE CHECK DISAGREES with the verdict" in text
    assert "1 of 1 checks disagree with the verdict: at 1900 the verdict's truncation was not raised" in text


def test_a_check_that_contradicts_hill_makes_the_orbit_s_lyapunov_exponent_the_verdict(capsys):
    """The same point with Lyapunov exponents allowed (the default): the runs' growth contradicts Hill's
    "stable", so the orbit's leading Lyapunov exponent (the linearisation carried along the integrated orbit,
    ``shooting.lyapunov_stability``) becomes the point's verdict: unstable, within 15 % of the runs' rate, with
    Hill's stated beside it (the other sign). The runs only call for it: its rate is its own. Catches a
    contradiction left standing and a Lyapunov exponent that misses the growth."""
    from rotor_core.cli import main

    argv = ["frc", "--preset", "passive", "--amplitude", "0", "--unbalance", "1e-5", "--speed-rpm", "1900:2100:3"]
    argv += ["--stability", "hill", "--check", "1", "--json", "--no-progress"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    (check,) = out["meta"]["checks"]
    row = next(r for r in out["rows"] if r["speed_rpm"] == check["value"])
    assert check["value"] == 1900.0 and check["lyapunov"] is not None and check["agrees"] is True
    assert row["verdict_method"] == check["verdict_method"] == "lyapunov" and row["stable"] is False
    assert row["growth_rate_1_s"] == pytest.approx(check["newmark_growth_rate_1_s"], rel=0.15)
    assert "Hill beside it: stable" in row["verdict_by"] and "THE OTHER SIGN" in row["verdict_by"]
    assert check["lyapunov"]["settled"] and check["lyapunov"]["duration_s"] > 1.0


def test_the_default_verdict_at_a_periodic_point_is_the_monodromy_s_and_agrees_with_the_check(capsys):
    """The same point with the default stability (hill+monodromy): B_N = 3.2 makes f_vc = 16/5 f_rot, so the
    response is periodic (T = 5 / f_rot = 158 ms at 1900 rpm) and the verdict is the monodromy matrix's,
    unstable, within 15 % of the twin runs' rate; Hill's torus verdict is stated beside it with its other sign.
    Catches a default back to Hill alone and a monodromy that misses the growth."""
    from rotor_core.cli import main

    argv = ["frc", "--preset", "passive", "--amplitude", "0", "--unbalance", "1e-5", "--speed-rpm", "1900:2000:2"]
    assert main(argv + ["--check", "1", "--json", "--no-progress"]) == 0

    def not_json(word):  # NaN, Infinity: Python's extensions, which JavaScript's JSON.parse refuses
        raise AssertionError(f"{word} in the JSON")

    out = json.loads(capsys.readouterr().out, parse_constant=not_json)
    row, (check,) = out["rows"][0], out["meta"]["checks"]
    assert row["speed_rpm"] == check["value"] == 1900.0
    assert row["least_stable_mode_hz"] is None  # a multiplier claims no frequency: null, not NaN
    assert row["verdict_method"] == check["verdict_method"] == "monodromy"
    assert out["rows"][1]["verdict_method"] in ("monodromy", "hill")
    assert row["verdict_by"].startswith("monodromy over T = 157.9 ms") and not row["stable"], row["verdict_by"]
    assert "Hill on the torus beside it: stable" in row["verdict_by"] and "(THE OTHER SIGN)" in row["verdict_by"]
    assert check["agrees"] and check["newmark_growth_rate_1_s"] > 5.0
    assert row["growth_rate_1_s"] == pytest.approx(check["newmark_growth_rate_1_s"], rel=0.15)
    assert main(argv + ["--check", "0", "--no-progress"]) == 0
    assert f"UNSTABLE ({row['growth_rate_1_s']:.3g} 1/s) by monodromy" in capsys.readouterr().out


def test_the_report_overlays_harmonic_balance_on_the_time_simulations(tmp_path):
    """reproduce's Figs. 11 and 14 carry the harmonic-balance curves (per ring and amplitude or f_base) and say,
    computed, how far they lie from the bounded time simulations."""
    from rotor_core.report import studies_report
    from rotor_core.report.sections import frc_agreement
    from rotor_core.studies.paper import run_studies

    out = run_studies(quick=True, workers=2, only=["fig14", "frc"])
    curves = [c for c in out["frc"] if c["figure"] == "fig14"]
    assert {c["ring_model"] for c in curves} == {"skew", "hysteretic"}
    assert all(r["converged"] for c in curves for r in c["rows"])
    text = frc_agreement(out["fig14"], out["frc"], "fig14", "base_amplitude_m", "base_frequency_hz")
    assert "hysteretic ring: harmonic balance within" in text
    html = open(studies_report(out, str(tmp_path))["html"]).read()
    assert "harmonic balance, stable" in html


def test_fig13_orbits_carry_the_harmonic_balance_orbit_at_the_same_instants():
    """A Fig. 12-13 case (hysteretic ring, f_base 10 Hz, A = 0.4 mm) run with harmonic_balance=True carries the
    harmonic-balance orbit at the time simulation's own instants: on top of it to 1% of its p-p in y (both start
    with every torus angle at 0), stable by Hill's method, and drawn in the case's orbit plot; the section's text
    states the p-p agreement it computed."""
    from bokeh.models import Div, GlyphRenderer

    from rotor_core.report.figures import case_orbit
    from rotor_core.report.sections import orbit_grid_section
    from rotor_core.studies.paper import run_trace_case

    overrides = dict(base_amplitude_m=4e-4, base_frequency_hz=10.0)
    case = run_trace_case(
        dict(key="A 0.4", preset="passive", overrides=overrides, duration_s=0.3, harmonic_balance=True)
    )
    assert case["status"] == "ok" and case["hb_converged"] and case["hb_stable"]
    y, hb_y = np.asarray(case["y"]), np.asarray(case["hb_y"])
    assert np.max(np.abs(hb_y - y)) < 0.01 * np.ptp(y)
    assert case["hb_pp_y_m"] == pytest.approx(case["pp_y_m"], rel=0.01)
    fig = case_orbit(case)
    assert len([r for r in fig.renderers if isinstance(r, GlyphRenderer)]) >= 2
    section = orbit_grid_section("Figs. 12-13", "fig12_13", [dict(case, ring_model="hysteretic")])
    text = " ".join(d.text for d in section.select({"type": Div}))
    assert "harmonic balance (black) p-p y within" in text


def test_the_rotor_branch_folds_twice_in_amplitude_at_60_hz():
    """The hysteretic ring at f_base = 60 Hz (between the 57.5 and 71 Hz modes): along A the branch turns back
    and forward again (an S between 0.018 and 0.023 mm), which natural continuation cannot pass and pseudo-
    arclength does; past the folds the response keeps growing with A. (A cold start at 60 Hz, A = 0.2 mm, takes
    this path: continuation.solve_from_rest.)"""
    p = RotorParams.preset("passive", speed_rpm=4200.0, base_amplitude_m=1e-5, base_frequency_hz=60.0)
    curve = continuation(HarmonicBalance(p), "amplitude", 1e-5, 3e-5, max_step=1 / 30)
    assert not curve.stopped and curve.points[-1].value >= 3e-5
    folds = sorted(f["value"] for f in curve.folds)
    assert len(folds) >= 2 and 1.6e-5 < folds[0] < folds[-1] < 2.5e-5
    pp = [pt.solution.pp()[1] for pt in curve.points]
    assert pp[-1] > pp[0] and all(b >= a * 0.98 for a, b in zip(pp, pp[1:]))  # p-p grows along the path


def test_pp_is_the_maximum_over_the_torus_not_over_a_grid():
    """At 239 Hz the midspan x motion is rich in f_base harmonics: its p-p over a torus grid 8 times finer than
    the AFT's is 0.4% above the twice-finer grid's alone, and the polished p-p is at least the fine grid's (no
    sample can exceed the true extreme) and within 0.1% of it. (The case was chosen in the paper's damping
    frame, inertial: there the coarse grid misses most; in the foundation frame by 0.03%.)"""
    p = RotorParams.preset(
        "passive", speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=238.9, rotor_damping_frame="inertial"
    )
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    j = p.middle_node
    Z = sol.dof_harmonics(hb.system.dofs.indices([f"shaft[{j}].x", f"shaft[{j}].y"]))
    coefs = hb._real_vector(Z).reshape(2, -1).T
    axes = [2 * np.pi * np.arange(8 * n) / (8 * n) for n in hb.lattice.shape]
    fine = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    grid_pp = np.ptp(hb.lattice.basis(fine) @ coefs, axis=0)
    coarse_pp = np.ptp(hb.fine_basis() @ coefs, axis=0)
    pp = np.array(sol.pp())
    assert np.all(pp >= grid_pp * (1 - 1e-12)) and np.all(pp <= grid_pp * 1.001)
    assert coarse_pp[0] < grid_pp[0] * 0.999  # the grid alone would have been low


def test_a_coarse_grid_without_folds_reports_no_jump():
    """The passive ring, 0.2 mm, f_base 40-90 Hz on a 10 Hz grid: the secant prediction misses by more than half
    the solution's size at some steps, but refining each with smaller steps follows the branch without a jump:
    the curve says the grid is coarse there and reports no jump (it reported four before the refinement)."""
    p = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=40.0)
    curve = sweep(HarmonicBalance(p), "f_base", np.linspace(40.0, 90.0, 6))
    assert all(pt.solution.converged for pt in curve.points)
    assert not [f for f in curve.folds if f.get("jump")] and curve.coarse
