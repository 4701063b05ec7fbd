"""The coupled model: statics, modes, and simulations against the physics they must show."""

import numpy as np
import pytest

from rotor_core import RotorParams, Simulation, build_system, coupled_modes, static_equilibrium
from rotor_core.analysis import amplitude_spectrum, spectral_peaks
from rotor_core.modal import closed_clearance_modes

# The rotor's Rayleigh damping is not in the paper; tests whose verdict rests on it state it (1% at both modes).
XI_1PCT = dict(rayleigh_xi1=0.01, rayleigh_xi2=0.01)


def test_static_equilibrium_balances_forces(paper):
    s = build_system(paper)
    st = static_equilibrium(s)
    X = st.displacement
    weight = -s.gravity_load.sum()
    d = s.dofs
    # what the foundation springs carry equals everything's weight
    reaction = sum(sup.stiffness[1] * X[d.body(sup.side, "support", "y")] for sup in s.supports)
    assert -reaction == pytest.approx(weight, rel=1e-9)
    # the rotor's weight goes through the bearings, half each (symmetric shaft)
    rotor_weight = (s.shaft.mass_kg + 2 * paper.inner_ring_mass_kg) * paper.gravity_m_s2
    assert st.bearing_forces[:, 1] == pytest.approx([rotor_weight / 2] * 2, rel=1e-8)
    assert np.allclose(st.bearing_forces[:, 0], 0.0, atol=1e-6 * rotor_weight)
    # the shaft has sagged through the clearance into Hertzian contact
    rel = s.selection @ X
    assert rel[1] < -paper.clearance_m and rel[3] < -paper.clearance_m
    delta = -rel[1] - paper.clearance_m
    assert paper.contact_stiffness * delta**1.5 == pytest.approx(rotor_weight / 2, rel=1e-6)  # one ball at 270 deg
    # residual of the full nonlinear equations
    assert st.residual_n < 1e-6


def test_static_equilibrium_without_gravity_is_zero():
    p = RotorParams.preset("paper", gravity_m_s2=0.0)
    st = static_equilibrium(build_system(p))
    assert np.all(np.abs(st.displacement) < 1e-12)


def test_coupled_modes_and_skew_ring_instability(paper):
    """Rayleigh xi = 1% (stated: at 3% the closed-clearance backward modes are damped enough to be stable)."""
    m = coupled_modes(paper)
    assert m.stable
    flexible = m.frequencies_hz[m.frequencies_hz > 1]
    # the isolation modes: the rotor on its rings, well below the shaft's own 230 Hz pinned-pinned mode
    assert 40 < flexible[0] < 100 and 60 < flexible[1] < 100
    cc, k_b = closed_clearance_modes(paper)
    assert k_b > 1e7
    assert not cc.stable
    assert all(cc.whirl[i] == "backward" for i in cc.unstable_modes())
    # the passive ring and the skew ring without loss are stable in the same linearisation
    for q in (
        RotorParams.preset("paper", ring_model="viscous", **XI_1PCT),
        RotorParams.preset("paper", loss_factor=0.0, **XI_1PCT),
    ):
        assert closed_clearance_modes(q)[0].stable


@pytest.mark.parametrize("preset", ["paper", "geometric"])
def test_vc_tone_at_300_rpm_follows_b_n(preset):
    """Paper Fig. 6: at 300 rpm the X response is periodic with the ball-pass (VC) tone and its harmonics."""
    p = RotorParams.preset(preset, speed_rpm=300.0)
    r = Simulation(p).run(duration_s=2.0, discard_s=2.0)
    assert not r.diverged
    f, a = amplitude_spectrum(r.t, r.orbit()[0])
    peaks = spectral_peaks(f, a)
    f_vc = p.b_n_used * 5.0
    top = max(peaks, key=lambda pk: pk["amplitude"])
    ratio = top["freq_hz"] / f_vc
    assert round(ratio) >= 1 and abs(ratio - round(ratio)) * f_vc < 0.75  # the largest tone: f_vc or a harmonic
    assert any(abs(pk["freq_hz"] - f_vc) < 0.75 for pk in peaks)


def test_auto_discard_earns_a_settled_window():
    p = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=100.0)
    r = Simulation(p).run(duration_s=0.5)
    assert r.settled and r.settle_change < 0.01 and r.discard_s >= 0.5
    # running far longer changes nothing: the response had settled
    later = Simulation(p).run(duration_s=0.5, discard_s=r.discard_s + 2.0)
    for k in (0, 1):
        assert np.ptp(later.values[:, k]) == pytest.approx(np.ptp(r.values[:, k]), rel=0.01)


def test_wandering_response_is_not_called_settled():
    """The paper's skew ring at 300 rpm: the shaft keeps wandering in the clearance, window to window by a few
    per cent (the passive ring settles to an exactly periodic orbit). It must be reported as such."""
    p = RotorParams.preset("paper", speed_rpm=300.0, **XI_1PCT)
    r = Simulation(p).run(duration_s=1.0, max_discard_s=4.0)
    assert not r.diverged
    assert r.settled == (r.settle_change <= 0.01)
    assert r.settle_change > 0.01
    q = Simulation(RotorParams.preset("passive", speed_rpm=300.0, **XI_1PCT)).run(duration_s=1.0, max_discard_s=4.0)
    assert q.settled and q.settle_change < 1e-3


def test_chunked_run_equals_one_run(paper):
    p = RotorParams.preset("paper", base_amplitude_m=1e-4, base_frequency_hz=30.0, ring_model="viscous")
    a, b = Simulation(p), Simulation(p)
    one = a.advance(6000)
    parts = [b.advance(k) for k in (1, 999, 2500, 2500)]
    np.testing.assert_array_equal(np.concatenate([c.values for c in parts]), one.values)
    np.testing.assert_array_equal(a.x, b.x)


def test_base_excitation_below_isolation_moves_rotor_with_foundation():
    p = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=10.0)
    r = Simulation(p).run(duration_s=1.0)
    assert r.settled
    pp_y = r.pp(f"shaft[{r.node}].y")
    # well below the ~70 Hz isolation mode the rotor follows the foundation: transmissibility ~ 1
    assert pp_y / (2 * 2e-4) == pytest.approx(1.0, abs=0.05)
    assert r.pp(f"shaft[{r.node}].x") < 0.02 * pp_y


def test_paper_skew_ring_diverges_cleanly_and_passive_ring_does_not():
    p = RotorParams.preset("paper", base_amplitude_m=2e-4, base_frequency_hz=80.0, **XI_1PCT)
    r = Simulation(p).run(duration_s=0.5)
    assert r.diverged and not r.settled
    assert 0 < r.diverged_at_s < 3.0
    assert "backward" in r.divergence_reason and "viscous" in r.divergence_reason
    q = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=80.0, **XI_1PCT)
    rq = Simulation(q).run(duration_s=0.5)
    assert not rq.diverged and rq.settled
    assert rq.pp(f"shaft[{rq.node}].y") < 5e-3


def test_a_model_already_past_its_bounds_at_rest_is_refused_not_run():
    """The numerical guard below the static sag (73 um), or a divergence bound below the static bearing
    displacement (24.3 um = 1.2 clearances), would 'diverge' on the first step: refused, with the numbers."""
    from rotor_core.params import ModelError

    with pytest.raises(ModelError, match="numerical guard"):
        Simulation(RotorParams.preset("paper", divergence_limit_m=5e-5))
    with pytest.raises(ModelError, match=r"24.3\d* um, past the divergence bound of 1 clearances"):
        Simulation(RotorParams.preset("paper", divergence_clearances=1.0))


def test_recording_is_decimated_and_memory_bounded(paper):
    sim = Simulation(paper, record_every=10)
    c = sim.advance(10000)
    assert c.values.shape == (1000, 2)
    assert np.allclose(np.diff(c.t), 10 * sim.dt)


def test_result_roundtrip(tmp_path, paper):
    r = Simulation(paper, record="all").run(duration_s=0.05, discard_s=0.0)
    path = tmp_path / "run.npz"
    r.save(path)
    back = type(r).load(path)
    np.testing.assert_array_equal(back.values, r.values)
    assert back.dof_names == r.dof_names and back.params == r.params and back.settled == r.settled
    assert len(back.dof_names) == 4 * (paper.n_elements + 1) + 8


def test_unbalance_response_grows_with_speed_below_resonance():
    amps = []
    for rpm in (1200.0, 2400.0):
        p = RotorParams.preset("passive", speed_rpm=rpm, unbalance_kgm=1e-5)
        r = Simulation(p).run(duration_s=1.0)
        assert r.settled
        f, a = amplitude_spectrum(r.t, r.orbit()[1])
        amps.append(a[np.argmin(np.abs(f - rpm / 60))])
    # well below the first critical speed the 1X line (in Y, where the loaded bearings act linear) grows at
    # least like omega^2 (x4 here) times the rising dynamic amplification
    assert amps[1] / amps[0] > 4.0


def test_time_domain_resonance_matches_linearised_mode():
    """Small base excitation (linear regime) of the passive machine at rest: the transmissibility peaks at the
    linearised Y isolation mode, with the height a single mode of that damping ratio gives."""
    from rotor_core.sweep import run_sweep

    freqs = [float(f) for f in np.arange(66.0, 76.0, 1.0)]
    res = run_sweep(
        {"base_frequency_hz": freqs},
        preset="passive",
        fixed={"base_amplitude_m": 1e-7, "speed_rpm": 0.0},
        duration_s=0.5,
        workers=1,
        reference=False,
    )
    trans = res.columns["transmissibility_y"]
    f_peak = freqs[int(np.argmax(trans))]
    m = coupled_modes(RotorParams.preset("passive"), 0.0)
    k = int(np.argmin(np.abs(m.frequencies_hz - f_peak)))
    assert abs(m.frequencies_hz[k] - f_peak) <= 1.0
    zeta = m.damping_ratios[k]
    assert np.max(trans) == pytest.approx(np.sqrt(1 + 4 * zeta**2) / (2 * zeta), rel=0.15)


@pytest.mark.parametrize("preset", ["paper", "passive"])
def test_static_equilibrium_is_centred_and_left_right_symmetric(preset):
    """Each shaft end sits centred on its outer ring in X (the direction one loaded ball leaves free) and the
    state is the mirror image of itself about midspan, to 1e-12 m: no verdict may rest on where round-off left
    the shaft in its clearance."""
    p = RotorParams.preset(preset)
    s = build_system(p)
    X = static_equilibrium(s).displacement
    r = s.selection @ X
    assert abs(r[0]) < 1e-12 and abs(r[2]) < 1e-12
    d = s.dofs
    for comp in ("x", "y"):
        v = X[d.shaft_indices(comp)]
        np.testing.assert_allclose(v, v[::-1], rtol=0, atol=1e-12)
    for comp in ("x", "y"):
        for kind in ("outer_ring", "support"):
            assert X[d.body("left", kind, comp)] == pytest.approx(X[d.body("right", kind, comp)], abs=1e-12)
