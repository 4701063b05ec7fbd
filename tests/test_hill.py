"""Hill's method (rotor_core.frequency.stability): against Floquet multipliers found by integrating the monodromy
matrix of a damped Mathieu oscillator (an independent method), against the closed-form first tongue, and on the
coupled model against the averaged linearisation (its order-0 limit) and a Newmark run started on the solution.

Model cases: 4200 rpm, A = 0.2 mm along y, Rayleigh 1%, B_N from the bearing geometry (the presets' defaults)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotor_core import RotorParams
from rotor_core.frequency import HarmonicBalance, Lattice, averaged_stability, hill_stability
from rotor_core.frequency.check import newmark_from
from rotor_core.frequency.continuation import solve_from_rest
from rotor_core.frequency.stability import hill_exponents

W, ZETA, EPS = 2 * np.pi * 10.0, 0.01, 0.2  # x'' + 2 zeta w x' + w^2 (1 + eps cos(Omega t)) x = 0


def mathieu_floquet(omega: float) -> float:
    """The largest Floquet exponent [1/s] from the monodromy matrix over one period (DOP853)."""
    period = 2 * np.pi / omega

    def rhs(t, z):
        A = np.array([[0.0, 1.0], [-W * W * (1 + EPS * np.cos(omega * t)), -2 * ZETA * W]])
        return (A @ z.reshape(2, 2)).ravel()

    run = solve_ivp(rhs, (0.0, period), np.eye(2).ravel(), method="DOP853", rtol=1e-11, atol=1e-12)
    rho = np.linalg.eigvals(run.y[:, -1].reshape(2, 2))
    return float(np.max(np.log(np.abs(rho))) / period)


def mathieu_hill(omega: float, order: int) -> float:
    """The same by Hill's method: the averaged oscillator's two modes, the link coordinate x, and the stiffness
    modulation -w^2 eps cos(Omega t) as the tangent's harmonics +-1."""
    A = np.array([[0.0, 1.0], [-W * W, -2 * ZETA * W]])
    lam, V = np.linalg.eig(A)
    left = np.linalg.solve(V, np.array([[0.0], [1.0]]))
    right = np.array([[1.0, 0.0]]) @ V
    ks = Lattice(1, order).full()

    def coupling(dk):
        out = np.zeros(dk.shape[:-1] + (1, 1), complex)
        out[np.abs(dk[..., 0]) == 1] = -W * W * EPS / 2
        return out

    mu, _, _, _, _ = hill_exponents(lam, left, right, coupling, ks, omega * ks[:, 0])
    return float(np.max(mu.real))


@pytest.mark.parametrize(
    "ratio, order",
    [(2.0, 4), (2.06, 4), (1.94, 4), (2.06, 8), (1.0, 4), (1.3, 4), (2.4, 4)],
)
def test_hill_matches_floquet_multipliers_of_the_damped_mathieu_equation(ratio, order):
    """Inside the principal tongue (Omega near 2w: growth), inside the second (Omega = w, a width of order
    eps^2) and outside (decay at -zeta w): Hill's exponent within 1e-3 of the monodromy matrix's. A wrong sign of
    the lattice shift, coupling at k_p + k_q instead of k_p - k_q, or picking only the eigenvalues whose largest
    block is the mean (the unstable one is shared between two blocks near Omega = 2.06 w) all fail here."""
    floquet = mathieu_floquet(ratio * W)
    assert mathieu_hill(ratio * W, order) == pytest.approx(floquet, abs=1e-3 * W)


def test_hill_principal_tongue_growth_is_the_closed_form():
    """At Omega = 2 w the first-order averaging result is mu = eps w / 4 - zeta w."""
    assert mathieu_hill(2 * W, 4) == pytest.approx(EPS * W / 4 - ZETA * W, rel=0.01)
    # and order 1 misses the second tongue (its width is eps^2): the truncation matters where it should
    assert mathieu_hill(W, 1) < mathieu_floquet(W) - 0.1


@pytest.fixture(scope="module")
def skew_solution():
    p = RotorParams.preset("paper", speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=80.0)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    return sol


def test_hill_of_order_zero_is_the_averaged_linearisation(skew_solution):
    """With no harmonics of the tangent, Hill's exponents are the averaged system's eigenvalues (the modes it
    keeps): the same growing modes at the same rates."""
    h0 = hill_stability(skew_solution, hill_orders=0, mode_cutoff_hz=2000.0)
    avg = averaged_stability(skew_solution)
    assert [round(u["freq_hz"], 3) for u in h0["unstable"]] == [round(u["freq_hz"], 3) for u in avg["unstable"]]
    for a, b in zip(h0["unstable"], avg["unstable"]):
        assert a["growth_rate_1_s"] == pytest.approx(b["growth_rate_1_s"], rel=1e-9)


def test_the_real_form_of_a_conjugate_symmetric_matrix_has_its_eigenvalues_and_vectors():
    """A complex matrix with H = J conj(H) J (J a permutation that is its own inverse, as (p, r) -> (-p, conj r)
    is for a real system's Hill matrix) solved as the real matrix Q^-1 H Q: every eigenvalue the complex solver
    finds, and vectors that are H's own (H y = mu y). A wrong Q (its sign, or J on the wrong side) moves the
    eigenvalues; a matrix without the symmetry is solved as it is."""
    from rotor_core.frequency.stability import _hill_eig

    rng = np.random.default_rng(3)
    n = 40
    perm = np.arange(n)
    swap = rng.permutation(n)[:30].reshape(15, 2)  # 15 swapped pairs, 10 fixed points (real modes on p = 0)
    perm[swap[:, 0]], perm[swap[:, 1]] = swap[:, 1], swap[:, 0]
    A = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    H = 0.5 * (A + A[perm][:, perm].conj())
    mu, Y, real = _hill_eig(H, perm)
    assert real
    ref = np.linalg.eigvals(H)
    assert np.max(np.min(np.abs(mu[:, None] - ref[None, :]), axis=1)) < 1e-10 * np.max(np.abs(ref))
    assert np.max(np.abs(H @ Y - Y * mu)) < 1e-10 * np.max(np.abs(H))
    mu2, _, real2 = _hill_eig(A, perm)
    assert not real2 and np.allclose(np.sort_complex(mu2), np.sort_complex(np.linalg.eigvals(A)))


def test_hill_on_the_coupled_model_is_solved_in_real_form_with_the_complex_verdicts(skew_solution):
    """The paper's skew ring at 80 Hz (its modes include real ones, the lattice both signs): the Hill matrix is
    found conjugate-symmetric and solved in real form, and every reported exponent (growth, frequency, whirl)
    is the complex solve's to 1e-8 1/s. A pairing of modes that missed a real system's symmetry (an isotropic
    pair matched to the wrong conjugate) would fall back to complex and fail the first assert."""
    fast = hill_stability(skew_solution)
    slow = hill_stability(skew_solution, real_form=False)
    assert fast["eigenproblem"] == "real form" and slow["eigenproblem"] == "complex"
    assert len(fast["unstable"]) == len(slow["unstable"]) == 2
    for a, b in zip(fast["unstable"] + [fast], slow["unstable"] + [slow]):
        assert a["growth_rate_1_s"] == pytest.approx(b["growth_rate_1_s"], abs=1e-8)
        assert a.get("freq_hz", a.get("mode_hz")) == pytest.approx(b.get("freq_hz", b.get("mode_hz")), rel=1e-9)
        assert a["whirl"] == b["whirl"]


@pytest.mark.parametrize("case", ["skew ring 80 Hz", "passive ring 2100 rpm"])
def test_hill_near_the_axis_by_shifts_gives_the_whole_solve_s_exponents(case, skew_solution, monkeypatch):
    """A Hill matrix too large to solve whole is solved near the imaginary axis by shift-invert (Woodbury on its
    diagonal-plus-low-rank form): the same exponents as the whole solve. The skew ring at 80 Hz (two growing
    backward modes, orders 4 and 3) and the passive ring with unbalance at 2100 rpm (orders 3 and 4: the
    parametric whirl at 56 Hz, +4.0 1/s, that the default orders miss), each solved both ways by moving the size
    limit. A wrong solve gives other eigenvalues; a selection that keeps copies or edge eigenvalues of the
    partial spectrum gives another leading exponent, or more or fewer growing ones."""
    import importlib

    from rotor_core.threads import single_blas_thread

    stability = importlib.import_module("rotor_core.frequency.stability")
    monkeypatch.setattr(stability, "DENSE_MAX_UNKNOWNS", 10**9)
    if case.startswith("skew"):
        sol, orders = skew_solution, {"f_base": 4, "f_vc": 3}
    else:
        p = RotorParams.preset("passive", base_amplitude_m=0.0, unbalance_kgm=1e-5, speed_rpm=2100.0)
        hb = HarmonicBalance(p)
        sol, orders = solve_from_rest(hb, hb.linear_parts()), {"f_vc": 3, "f_rot": 4}
    with single_blas_thread():  # as the command line runs it: ~10^4 small solves, slow beside BLAS threads
        whole = hill_stability(sol, hill_orders=orders)
        monkeypatch.setattr(stability, "DENSE_MAX_UNKNOWNS", 0)
        shifted = hill_stability(sol, hill_orders=orders)
    assert whole["eigenproblem"] == "real form" and shifted["eigenproblem"] == "near the axis, by shifts"
    assert whole["stable"] is shifted["stable"] is False
    assert len(whole["unstable"]) == len(shifted["unstable"])
    for a, b in zip(whole["unstable"] + [whole], shifted["unstable"] + [shifted]):
        assert b["growth_rate_1_s"] == pytest.approx(a["growth_rate_1_s"], rel=1e-6, abs=1e-6)
        assert b.get("freq_hz", b.get("mode_hz")) == pytest.approx(a.get("freq_hz", a.get("mode_hz")), rel=1e-6)
        assert a["whirl"] == b["whirl"]
    if not case.startswith("skew"):
        assert shifted["growth_rate_1_s"] == pytest.approx(3.99, abs=0.01)  # the converged ladder: +7.9 1/s


def test_skew_ring_instability_by_hill_is_the_backward_whirl_newmark_sees(skew_solution):
    """The paper's skew ring at 80 Hz: Hill's method (default orders) finds the ring's two growing backward modes
    (71 Hz at 11.8 1/s, 122 Hz at 32 1/s, the closed-clearance prediction of docs/model.md) on the steady state
    itself; a Newmark run started there leaves it at one of those rates."""
    h = hill_stability(skew_solution)
    assert not h["stable"] and h["method"] == "hill"
    assert all(u["whirl"] == "backward" for u in h["unstable"])
    rates = {round(u["freq_hz"] / 10) * 10: u["growth_rate_1_s"] for u in h["unstable"]}
    assert rates.get(70) == pytest.approx(11.8, rel=0.1) and rates.get(120) == pytest.approx(32.0, rel=0.1)
    run = newmark_from(skew_solution, duration_s=0.6)
    assert run["growth_rate_1_s"] is not None
    assert any(abs(run["growth_rate_1_s"] - r) < 0.3 * r for r in rates.values()), (run["growth_rate_1_s"], rates)


def test_passive_ring_curve_points_are_stable_and_newmark_stays_on_them():
    """The recommended passive ring: a curve's points away from its start (169 and 238 Hz) are stable by Hill's
    method, and Newmark runs started from them, at their own f_base, stay within 5% of their p-p. (A check that
    ran the simulation at the curve's first f_base instead leaves by more than its p-p.)"""
    from rotor_core.frequency.continuation import sweep

    p = RotorParams.preset("passive", speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=100.0)
    curve = sweep(HarmonicBalance(p), "f_base", [100.0, 169.0, 238.0])
    for pt in curve.points[1:]:
        assert hill_stability(pt.solution)["stable"]
        run = newmark_from(pt.solution, duration_s=0.3)
        assert run["bounded"] and run["final_deviation_ratio"] < 0.05, (pt.value, run["final_deviation_ratio"])


def test_hill_finds_the_parametric_half_vc_whirl_the_averaged_linearisation_misses():
    """The skew ring at f_base = 10 Hz: the clearance is open enough that the averaged linearisation has no
    growing mode, but the ball-pass modulation of the bearing stiffness drives a backward whirl at f_vc / 2 =
    112 Hz (a principal parametric resonance of the 122 Hz backward mode). Hill's method finds it; a Newmark run
    started on the steady state leaves it at the bearing node at that frequency and about that rate, and then
    saturates (the subharmonic whirl at the shaft ends the time simulations show)."""
    p = RotorParams.preset("paper", speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=10.0)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert averaged_stability(sol)["stable"]
    h = hill_stability(sol)
    assert not h["stable"] and len(h["unstable"]) == 1
    mode = h["unstable"][0]
    assert mode["freq_hz"] == pytest.approx(p.f_vc_hz / 2, rel=0.01) and mode["whirl"] == "backward"
    run = newmark_from(sol, duration_s=1.3, node=0)
    t, d = run["t"], run["deviation_m"]
    floor, top = np.median(d[t < 0.6]), np.max(d)
    assert top > 30 * floor  # it leaves
    # the growth: from where the deviation first clears its floor to where it first nears saturation
    start = np.flatnonzero((d > 3 * floor) & (t > 0.3))[0]
    stop = start + np.flatnonzero(d[start:] > 0.1 * top)[0]
    edges = np.arange(t[start], t[stop], 0.01)
    env = np.array([[e, np.max(d[(t >= e) & (t < e + 0.01)])] for e in edges])
    rate = np.polyfit(env[:, 0], np.log(env[:, 1]), 1)[0]
    assert rate == pytest.approx(mode["growth_rate_1_s"], rel=0.3)
    x = run["deviation_xy_m"][start : start + 2 * (stop - start), 0]  # into the saturated whirl: same frequency
    freqs = np.fft.rfftfreq(8 * len(x), np.mean(np.diff(t)))
    peak = freqs[np.argmax(np.abs(np.fft.rfft(x * np.hanning(len(x)), 8 * len(x))))]
    assert peak == pytest.approx(p.f_vc_hz / 2, rel=0.03)


@pytest.mark.parametrize(
    "f_base_hz, xi, agree_rate",
    [
        (150.0, 0.01, True),  # grows: Hill 10.2 1/s, the perturbed runs 10.2 (the old selection said 17.5)
        (80.0, 0.01, True),  # grows: 31.4 and 28.8
        (150.0, 0.02, False),  # decays: -0.9 and -1.6 (the old selection said +6.7, its cutoff +2.1)
        (250.0, 0.02, False),  # decays: -8.8 and -5.9
        (30.0, 0.02, False),  # decays: -18.4 and about -15 to the runs' round-off floor (fitted on it: +0.7)
    ],
)
def test_hill_verdict_agrees_with_perturbed_time_runs(f_base_hz, xi, agree_rate):
    """The paper's skew ring, 4200 rpm, A = 0.2 mm along y, Rayleigh xi/xi as given: Hill's verdict (default
    orders and modes) and the growth of a 1 nm random perturbation between twin Newmark runs started on the steady
    state (frequency.check.perturbed_growth) agree in sign, and within 15 % in rate where it grows. Catches
    keeping more than one exponent a mode (the spread copies), dropping the left-out modes' residual
    flexibility, too few modes kept, and a check that fits its runs' round-off floor (30 Hz: the distance decays
    at about -15 1/s to 2e-16 m within 1 s, then wanders)."""
    from rotor_core.frequency.check import perturbed_growth
    from rotor_core.frequency.continuation import sweep

    p = RotorParams.preset(
        "paper",
        speed_rpm=4200.0,
        base_amplitude_m=2e-4,
        base_frequency_hz=f_base_hz,
        rayleigh_xi1=xi,
        rayleigh_xi2=xi,
        imperfection_m=0.0,
    )
    sol = sweep(HarmonicBalance(p), "f_base", [f_base_hz]).points[-1].solution
    h = hill_stability(sol)
    run = perturbed_growth(sol, duration_s=2.0, amplitude_m=1e-9, seed=0)
    assert run["growth_rate_1_s"] is not None
    assert (run["growth_rate_1_s"] > 0) == (not h["stable"]), (h["growth_rate_1_s"], run["growth_rate_1_s"])
    if agree_rate:
        assert h["growth_rate_1_s"] == pytest.approx(run["growth_rate_1_s"], rel=0.15)
        assert h["mode_hz"] == pytest.approx(run["freq_hz"], rel=0.1) and h["whirl"] == "backward"


@pytest.mark.slow
def test_raising_the_truncation_finds_the_half_vc_instability_the_default_orders_miss():
    """The passive (hysteretic) ring with unbalance 1e-5 kg m at 2100 rpm (B_N 3.2, Rayleigh 1 %, imperfection
    10 nm: the preset's): twin Newmark runs from the steady state part at about 8 1/s near f_vc / 2 (56 Hz,
    backward). Hill at the default orders (f_vc 1, f_rot 2) calls it stable; the ladder (hill_converged) raises
    every order a rung at a time (measured: -27.3, -3.7, +4.0, +7.3, +8.1, +7.9 1/s) until two rungs agree, and
    that converged rate is within 15 % of the runs' at their frequency. Catches a ladder that does not raise the
    orders, keeping only one exponent a mode (the growing one, spread over the blocks, is left out from (5, 5)
    on: -14.4), and a dominant frequency read from the modal weights (the same exponent's copy near 504 Hz)."""
    from rotor_core.frequency.check import perturbed_growth
    from rotor_core.frequency.stability import hill_converged

    p = RotorParams.preset("passive", speed_rpm=2100.0, unbalance_kgm=1e-5)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    assert hill_stability(sol)["stable"]  # the default truncation misses it
    h = hill_converged(sol)
    run = perturbed_growth(sol, duration_s=1.0, amplitude_m=1e-9, seed=0)
    rungs = h["convergence"]["rungs"]
    assert len(rungs) >= 3 and rungs[-1]["hill_orders"]["f_vc"] > rungs[0]["hill_orders"]["f_vc"]
    assert not h["stable"] and run["growth_rate_1_s"] > 2.0
    assert h["growth_rate_1_s"] == pytest.approx(run["growth_rate_1_s"], rel=0.15)
    assert h["mode_hz"] == pytest.approx(run["freq_hz"], rel=0.1) and h["whirl"] == "backward"
    assert h["convergence"]["converged"] and h["convergence"]["stopped_by"] == "agreement"
