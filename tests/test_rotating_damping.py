"""Rotating (internal) damping (issue 37 item 2): damping that spins with the shaft, seen from the fixed frame.

The reference is the Jeffcott rotor with rotating damping c_r and stationary damping c_s (Genta, *Dynamics of
Rotating Systems*, 2005, ch. 4): in z = x + i y, ``m z'' + (c_s + c_r) z' + (k - i Omega c_r) z = 0``, stable
below ``Omega = w_n (1 + c_s / c_r)`` and unstable above; on synchronous forward whirl the rotating damper does
no work, so the unbalance response is the one of the stationary damping alone. Every expected figure below is
computed from E, I, L, m and the stated coefficients, not from the model's matrices.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from rotor_core.assembly import build_model_system
from rotor_core.elements.rotating import rotation_generator
from rotor_core.elements.shaft import element_matrices, hollow_section
from rotor_core.modal import modes_at
from rotor_core.model.files import load_model
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from tests.rotors import disk_on_shaft

E, D, L, MASS = 2.0e11, 0.012, 0.6, 10.0  # the Jeffcott rotor: a 10 kg disk at mid-span of a 12 mm, 0.6 m shaft
K_SHAFT = 48 * E * (np.pi * D**4 / 64) / L**3  # [N/m] at mid-span, pinned ends
W_N = np.sqrt(K_SHAFT / MASS)  # [rad/s], 10.70 Hz
ALPHA = 6.7  # [1/s] mass-proportional (stationary) damping: c_s = ALPHA m
BETA_R = 1.5e-3  # [s] rotating damping C_r = BETA_R K_e: c_r = BETA_R k at the disk
ONSET_RPM = W_N * (1 + ALPHA * MASS / (BETA_R * K_SHAFT)) * 60 / (2 * np.pi)  # 1276.4 rpm


def jeffcott_text(beta_r=BETA_R, alpha=ALPHA) -> str:
    return disk_on_shaft(
        youngs_modulus_pa=E,
        length_m=L,
        diameter_m=D,
        disk_kg=MASS,
        section_extra=f"rotating_beta_s = {beta_r!r}",
        tail=f'[damping]\nkind = "rayleigh"\nalpha_1_s = {alpha!r}',
        name="rotating-jeffcott",
    )


def _jeffcott(tmp_path, beta_r=BETA_R, alpha=ALPHA, unbalance=0.0):
    text = jeffcott_text(beta_r, alpha)
    if unbalance:
        text += f"[[unbalance]]\nnode = 3\namount_kgm = {unbalance}\n"
    path = tmp_path / f"jeffcott_{beta_r}_{alpha}_{unbalance}.toml"
    path.write_text(text)
    return path


def _jeffcott_root(omega_rad_s: float) -> complex:
    """The forward root of m s^2 + (c_s + c_r) s + k - i Omega c_r = 0 (the closed-form Jeffcott rotor)."""
    c_s, c_r = ALPHA * MASS, BETA_R * K_SHAFT
    roots = np.roots([MASS, c_s + c_r, K_SHAFT - 1j * omega_rad_s * c_r])
    return complex(roots[np.argmax(roots.imag)])


def _least_stable(system, rpm: float) -> float:
    return max(lam.real for lam in modes_at(system, rpm).eigenvalues if abs(lam.imag) > 1.0)


def test_the_rotation_generator_commutes_with_an_axisymmetric_shaft_element():
    """A Timoshenko element of a round shaft looks the same from a turned frame: its M, K and G commute with the
    generator R that rotating damping's fixed-frame form rests on (N = -C_r R). Catches: phi and psi turned the
    wrong way round (the tilts' pair with the opposite sign), pairs crossed between translation and tilt."""
    e = element_matrices(0.1, hollow_section(0.0, 0.01, 0.3), 2.0e11, 0.3, 7850.0)
    names = [f"n{j}.{c}" for j in range(2) for c in ("x", "y", "phi", "psi")]
    R = rotation_generator(names)
    assert np.allclose(R @ R, -np.eye(8))  # a quarter turn twice is a half turn
    for A in (e.mass, e.stiffness, e.gyroscopic):
        assert np.abs(A @ R - R @ A).max() < 1e-12 * np.abs(A).max()
    wrong = R.copy()
    wrong[[2, 3, 6, 7]] *= -1  # the tilts turned the other way
    assert np.abs(e.stiffness @ wrong - wrong @ e.stiffness).max() > 1e-3 * np.abs(e.stiffness).max()


def test_rotating_damping_destabilises_forward_whirl_at_the_jeffcott_onset_speed(tmp_path):
    """The model's least-damped root crosses into the right half-plane at w_n (1 + c_s / c_r) (1276.4 rpm from
    the closed form): within 1 % (measured 2e-6); the root above it grows at the closed form's rate and whirls
    forward at the natural frequency; the Campbell study says stable below and unstable above. Without
    rotating damping it stays stable. Catches: no circulatory term (stable everywhere), its sign reversed
    (backward whirl destabilised, forward more damped), C_r left out of the damping (onset at w_n), the
    circulatory term not scaled with the speed."""
    system = build_model_system(load_model(_jeffcott(tmp_path)))
    onset = brentq(lambda rpm: _least_stable(system, rpm), 0.5 * ONSET_RPM, 1.5 * ONSET_RPM, xtol=1e-6)
    assert onset == pytest.approx(ONSET_RPM, rel=0.01)
    above = 1.2 * ONSET_RPM
    m = modes_at(system, above)
    i = int(np.argmax(m.eigenvalues.real))
    expected = _jeffcott_root(above * 2 * np.pi / 60)
    assert m.eigenvalues[i].real == pytest.approx(expected.real, rel=0.02)
    assert abs(m.eigenvalues[i].imag) == pytest.approx(expected.imag, rel=0.01)
    assert m.whirl[i] == "forward"
    below = modes_at(system, 0.8 * ONSET_RPM)
    assert below.stable and not m.stable
    plain = build_model_system(load_model(_jeffcott(tmp_path, beta_r=0.0)))
    assert plain.circulatory is None and modes_at(plain, 3 * ONSET_RPM).stable

    from rotor_core.studies.engine import run_to_end, study_spec

    p = bind_model(RotorParams(), str(_jeffcott(tmp_path)))
    result = run_to_end(p, study_spec("campbell", 0.5 * ONSET_RPM, 1.5 * ONSET_RPM, 11, n_modes=4))
    speeds = np.array([row["speed_rpm"] for row in result["rows"]])
    stable = np.array([row["stable"] for row in result["rows"]])
    assert np.all(stable[speeds < 0.99 * ONSET_RPM]) and not np.any(stable[speeds > 1.01 * ONSET_RPM])


def _run(path, rpm, seconds=6.0):
    from rotor_core.simulate import Simulation

    p = bind_model(RotorParams(), str(path))
    p.param.update(speed_rpm=rpm, dt_s=2e-4, imperfection_m=0.0)
    sim = Simulation(p, record="node", node=3)
    chunk = sim.advance_time(seconds)
    return chunk.t, chunk.values[:, 0]


def test_a_time_run_grows_above_the_onset_and_keeps_the_undamped_by_rotation_unbalance_response_below(tmp_path):
    """Time runs from rest with an unbalance of 1e-5 kg m at the disk. At 0.6 x onset (1.2 w_n) the start-up
    transient dies and the steady orbit's radius is U W^2 / |k - m W^2 + i c_s W| (the stationary damping's
    alone: the rotating damper does no work on synchronous forward whirl), within 1 % (measured 0.2 %); with c_r
    counted as stationary it would be 9.6 % smaller. At 1.2 x onset the free forward whirl grows at the closed
    form's rate, within 10 % (measured 1.315 against 1.331 1/s).
    Catches: rotating damping missing from the time integrator's effective stiffness, or acting as stationary
    damping."""
    U = 1e-5
    path = _jeffcott(tmp_path, unbalance=U)
    W = 0.6 * ONSET_RPM * 2 * np.pi / 60  # 1.2 w_n: where the damping matters to the amplitude
    t, x = _run(path, 0.6 * ONSET_RPM)
    steady = np.abs(x[t > t[-1] - 1.0]).max()
    expected = U * W**2 / abs(K_SHAFT - MASS * W**2 + 1j * ALPHA * MASS * W)
    as_stationary = U * W**2 / abs(K_SHAFT - MASS * W**2 + 1j * (ALPHA * MASS + BETA_R * K_SHAFT) * W)
    assert steady == pytest.approx(expected, rel=0.01)
    assert abs(as_stationary / expected - 1) > 0.05

    t, x = _run(path, 1.2 * ONSET_RPM)
    rate = _jeffcott_root(1.2 * ONSET_RPM * 2 * np.pi / 60).real
    early = np.abs(x[(t > 3.0) & (t < 3.5)]).max()
    late = np.abs(x[(t > 5.5) & (t < 6.0)]).max()
    assert np.log(late / early) / 2.5 == pytest.approx(rate, rel=0.10)


COUPLED = """
name = "coupled-pair"
gravity_m_s2 = 0.0
[materials.steel]
youngs_modulus_pa = 2.1e11
density_kg_m3 = 7850.0
poisson = 0.3
[[shafts]]
name = "a"
[[shafts.sections]]
length_m = 0.4
outer_diameter_m = 0.03
material = "steel"
n_elements = 4
[[shafts]]
name = "b"
[[shafts.sections]]
length_m = 0.4
outer_diameter_m = 0.03
material = "steel"
n_elements = 4
[[couplings]]
upstream = "a"
lateral_stiffness_n_m = 2e6
angular_stiffness_nm_rad = 5e3
{dampers}
[[disks]]
name = "wheel"
node = 7
mass_kg = 4.0
polar_inertia_kgm2 = 0.02
diametral_inertia_kgm2 = 0.01
[[bearings]]
name = "a0"
node = 0
linear = {{ kxx = 5e7, kyy = 5e7, cxx = 200.0, cyy = 200.0 }}
[[bearings]]
name = "a1"
node = 4
linear = {{ kxx = 5e7, kyy = 5e7, cxx = 200.0, cyy = 200.0 }}
[[bearings]]
name = "b1"
node = 9
linear = {{ kxx = 5e7, kyy = 5e7, cxx = 200.0, cyy = 200.0 }}
"""


def _unbalance_response(system, rpm: float, node: int) -> complex:
    """The disk's forward synchronous response to a unit unbalance at ``node``, from the linear equations."""
    w = rpm * 2 * np.pi / 60
    F = np.zeros(system.n_dof, complex)
    F[system.dofs.shaft(node, "x")] = w * w
    F[system.dofs.shaft(node, "y")] = -1j * w * w
    Z = system.stiffness_at(w) - w * w * system.mass + 1j * w * system.damping_at(w)
    return complex(np.linalg.solve(Z, F)[system.dofs.shaft(node, "x")])


def test_a_couplings_rotating_damper_does_no_work_on_synchronous_whirl_and_a_stationary_one_does(tmp_path):
    """Two shafts on three linear bearings joined by a flexible coupling with a disk on the second: a rotating
    damper in the coupling (300 N s/m, 2 N m s/rad) leaves the unbalance response unchanged at every speed
    (1e-9), because a shaft whirling synchronously is frozen in the rotating frame; the same dampers stationary
    change it by percents near the coupling's mode. Its matrices: N skew, no load from a rigid translation
    (the foundation's motion). Catches: the coupling's rotating dampers read as stationary or dropped (the
    modes then lose their whirl-dependent damping), a generator not commuting with C_r."""

    def system(dampers):
        path = tmp_path / f"pair_{abs(hash(dampers))}.toml"
        path.write_text(COUPLED.format(dampers=dampers))
        return build_model_system(load_model(path))

    plain = system("")
    rotating = system("rotating_lateral_damping_ns_m = 300.0\nrotating_angular_damping_nms_rad = 2.0")
    stationary = system("lateral_damping_ns_m = 300.0\nangular_damping_nms_rad = 2.0")
    N = rotating.circulatory
    assert N is not None and np.abs(N + N.T).max() == 0.0
    translation = np.zeros(rotating.n_dof)
    translation[rotating.dofs.shaft_indices("x")] = 1.0
    assert np.abs(N @ translation).max() == 0.0
    modes = modes_at(plain, 3000.0)
    coupling_hz = [f for f in modes.frequencies_hz if f > 1.0][:4]
    changed = 0.0
    for f in [*coupling_hz, 10.0, 200.0]:
        rpm = 60.0 * f
        ref = _unbalance_response(plain, rpm, 7)
        assert abs(_unbalance_response(rotating, rpm, 7) / ref - 1) < 1e-9
        changed = max(changed, abs(_unbalance_response(stationary, rpm, 7) / ref - 1))
    assert changed > 0.01
    # the rotating damper still damps non-synchronous motion: at rest it is an ordinary damper
    at_rest = modes_at(rotating, 0.0)
    assert np.allclose(at_rest.eigenvalues, modes_at(stationary, 0.0).eigenvalues)


def test_model_files_refuse_a_negative_or_misspelt_rotating_damping(tmp_path):
    from rotor_core.model.schema import ModelFileError

    bad = tmp_path / "bad.toml"
    bad.write_text(jeffcott_text(-1e-4))
    with pytest.raises(ModelFileError, match="rotating_beta_s: must not be negative"):
        load_model(bad)
    bad.write_text(jeffcott_text(1e-4).replace("rotating_beta_s", "rotating_beta"))
    with pytest.raises(ModelFileError, match="did you mean 'rotating_beta_s'"):
        load_model(bad)


def test_the_harmonic_balance_carries_rotating_damping_and_agrees_with_a_time_run(tmp_path):
    """The paper's machine (as a file) on viscous rings, its tube given rotating damping beta_r = 6e-5 s (its
    bending modes near 500 Hz then about 10 % of critical in the rotating frame), at 4200 rpm shaken at 20 um,
    500 Hz: the harmonic balance's y p-p equals a settled time run's within 1 % (measured 121.5 against
    121.4 um), and both are far from the same machine without it (149 um). Catches: the harmonic balance's
    D(w) without Omega N (or with it at the wrong speed) while the integrator has it."""
    from rotor_core.analysis import steady_state
    from rotor_core.frequency.harmonic_balance import HarmonicBalance
    from rotor_core.model.builtin import FILES
    from rotor_core.simulate import Simulation

    source = FILES["paper-machine"].read_text()
    text = source.replace('law = "skew"', 'law = "viscous"')
    pp = {}
    for beta_r in (6e-5, 0.0):
        path = tmp_path / f"paper_{beta_r}.toml"
        path.write_text(text.replace("n_elements = 20", f"n_elements = 20\nrotating_beta_s = {beta_r}"))
        p = bind_model(RotorParams.preset("paper"), str(path))
        p.param.update(speed_rpm=4200.0, base_amplitude_m=2e-5, base_frequency_hz=500.0)
        hb = HarmonicBalance(p)
        sol = hb.solve(hb.linear_parts())
        assert sol.converged
        pp[beta_r] = sol.pp()[1]
        if beta_r:
            st = steady_state(Simulation(p).run(duration_s=0.5))
            assert st.settled
            assert pp[beta_r] == pytest.approx(st.pp_y_m, rel=0.01)
    assert pp[6e-5] < 0.9 * pp[0.0]


BALL_STATION = """outer_ring_mass_kg = 0.05
ball = { n_balls = 8, clearance_m = 1e-6, contact_stiffness_n_m15 = 7e9, damping_ns_m = 100.0, b_n = 3.2 }
ring = { law = "none" }
support = { mass_kg = 1.0, stiffness_n_m = [1e9, 1e9], damping_ns_m = [1000.0, 1000.0] }"""


def test_the_harmonic_balance_keeps_the_rotating_damper_idle_on_synchronous_whirl(tmp_path):
    """The Jeffcott rotor under gravity on stiff ball bearings (so the harmonic balance has links to condense
    onto), unbalance 1e-5 kg m, at 0.6 x onset: the harmonic balance's 1X line at the disk is the closed form
    of the stationary damping alone, U W^2 / |k - m W^2 + i c_s W|, within 1 % (measured 0.5 %, the bearings'
    and supports' own compliance); counted as stationary, c_r would make it 9.6 % smaller. Catches: the harmonic
    balance's D(w) without Omega N."""
    from rotor_core.frequency.harmonic_balance import HarmonicBalance

    text = jeffcott_text()
    text = text.replace("gravity_m_s2 = 0.0", "gravity_m_s2 = 9.81").replace("rigid = {}", BALL_STATION)
    path = tmp_path / "jeffcott_ball.toml"
    path.write_text(text + "[[unbalance]]\nnode = 3\namount_kgm = 1e-5\n")
    p = bind_model(RotorParams(), str(path))
    p.param.update(speed_rpm=0.6 * ONSET_RPM)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    line = next(t for t in sol.tones() if t["relation"] == "f_rot")
    W = 0.6 * ONSET_RPM * 2 * np.pi / 60
    expected = 1e-5 * W**2 / abs(K_SHAFT - MASS * W**2 + 1j * ALPHA * MASS * W)
    assert line["amplitude_x_m"] == pytest.approx(expected, rel=0.01)
    assert line["amplitude_y_m"] == pytest.approx(expected, rel=0.01)


def test_a_lightly_damped_mode_at_its_critical_speed_stays_a_vibration_mode(tmp_path):
    """At the speed where the forward mode's frequency equals the spin (its 1X critical), its root seen from the
    rotating frame is nearly real, as an overdamped one's is: it must still be listed as a forward vibration mode
    (a 4 % damped mode, not an overdamped root), or Campbell loses it at its own critical and labels the wrong
    mode there. Catches: the rotating-frame test without the fixed-frame damping condition."""
    system = build_model_system(load_model(_jeffcott(tmp_path)))
    rpm = W_N * 60 / (2 * np.pi)
    m = modes_at(system, rpm)
    assert m.whirl[0] == "forward" or m.whirl[1] == "forward"
    assert min(m.frequencies_hz[:2]) == pytest.approx(W_N / (2 * np.pi), rel=0.01)
