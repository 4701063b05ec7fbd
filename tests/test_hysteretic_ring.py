"""The causal, passive ring (ring_model="hysteretic"): its loss factor and storage stiffness measured from
simulated motion, its energy balance for every kind of orbit, its internal coordinates in the model, and the
agreement with the viscous ring at the one frequency where the two laws are the same.

Assumptions set here: eta = 0.12 and k1 = 1.5e6 N/m (the paper's ring), f_ref as each test says, Rayleigh ratio
1 % (the preset's; stated where a result depends on it), imperfection as each test says."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotor_core import RotorParams, Simulation
from rotor_core.assembly import DofMap, build_system
from rotor_core.elements import HystereticRing, rings_from_params
from rotor_core.elements.hysteretic_ring import BAND_HZ
from rotor_core.integrate import banded
from rotor_core.modal import modal_summary, modes_of
from rotor_core.statics import static_equilibrium

ETA, K1 = 0.12, 1.5e6


def ring_matrices(ring: HystereticRing):
    """The ring's assembled K and C on [outer ring, internal nodes, support], from its own blocks."""
    d = DofMap([Body for Body in _bodies(ring)])
    _, C, _, K, _ = d.scatter(ring.blocks())
    return d, K, C


def _bodies(ring):
    from rotor_core.elements import Body

    return [Body(f"outer_ring_{ring.side}")] + ring.bodies()[::-1] + [Body(f"support_{ring.side}")]


def driven_ring_force(ring, motion, freq_hz, cycles=40):
    """Force of the ring on its outer ring [N, (samples, 2)] and the outer ring's displacement, over the last
    cycle, with the outer ring driven by ``motion(t) -> (x, y), (vx, vy)`` and the support held: the internal
    nodes (massless) integrated by scipy's Radau from rest, independent of rotor_core's integrator."""
    d, K, C = ring_matrices(ring)
    o = d.indices([f"outer_ring_{ring.side}.x", f"outer_ring_{ring.side}.y"])
    f = np.array([i for i in range(len(d)) if i not in o and not d.names[i].startswith("support")])
    Cff, Kff = C[np.ix_(f, f)], K[np.ix_(f, f)]
    Cfo, Kfo = C[np.ix_(f, o)], K[np.ix_(f, o)]

    def rhs(t, z):
        u, du = motion(t)
        return np.linalg.solve(Cff, -(Kff @ z + Kfo @ u + Cfo @ du))

    period = 1.0 / freq_hz
    t_eval = np.linspace((cycles - 1) * period, cycles * period, 2001)
    sol = solve_ivp(rhs, (0.0, cycles * period), np.zeros(len(f)), method="Radau", t_eval=t_eval, rtol=1e-9, atol=1e-16)
    assert sol.success
    force, disp = [], []
    for k, t in enumerate(sol.t):
        u, du = motion(t)
        x, v = np.zeros(len(d)), np.zeros(len(d))
        x[o], v[o] = u, du
        x[f] = sol.y[:, k]
        v[f] = rhs(t, sol.y[:, k])
        force.append(-(K @ x + C @ v)[o])  # the ring's force on the outer ring
        disp.append(u)
    return sol.t, np.array(force), np.array(disp)


def circular(radius, w, sense=1.0, straight=False):
    def motion(t):
        if straight:
            return np.array([radius * np.sin(w * t), 0.0]), np.array([radius * w * np.cos(w * t), 0.0])
        c, s = np.cos(w * t), np.sin(w * t)
        return radius * np.array([c, sense * s]), radius * w * np.array([-s, sense * c])

    return motion


@pytest.fixture(scope="module")
def ring():
    return HystereticRing(K1, ETA, 75.0)


@pytest.mark.parametrize("freq_hz", [10.0, 100.0, 1000.0])
def test_loss_factor_measured_from_a_simulated_harmonic_deflection(ring, freq_hz):
    """u = U sin(w t) on the outer ring: the in-phase and quadrature parts of the ring force give K' and K'', and
    K''/K' is eta within 5 % at 10, 100 and 1000 Hz. Catches: a dashpot across the wrong nodes, a chain of
    Maxwell units wired as Kelvin units, a fit that holds eta at one frequency only (a viscous ring's loss
    factor would be 0.016 at 10 Hz and 1.6 at 1000 Hz)."""
    U, w = 1e-5, 2 * np.pi * freq_hz
    t, F, _ = driven_ring_force(ring, circular(U, w, straight=True), freq_hz)
    Fx = -F[:, 0]  # the ring resists: -F = K' u + K'' u'/w
    k_storage = 2 * np.trapezoid(Fx * np.sin(w * t), t) * freq_hz / U
    k_loss = 2 * np.trapezoid(Fx * np.cos(w * t), t) * freq_hz / U
    assert k_loss / k_storage == pytest.approx(ETA, rel=0.05)


def test_storage_stiffness_is_k1_at_the_reference_frequency_and_rises_causally(ring):
    """Measured like the loss factor: K'(75 Hz) = k1 within 1 %, and K' grows with frequency over the band by
    about (f_hi / f_lo)^(2 atan(eta) / pi) = 1.50 (the causal constant-loss law) -- not flat, as the acausal
    k1 (1 + i eta) would be."""
    U = 1e-5
    storage = {}
    for f in (BAND_HZ[0], 75.0, BAND_HZ[1]):
        w = 2 * np.pi * f
        t, F, _ = driven_ring_force(ring, circular(U, w, straight=True), f)
        storage[f] = 2 * np.trapezoid(-F[:, 0] * np.sin(w * t), t) * f / U
    assert storage[75.0] == pytest.approx(K1, rel=0.01)
    expected_rise = (BAND_HZ[1] / BAND_HZ[0]) ** (2 * np.arctan(ETA) / np.pi)
    assert storage[BAND_HZ[1]] / storage[BAND_HZ[0]] == pytest.approx(expected_rise, rel=0.05)


def test_dissipates_for_forward_backward_and_straight_motion(ring):
    """Work the ring takes out of the outer ring per cycle, D = -integral F . du, at 100 Hz: positive for forward
    whirl, backward whirl and a straight line, with D_forward = D_backward = 2 D_straight (an isotropic passive
    law: a circle is two straight lines in quadrature). The skew ring gives D_backward < 0 and D_straight = 0."""
    U, f = 1e-5, 100.0
    w = 2 * np.pi * f
    work = {}
    for name, motion in (
        ("forward", circular(U, w, 1.0)),
        ("backward", circular(U, w, -1.0)),
        ("straight", circular(U, w, straight=True)),
    ):
        t, F, u = driven_ring_force(ring, motion, f)
        du = np.gradient(u, t, axis=0)
        work[name] = -np.trapezoid(np.sum(F * du, axis=1), t)
    assert all(v > 0 for v in work.values()), work
    assert work["forward"] == pytest.approx(work["backward"], rel=1e-3)
    assert work["forward"] == pytest.approx(2 * work["straight"], rel=1e-3)


@pytest.mark.parametrize("eta", [0.01, 0.12, 0.6, 2.0])
def test_fit_holds_the_loss_factor_over_the_band_for_any_eta(eta):
    """The fitted chain's dynamic stiffness (its matrices condensed, not the fit's formula) keeps eta within 2 %
    over 5-1000 Hz and K' = k1 at f_ref, across the loss factor's whole range."""
    ring = HystereticRing(K1, eta, 75.0)
    f = np.geomspace(*BAND_HZ, 300)
    K = ring.complex_stiffness(f)
    assert np.max(np.abs(K.imag / K.real / eta - 1)) <= 0.02
    assert ring.complex_stiffness(75.0).real == pytest.approx(K1, rel=1e-9)
    assert all(np.diff(K.real) > 0)  # storage rises monotonically (causality)


def test_massless_modes_against_the_standard_linear_solid_cubic():
    """A mass m on a spring k_e to ground and on a Maxwell unit (spring k, massless node, dashpot c): the
    characteristic equation is m c s^3 + m k s^2 + (k_e + k) c s + k_e k = 0, one damped pair and one real
    relaxation root. modes_of with a singular mass matrix must return exactly these."""
    m, ke, k, c = 2.0, 4e4, 1e5, 50.0
    M = np.diag([m, 0.0])
    K = np.array([[ke + k, -k], [-k, k]])
    C = np.array([[0.0, 0.0], [0.0, c]])
    modes = modes_of(M, C, K, np.array([0]), np.array([1]))
    roots = np.roots([m * c, m * k, (ke + k) * c, ke * k])
    pair = roots[roots.imag > 0][0]
    real = roots[np.abs(roots.imag) < 1e-9 * np.abs(roots)][0].real
    assert modes.eigenvalues[0] == pytest.approx(pair, rel=1e-10)
    assert modes.whirl[-1] == "relaxation" and modes.eigenvalues[-1].real == pytest.approx(real, rel=1e-10)


def test_internal_coordinates_enter_the_dof_map_and_keep_the_band():
    """Each ring's nodes stand between its support and its outer ring; the matrices keep the paper layout's
    half-bandwidth (7); the internal nodes carry no mass."""
    hyst = build_system(RotorParams.preset("passive"))
    visc = build_system(RotorParams.preset("viscous"))
    n_int = rings_from_params(RotorParams.preset("passive"))[0].chain.n_internal
    assert hyst.n_dof == visc.n_dof + 4 * n_int
    names = hyst.dofs.names
    assert names.index("support_left.y") < names.index("ring_left_1.x") < names.index("outer_ring_left.x")
    assert names.index("outer_ring_right.y") < names.index("ring_right_1.x") < names.index("support_right.x")
    bw = banded(hyst.mass, hyst.damping, hyst.gyroscopic, hyst.stiffness).bw
    assert bw == banded(visc.mass, visc.damping, visc.gyroscopic, visc.stiffness).bw == 7
    internal = [i for i, nm in enumerate(names) if nm.startswith("ring_")]
    assert not hyst.mass[internal].any()


def test_statics_and_modes_with_the_hysteretic_ring():
    """Static equilibrium balanced to round-off and left-right symmetric to 1e-12 m; the ring's relaxed
    stiffness (all springs in series) carries the weight, so the sag is deeper than with k1; every mode stable
    at 4200 rpm, relaxation modes real and negative, the first vibration mode near the viscous ring's."""
    p = RotorParams.preset("passive", rayleigh_xi1=0.01, rayleigh_xi2=0.01)
    s = build_system(p)
    st = static_equilibrium(s)
    x = st.displacement
    d = s.dofs
    left, right = d.body("left", "support", "y"), d.body("right", "support", "y")
    assert abs(x[left] - x[right]) < 1e-12
    ring_left = x[d.body("left", "outer_ring", "y")] - x[left]
    ring = rings_from_params(p)[0]
    ring_force = ring_left * ring.static_stiffness
    vs = build_system(RotorParams.preset("viscous"))
    xv = static_equilibrium(vs).displacement
    ring_left_visc = xv[vs.dofs.body("left", "outer_ring", "y")] - xv[vs.dofs.body("left", "support", "y")]
    assert ring_left / ring_left_visc == pytest.approx(K1 / ring.static_stiffness, rel=1e-6)
    assert ring_force < 0
    summary = modal_summary(p)
    m = summary.modes
    relax = [i for i, w in enumerate(m.whirl) if w == "relaxation"]
    assert relax and all(m.eigenvalues[i].real < 0 and m.eigenvalues[i].imag == 0 for i in relax)
    assert m.whirl[0] != "relaxation" and m.stable
    visc_first = modal_summary(RotorParams.preset("viscous")).first_natural_hz
    assert summary.first_natural_hz == pytest.approx(visc_first, rel=0.02)


@pytest.fixture(scope="module")
def matched_runs():
    """Both passive rings at f_base = f_ref = 100 Hz, A = 0.2 mm, 4200 rpm, Rayleigh 1 %, imperfection 0."""
    out = {}
    for ring in ("hysteretic", "viscous"):
        p = RotorParams.preset(
            "passive",
            ring_model=ring,
            ring_reference_hz=100.0,
            base_frequency_hz=100.0,
            base_amplitude_m=2e-4,
            rayleigh_xi1=0.01,
            rayleigh_xi2=0.01,
            imperfection_m=0.0,
        )
        out[ring] = Simulation(p).run(duration_s=0.3)
    return out


def test_agrees_with_the_viscous_ring_at_the_reference_frequency(matched_runs):
    """At f_ref both laws are k1 (1 + i eta): a run forced at f_base = f_ref gives the same midspan
    peak-to-peak within 2 % (they differ only in the VC and combination tones, at other frequencies).
    Catches: a storage stiffness other than k1 or a loss other than eta k1 at f_ref, internal nodes integrated
    wrongly by Newmark (this is the rotor_core integrator on the massless DOFs)."""
    h, v = matched_runs["hysteretic"], matched_runs["viscous"]
    assert h.settled and v.settled and not h.diverged
    assert h.pp("shaft[10].y") == pytest.approx(v.pp("shaft[10].y"), rel=0.02)


def test_campbell_with_the_hysteretic_ring_lists_vibration_modes_not_relaxations():
    """The ring's relaxation modes (real eigenvalues of its massless nodes) stay out of the Campbell diagram's
    modes: the first curve at 0 rpm is the 57.5 Hz isolation mode, every point stable (a passive ring)."""
    from rotor_core.modal import campbell

    p = RotorParams.preset("passive")
    camp = campbell(p, np.array([0.0, 4200.0, 8000.0]), n_modes=6)
    assert np.all(camp.frequencies_hz > 1.0) and camp.stable.all()
    assert camp.frequencies_hz[1, 0] == pytest.approx(57.5, abs=0.5)
    assert all("relaxation" not in row for row in camp.whirl)
