"""Closed forms that pin the model's physics, each chosen to fail on one wrong model (named in its docstring).

`scripts/mutation_check.py` applies those wrong models to a copy of the code and checks this suite fails on
each. Every test that depends on an assumption the paper leaves open sets it explicitly.
"""

import numpy as np
import pytest

from rotor_core import RotorParams, Simulation, build_system, shaft_modes
from rotor_core.analysis import amplitude_spectrum, combination_table, spectral_peaks
from rotor_core.elements import rings_from_params
from rotor_core.elements.shaft import shaft_from_params


def test_rigid_tube_mass_and_rotary_inertia_closed_form():
    """The consistent mass reproduces rigid motion exactly: translation gives rho A L, a rigid tilt about
    midspan gives rho A L^3 / 12 + rho I L (translation of the sections plus their own rotary inertia).
    Catches: rotary inertia dropped (-1.2% here), a wrong mass density or element length."""
    p = RotorParams.preset("paper")
    sh = shaft_from_params(p)
    z = sh.node_z_m - p.length_m / 2
    translate = np.zeros(sh.n_dof)
    translate[0::4] = 1.0
    tilt = np.zeros(sh.n_dof)
    tilt[0::4] = z  # x = z psi
    tilt[3::4] = 1.0  # psi
    rho_a = p.density_kg_m3 * sh.section.area_m2
    rho_i = p.density_kg_m3 * sh.section.second_moment_m4
    assert translate @ sh.mass @ translate == pytest.approx(rho_a * p.length_m, rel=1e-12)
    assert tilt @ sh.mass @ tilt == pytest.approx(rho_a * p.length_m**3 / 12 + rho_i * p.length_m, rel=1e-10)
    assert tilt @ sh.stiffness @ tilt == pytest.approx(0.0, abs=1e-6)  # rigid motion stores no energy


def test_gyroscopic_split_of_a_rigid_rotor_on_isotropic_springs():
    """A rigid rotor (polar inertia Ip, transverse Id about its centre) on springs k at both ends, spinning at
    Omega: its conical modes solve Id w^2 -+ Ip Omega w - k L^2 / 2 = 0 (forward +, backward -). The shaft is
    made nearly rigid (E at its upper bound) and the springs soft, so bending adds < 1e-3.
    Catches: a gyroscopic matrix doubled, halved or of the wrong sign (forward and backward swap)."""
    k, rpm = 2e5, 12000.0
    p = RotorParams.preset("paper", youngs_modulus_pa=1e12, n_elements=10)
    m = shaft_modes(p, end_stiffness=k, speed_rpm=rpm)
    sh = shaft_from_params(p)
    mass = sh.mass_kg
    r1, r2, length = p.inner_radius_m, p.outer_radius_m, p.length_m
    ip = mass * (r1**2 + r2**2) / 2
    i_d = mass * (r1**2 + r2**2) / 4 + mass * length**2 / 12
    omega = rpm * 2 * np.pi / 60
    k_theta = k * length**2 / 2
    fwd = (ip * omega + np.sqrt((ip * omega) ** 2 + 4 * i_d * k_theta)) / (2 * i_d) / (2 * np.pi)
    bwd = (-ip * omega + np.sqrt((ip * omega) ** 2 + 4 * i_d * k_theta)) / (2 * i_d) / (2 * np.pi)
    got = {
        w: [f for f, ww in zip(m.frequencies_hz, m.whirl) if ww == w and 1.0 < f < 2 * fwd]
        for w in ("forward", "backward")
    }
    assert min(got["forward"], key=lambda f: abs(f - fwd)) == pytest.approx(fwd, rel=1e-3)
    assert min(got["backward"], key=lambda f: abs(f - bwd)) == pytest.approx(bwd, rel=1e-3)
    assert fwd / bwd > 1.15  # a split of 21%: a gyroscopic term off by 10% would move it far beyond 1e-3


def test_base_motion_reaches_the_support_through_spring_and_damper():
    """The support on its foundation spring k and damper c, shaken by y_s = A sin(w t), with the ring made so
    soft (100 N/m, gravity off) that the rotor barely loads it: an SDOF whose transmissibility is
    sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2)). At 1000 Hz with c = 1e5 N s/m, c w = 1.26 k: without the
    c y_s' part of the forcing the amplitude would be 38% low. Catches: c y_s' dropped, k y_s dropped, the
    base load on the wrong DOFs."""
    k, c, m, f = 5e8, 1e5, 10.0, 1000.0
    p = RotorParams.preset(
        "passive",
        ring_stiffness=1e2,
        gravity_m_s2=0.0,
        support_stiffness_y=k,
        support_damping_y=c,
        support_mass_kg=m,
        base_amplitude_m=1e-6,
        base_frequency_hz=f,
        speed_rpm=0.0,
    )
    sim = Simulation(p, record=["support_left.y", "support_right.y"])
    sim.advance_time(0.02)  # zeta = 0.7: the transient is gone after a few periods
    c_out = sim.advance_time(0.02)
    w = 2 * np.pi * f
    exact = 1e-6 * np.sqrt((k**2 + (c * w) ** 2) / ((k - m * w**2) ** 2 + (c * w) ** 2))
    for j in range(2):
        assert 0.5 * np.ptp(c_out.values[:, j]) == pytest.approx(exact, rel=5e-3)


@pytest.mark.parametrize("model", ["skew", "viscous"])
def test_ring_work_per_cycle_against_closed_forms(model):
    """Energy a ring takes out of a motion u(t) of amplitude r at w over one cycle, D = integral of F . du:
    skew (eq. 10): +2 pi k1 eta r^2 for forward whirl, -2 pi k1 eta r^2 for backward (it feeds it), 0 for a
    straight line; viscous c = eta k1 / w_ref: 2 pi c w r^2 for a circle, pi c w r^2 for a line. Built from the
    parameters as the model builds its rings. Catches: the skew sign flipped, the loss factor halved, the
    viscous ring's reference frequency or damping wrong."""
    eta, k1, f_ref, r = 0.12, 1.5e6, 75.0, 1e-5
    p = RotorParams.preset("paper", ring_model=model, loss_factor=eta, ring_stiffness=k1, ring_reference_hz=f_ref)
    ring = rings_from_params(p)[0]
    K, C = ring.stiffness_matrix(), ring.damping_matrix()
    w = 2 * np.pi * 60.0
    t = np.linspace(0, 2 * np.pi / w, 20001)
    motions = {
        "forward": (np.cos(w * t), np.sin(w * t)),
        "backward": (np.cos(w * t), -np.sin(w * t)),
        "line": (np.cos(w * t), 0 * t),
    }
    c_eq = eta * k1 / (2 * np.pi * f_ref)
    expected = {
        "skew": {"forward": 2 * np.pi * k1 * eta * r**2, "backward": -2 * np.pi * k1 * eta * r**2, "line": 0.0},
        "viscous": {
            "forward": 2 * np.pi * c_eq * w * r**2,
            "backward": 2 * np.pi * c_eq * w * r**2,
            "line": np.pi * c_eq * w * r**2,
        },
    }[model]
    for name, (ux, uy) in motions.items():
        u = r * np.vstack([ux, uy])
        du = np.gradient(u, t, axis=1)
        force = K @ u + C @ du
        work = np.trapezoid(np.sum(force * du, axis=0), t)
        assert work == pytest.approx(expected[name], rel=1e-6, abs=1e-9 * abs(expected["forward"]))


def test_bearing_damper_acts_between_shaft_end_and_outer_ring(paper):
    """A unit velocity of the left shaft end alone pulls its outer ring with -c (c = 300 N s/m): the damper of
    eqs. 5-6 sits between those two DOFs, and nothing else damps that pair. Catches: bearing damping off or on
    the wrong DOFs."""
    s = build_system(paper)
    d = s.dofs
    v = np.zeros(s.n_dof)
    v[d.shaft(0, "x")] = 1.0
    force = s.damping @ v
    assert force[d.body("left", "outer_ring", "x")] == pytest.approx(-paper.bearing_damping, rel=1e-12)
    assert force[d.body("left", "outer_ring", "y")] == 0.0 and force[d.body("left", "support", "x")] == 0.0


def test_vc_tone_at_300_rpm_within_half_a_percent():
    """Paper Fig. 6 (passive ring, Rayleigh xi = 1%): at 300 rpm the ball-pass tone sits at B_N f_rot = 16 Hz.
    A 4 s record (0.25 Hz bins, peak refined by a parabola) resolves it to 0.5%. Catches: the cage speed off
    by 3% (the tone would move 0.48 Hz)."""
    p = RotorParams.preset("passive", speed_rpm=300.0, rayleigh_xi1=0.01, rayleigh_xi2=0.01)
    r = Simulation(p).run(duration_s=4.0, discard_s=2.0)
    assert not r.diverged
    f, a = amplitude_spectrum(r.t, r.orbit()[0])
    f_vc = p.b_n_used * 5.0
    tone = min(spectral_peaks(f, a), key=lambda pk: abs(pk["freq_hz"] - f_vc))
    assert tone["freq_hz"] == pytest.approx(f_vc, rel=5e-3)


def test_tone_labels_with_incommensurate_frequencies():
    """f_base = 97.3 Hz against f_vc = 224 Hz share no small common divisor, so a tone is explained only by its
    own combination: the true combinations are labelled exactly, tones at unrelated frequencies are left
    unexplained (a labeller that explained everything would fail here)."""
    f_base, f_vc = 97.3, 224.0
    truth = {(1, 0): 2e-6, (0, 1): 3e-6, (-2, 1): 5e-7, (-1, 1): 8e-7, (3, -1): 4e-7}
    strays = [41.7, 263.9]
    t = np.arange(0, 2.0, 1 / 8000)
    x = sum(a * np.sin(2 * np.pi * (m * f_base + n * f_vc) * t) for (m, n), a in truth.items())
    x = x + sum(6e-7 * np.sin(2 * np.pi * fs * t) for fs in strays)
    f, a = amplitude_spectrum(t, x)
    rows = combination_table({"x": spectral_peaks(f, a, rel_height=0.02)}, f_base, f_vc, None, tol_hz=0.5)
    labelled = {(r["m"], r["n"]) for r in rows if r["relation"]}
    assert labelled == set(truth)
    for fs in strays:
        row = min(rows, key=lambda r: abs(r["freq_hz"] - fs))
        assert row["relation"] is None


@pytest.mark.parametrize("sigma", [5.0, 12.5, 40.0])
def test_growth_rate_of_a_growing_tone_is_recovered(sigma):
    from rotor_core.analysis import growth_rate

    t = np.arange(0, 0.8, 2e-5)  # the second half must grow by 3x or more to count (5/s: 7x)
    x = 1e-7 * np.exp(sigma * t) * np.sin(2 * np.pi * 71 * t) - 3e-5
    assert growth_rate(t, x) == pytest.approx(sigma, rel=0.02)
    assert growth_rate(t, 1e-6 * np.sin(2 * np.pi * 71 * t)) is None  # bounded: no growth to report


def test_growth_is_fitted_on_the_exponential_phase_not_on_the_floor_before_it():
    """A forced tone (20 um at 37 Hz) with a mode growing out of it at sigma from t = 1.4 s: the rate is the
    mode's, fitted from where the growth passed the floor. A fit of the record's second half (1-2 s) mixed the
    floor in and reported about half the rate."""
    from rotor_core.analysis.growth import growth_fit

    t = np.arange(0, 2.0, 2e-5)
    for sigma in (15.0, 30.0):
        x = 2e-5 * np.sin(2 * np.pi * 37 * t) + 1e-5 * np.exp(sigma * (t - 1.4)) * np.sin(2 * np.pi * 123 * t)
        fit = growth_fit(t, x)
        assert fit.rate_1_s == pytest.approx(sigma, rel=0.05)
        assert 1.3 < fit.from_s < 1.6 and fit.to_s > 1.9 and fit.saturation is None


@pytest.mark.parametrize("sigma", [10.0, 25.0])
def test_a_growth_that_levels_off_reports_its_rate_and_its_saturation_level_apart(sigma):
    """Logistic growth a' = sigma a (1 - a / a_sat) from 10 nm to a_sat = 0.1 mm: the exponential phase's rate
    (the logistic's log slope is sigma (1 - a / a_sat), so a fit reaching towards the knee reads a few % low) and
    the level it settled at. A fit over the flat saturated tail found no growth at all."""
    from rotor_core.analysis.growth import growth_fit

    t = np.arange(0, 2.0, 2e-5)
    a0, a_sat = 1e-8, 1e-4
    e = np.exp(sigma * t)
    x = a0 * e / (1 + a0 * (e - 1) / a_sat) * np.sin(2 * np.pi * 123 * t)
    fit = growth_fit(t, x)
    assert fit.rate_1_s == pytest.approx(sigma, rel=0.1)
    assert fit.saturation == pytest.approx(a_sat, rel=0.05)
    assert fit.to_s < np.log(a_sat / a0) / sigma  # the phase ends before the envelope reaches a_sat / 2


def test_unstable_run_reports_its_growth_and_the_mode_that_predicts_it(capsys):
    """The paper's skew ring at f_base = 80 Hz, A = 0.2 mm, Rayleigh xi = 1% (stated): the run grows at the
    rate of the closed-clearance backward mode near 71 Hz (linear prediction Re(lambda) ~ 11.8 1/s), within 25%,
    and at a frequency near that mode's. Catches: a growth reported from the wrong mode, a fit of the bounded
    forcing instead of the growth."""
    from rotor_core.cli import main

    rc = main(
        [
            "simulate",
            "--f-base",
            "80",
            "--amplitude",
            "2e-4",
            "--duration",
            "0.5",
            "--set",
            "rayleigh_xi1=0.01",
            "--set",
            "rayleigh_xi2=0.01",
            "--json",
        ]
    )
    import json

    d = json.loads(capsys.readouterr().out)
    assert rc == 3 and d["diverged"] and d["rayleigh_xi"] == [0.01, 0.01]
    mode = d["predicted_growth_mode"]
    assert mode["whirl"] == "backward" and abs(mode["freq_hz"] - 71.1) < 1.0
    assert d["growth_rate_1_s"] == pytest.approx(d["predicted_growth_rate_1_s"], rel=0.25)
    assert abs(d["growth_frequency_hz"] - mode["freq_hz"]) < 10.0


def test_a_growth_out_of_the_forced_response_is_fitted_where_it_grows(capsys):
    """The paper's skew ring at f_base = 100 Hz, A = 0.2 mm, Rayleigh xi = 2% (stated; issue 19): the run sits
    on its forced response for about 1.3 s before the closed-clearance backward mode near 122 Hz (linear
    prediction about 21 1/s) grows out of it. The growth is fitted on that phase, within 25 % of the
    prediction; a fit of the record's second half reported 5.3 1/s."""
    import json

    from rotor_core.cli import main

    rc = main(
        ["simulate", "--f-base", "100", "--amplitude", "2e-4", "--set", "rayleigh_xi1=0.02"]
        + ["--set", "rayleigh_xi2=0.02", "--json"]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 3 and d["diverged"]
    mode = d["predicted_growth_mode"]
    assert mode["whirl"] == "backward" and abs(mode["freq_hz"] - 122.1) < 2.0
    assert d["growth_rate_1_s"] == pytest.approx(d["predicted_growth_rate_1_s"], rel=0.25)
    phase = d["growth_phase"]
    assert phase["from_s"] > 1.0 and phase["factor"] > 10 and phase["saturation"] is None


def test_critical_rayleigh_ratio_is_the_stability_boundary():
    """modes' critical_rayleigh_xi: just below it a closed-clearance mode grows, just above none does."""
    from rotor_core.modal import closed_clearance_modes, critical_rayleigh_xi

    p = RotorParams.preset("paper")
    xi = critical_rayleigh_xi(p, tol=1e-5)
    assert 0.01 < xi < 0.1
    below = RotorParams.preset("paper", rayleigh_xi1=xi - 2e-4, rayleigh_xi2=xi - 2e-4)
    above = RotorParams.preset("paper", rayleigh_xi1=xi + 2e-4, rayleigh_xi2=xi + 2e-4)
    assert not closed_clearance_modes(below)[0].stable and closed_clearance_modes(above)[0].stable
    assert critical_rayleigh_xi(RotorParams.preset("passive")) == 0.0  # a passive ring needs no rotor damping


def _skew(f_base, xi, **kw):
    """The paper's model at f_base, A = 0.2 mm, 4200 rpm, Rayleigh xi1 = xi2 = xi (stated)."""
    from rotor_core import Simulation

    p = RotorParams.preset(
        "paper", base_frequency_hz=f_base, base_amplitude_m=2e-4, rayleigh_xi1=xi, rayleigh_xi2=xi, **kw
    )
    rec = ["shaft[0].x", "shaft[0].y", "outer_ring_left.x", "outer_ring_left.y", "shaft[10].x", "shaft[10].y"]
    return p, Simulation(p, record=rec).run(duration_s=0.5)


def test_an_unstable_verdict_rests_on_the_growth_not_on_the_seed():
    """80 Hz, Rayleigh 1 %: ten times the deliberate imperfection leaves the growth rate (the physics) within
    10 % and can move the time to the bound by at most ln(10) / rate (here the forcing itself seeds the mode);
    the run stops when a bearing's relative displacement passes divergence_clearances clearances, not at a
    bound on some DOF. Catches: a verdict that depends on the seed, divergence judged on another quantity."""
    from rotor_core.analysis import steady_state

    p1, r1 = _skew(80.0, 0.01, imperfection_m=1e-8)
    _, r10 = _skew(80.0, 0.01, imperfection_m=1e-7)
    g1, g10 = steady_state(r1).growth_rate_1_s, steady_state(r10).growth_rate_1_s
    assert r1.diverged and r10.diverged and g1 == pytest.approx(g10, rel=0.1)
    assert 0.0 <= r1.diverged_at_s - r10.diverged_at_s <= np.log(10) / g1
    rel = np.hypot(r1.values[-1, 0] - r1.values[-1, 2], r1.values[-1, 1] - r1.values[-1, 3])
    bound = p1.divergence_clearances * p1.clearance_m
    assert bound < rel < 1.5 * bound  # stopped on the step that crossed it (per axis: up to sqrt 2)
    assert "10 clearances" in r1.divergence_reason


def test_exact_symmetry_hides_the_backward_conical_instability_the_imperfection_reveals():
    """100 Hz, Rayleigh 2 %: started exactly symmetric (imperfection 0) the antisymmetric backward conical mode
    is never excited and the run stays bounded; with the default 10 nm tilt it grows at that mode's frequency
    (the closed-clearance backward mode near 122 Hz). Catches: the imperfection not applied, or applied
    symmetrically (which cannot seed a conical mode)."""
    from rotor_core.analysis import steady_state

    _, exact = _skew(100.0, 0.02, imperfection_m=0.0)
    p, seeded = _skew(100.0, 0.02)
    assert p.imperfection_m == 1e-8  # the default
    assert not exact.diverged and seeded.diverged
    from rotor_core.modal import modal_summary

    mode = modal_summary(p).predicted_growth(steady_state(seeded).growth_frequency_hz)
    assert mode["whirl"] == "backward" and abs(steady_state(seeded).growth_frequency_hz - mode["freq_hz"]) < 5.0


def test_imperfection_is_a_rigid_antisymmetric_tilt():
    """The seed: +imperfection at the left shaft end, -imperfection at the right, linear between (no bending),
    with the matching slope; nothing else moves."""
    from rotor_core import Simulation

    p = RotorParams.preset("passive", imperfection_m=1e-8)
    sim = Simulation(p, record="all")
    d = sim.system.dofs
    dx = sim.x - sim.static.displacement
    x = dx[d.shaft_indices("x")]
    assert x[0] == pytest.approx(1e-8, rel=1e-12) and x[-1] == pytest.approx(-1e-8, rel=1e-12)
    assert np.allclose(np.diff(x, 2), 0.0, atol=1e-22)
    assert np.allclose(dx[d.shaft_indices("psi")], -2e-8 / p.length_m, rtol=1e-12)
    others = np.setdiff1d(np.arange(len(d)), np.concatenate([d.shaft_indices("x"), d.shaft_indices("psi")]))
    assert not dx[others].any()


def _shock_offset_um(frame: str) -> float:
    """The midspan's mean y relative to the foundation over 0.35-0.4 s after a 5 g, 5 ms half-sine shock,
    minus the shock-free run's, on the viscous preset (Rayleigh 1 %/1 %, a = 22.6 1/s) in damping frame
    ``frame``. After the pulse the foundation moves on at 0.156 m/s."""
    from rotor_core.base_motion import shock_motion

    p = RotorParams.preset("viscous", rayleigh_xi1=0.01, rayleigh_xi2=0.01, rotor_damping_frame=frame)
    system = build_system(p)
    dt = Simulation(p, record="node", system=system).dt
    rel = []
    for peak in (5 * 9.80665, 1e-12):
        motion = shock_motion("half-sine", peak, 0.005, 0.6, dt)
        chunk = Simulation(p, record="node", system=system, base_motion=motion).advance(int(round(0.4 / dt)))
        late = chunk.t > 0.35
        rel.append(chunk.values[late, 1] - motion.displacement(chunk.t[late])[:, 1])
    return 1e6 * float(np.mean(rel[0] - rel[1]))


def test_a_base_shock_leaves_no_offset_with_rotor_damping_in_the_foundation_frame():
    """A foundation that moves on at constant velocity after a shock is a moving inertial frame: every force in
    the model (springs, dampers between bodies, the rotor's damping) must vanish when the rotor rides along at
    rest relative to it, so the midspan returns to its static position relative to the supports. With the
    rotor's mass-proportional damping on absolute velocity (the paper's form) it drags the shaft by
    a M v_b and the midspan stays off by about a M v_b / k (18 µm here). Catches: the rotor's foundation gains
    missing from a sampled motion's table (the inertial form silently used)."""
    assert abs(_shock_offset_um("foundation")) < 1.0
    assert _shock_offset_um("inertial") < -10.0


def test_rotor_damping_foundation_load_totals_alpha_times_the_rotor_mass():
    """In the foundation frame the load a base velocity puts on the rotor is a M_r e_axis u_b': summed over one
    axis's translational DOFs it is a times the rotor's mass (shaft, inner rings, disks), and nothing on the
    other axis; in the inertial frame there is none. Catches: the wrong axis, disks or rings left out, the
    stiffness part added (K_r e = 0), the frame ignored."""
    from rotor_core.elements import Shaft

    for frame in ("foundation", "inertial"):
        system = build_system(RotorParams.preset("viscous", rotor_damping_frame=frame))
        rotor = system.of_type(Shaft)[0]
        alpha = system.rayleigh["alpha"]
        for axis, comp in enumerate("xy"):
            rows = [g for g in rotor.base_gains() if g[1] == axis]
            on_axis = sum(c for dof, _, k, c in rows if dof.endswith("." + comp))
            expected = alpha * rotor.mass_kg if frame == "foundation" else 0.0
            assert on_axis == pytest.approx(expected, rel=1e-12)
            assert all(k == 0.0 for _, _, k, _ in rows)
            assert not any(dof.endswith("." + "xy"[1 - axis]) for dof, *_ in rows)


def test_quasi_static_base_transmission_lags_by_inertia_alone_in_the_foundation_frame():
    """Far below the first mode the rotor rides on its foundation: the linearised transfer H(f) from base
    displacement to the midspan tends to 1, and what is left, H - 1, is driven by inertia (a w^2 term) when
    all damping acts on relative velocity, but by the rotor's damping dragging against inertial space (an
    i w a M term, dominant at low w) in the paper's form. So |H - 1| grows 4x per doubling of f in the
    foundation frame and 2x in the inertial one. Catches: the foundation gains missing from the linear
    transfer (the harmonic balance and the random-response prediction read the same gains)."""
    from rotor_core.frequency.base_transfer import base_transfer

    for frame, ratio in (("foundation", 4.0), ("inertial", 2.0)):
        system = build_system(RotorParams.preset("viscous", rotor_damping_frame=frame, speed_rpm=0.0))
        mid = system.dofs.indices([system.dofs.shaft_name(10, "y")])
        H = base_transfer(system, np.array([0.25, 0.5]), mid, axis=1)[:, 0]
        assert abs(H[1] - 1) / abs(H[0] - 1) == pytest.approx(ratio, rel=0.02)


def test_the_ring_stiffness_printed_is_the_one_the_static_sag_and_a_forced_ring_show():
    """Issue 37 item 5: a hysteretic ring given k1 sags more than a viscous one of the same k1 (its k1 is the
    storage stiffness at reference_hz; to a steady load it is softer). The static stiffness `statics` and `modes`
    print (cli.machine.ring_stiffnesses, from each ring's own matrices) must predict the sags the full static
    solution gives: the same load goes through either ring (the rotor is symmetric and the bearings share it as a
    statically determinate pair), so sag_hysteretic / sag_viscous = k_static_viscous / k_static_hysteretic. Catches
    a printed stiffness that is the file's k1 and not what the assembled chain does (the hysteretic one would
    read 1.5e6, the sag ratio says 1.45). The dynamic figure is held to the viscous closed form k1 + i w c_eq."""
    from rotor_core.cli.machine import ring_stiffnesses
    from rotor_core.statics import static_equilibrium, static_report

    sag, printed = {}, {}
    for law in ("viscous", "hysteretic"):
        p = RotorParams.preset("paper")
        p.param.update(ring_model=law, loss_factor=0.12, ring_reference_hz=75.0)
        system = build_system(p)
        out = static_report(system, static_equilibrium(system))
        sag[law] = out["ring_y_m"][0] - out["support_y_m"][0]  # outer ring - support [m]
        printed[law] = ring_stiffnesses(p, system)[0]
    ratio = sag["hysteretic"] / sag["viscous"]
    assert ratio == pytest.approx(printed["viscous"]["static_n_m"] / printed["hysteretic"]["static_n_m"], rel=1e-9)
    assert 1.3 < ratio < 1.6  # the chain's relaxed stiffness, 0.69 k1 at eta 0.12
    p = RotorParams.preset("paper")
    at = {a["freq_hz"]: a for a in printed["viscous"]["at"]}
    k1, c_eq = p.ring_stiffness, 0.12 * p.ring_stiffness / (2 * np.pi * 75.0)
    f = p.f_rot_hz
    assert at[f]["storage_n_m"] == pytest.approx(k1, rel=1e-12)
    assert at[f]["loss_factor"] == pytest.approx(2 * np.pi * f * c_eq / k1, rel=1e-12)
    hyst = {a["freq_hz"]: a for a in printed["hysteretic"]["at"]}
    assert hyst[75.0]["storage_n_m"] == pytest.approx(p.ring_stiffness, rel=1e-3)  # k1 where the file states it
    assert hyst[75.0]["loss_factor"] == pytest.approx(0.12, rel=0.01)
