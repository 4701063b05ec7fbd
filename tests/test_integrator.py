"""The Newmark kernel on linear systems with known answers (it knows no rotordynamics)."""

import numpy as np
import pytest

from rotor_core import RotorParams
from rotor_core.elements.shaft import shaft_from_params
from rotor_core.integrate import (
    Controls,
    Links,
    Loads,
    Recorder,
    Speed,
    State,
    Status,
    band_factors,
    banded,
    bandwidth,
    run_chunk,
    to_band,
)


def _run(M, C, K, x0, n_steps, h, f0=None, harm=None, rec_idx=None, beta=0.25, gamma=0.5, v0=None, solver="dense"):
    """The kernel on a linear system with no links (it knows no rotordynamics), its linear solver ``solver``."""
    n = M.shape[0]
    x, v = x0.astype(float).copy(), (np.zeros(n) if v0 is None else v0.copy())
    f0 = np.zeros(n) if f0 is None else f0
    hd, hs, hc, hw = harm if harm is not None else (np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0))
    a = np.linalg.solve(M, f0 - K @ x - C @ v + np.bincount(hd, hc, n))
    rec_idx = np.arange(n, dtype=np.int64) if rec_idx is None else rec_idx
    out = np.empty((n_steps + 1, len(rec_idx)))
    t = np.empty(n_steps + 1)
    no_links = Links(np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros((1, 1)), np.zeros((1, 1)))
    lin = banded(M, C, np.zeros_like(M), K)
    st, done, nrec, _, _ = run_chunk(
        n_steps,
        0,
        h,
        State(x, v, a, np.zeros((3, 0))),
        lin,
        Loads(f0, hd, hs, hc, hw, np.zeros(2, np.int64), 0.0),
        Speed(0.0, 0.0, 0.0),
        no_links,
        Controls(beta, gamma, 1e9, 1e9, 1e-15, 10, 1e-4, band_factors(n, lin.bw, solver)),
        Recorder(rec_idx, 1, out, t),
    )
    assert st == Status.OK and done == n_steps
    return t[:nrec], out[:nrec], x, v


def test_band_storage_roundtrip_and_guard():
    rng = np.random.default_rng(0)
    n, bw = 30, 3
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - bw), min(n, i + bw + 1)):
            A[i, j] = rng.normal()
    B = to_band(A, bw)
    assert bandwidth(A) == bw
    back = np.zeros_like(A)
    for i in range(n):
        for k in range(2 * bw + 1):
            if 0 <= i + k - bw < n:
                back[i, i + k - bw] = B[k, i]
    np.testing.assert_array_equal(back, A)
    with pytest.raises(ValueError):
        to_band(A, 2)


@pytest.mark.parametrize("solver", ["dense", "banded"])
def test_average_acceleration_conserves_energy_of_undamped_shaft(solver):
    """Average acceleration conserves a linear system's energy exactly: with either linear solver (the dense
    inverse, or the banded LU factors large models use) a wrong solve shows as drift."""
    p = RotorParams.preset("paper", n_elements=10)
    sh = shaft_from_params(p)
    K = sh.stiffness.copy()
    for i in (0, 1, sh.n_dof - 4, sh.n_dof - 3):
        K[i, i] += 1.5e6
    x0 = np.zeros(sh.n_dof)
    x0[1::4] = 1e-4 * np.sin(np.pi * sh.node_z_m / p.length_m)
    v0 = np.zeros(sh.n_dof)
    v0[0::4] = 0.01
    M, C = sh.mass, np.zeros_like(sh.mass)
    e0 = 0.5 * v0 @ M @ v0 + 0.5 * x0 @ K @ x0
    _, _, x, v = _run(M, C, K, x0, 20000, 2e-5, v0=v0, solver=solver)
    e1 = 0.5 * v @ M @ v + 0.5 * x @ K @ x
    assert e1 == pytest.approx(e0, rel=1e-9)
    # and with stiffness-proportional damping the energy can only fall
    _, _, x, v = _run(M, 1e-5 * K, K, x0, 2000, 2e-5, v0=v0, solver=solver)
    assert 0.5 * v @ M @ v + 0.5 * x @ K @ x < 0.99 * e0


@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.4, 3.0])
def test_base_excited_sdof_matches_transmissibility(ratio):
    m, k, zeta = 2.0, 8e5, 0.05
    wn = np.sqrt(k / m)
    c = 2 * zeta * m * wn
    w = ratio * wn
    A = 1e-3
    M, C, K = np.array([[m]]), np.array([[c]]), np.array([[k]])
    harm = (np.array([0], np.int64), np.array([k * A]), np.array([c * A * w]), np.array([w]))
    period = 2 * np.pi / w
    h = period / 400
    n = int(round((12.0 / (zeta * wn) + 20 * period) / h))
    t, out, _, _ = _run(M, C, K, np.zeros(1), n, h, harm=harm)
    tail = out[t > t[-1] - 10 * period, 0]
    amp = 0.5 * np.ptp(tail)
    exact = A * np.sqrt((k**2 + (c * w) ** 2) / ((k - m * w**2) ** 2 + (c * w) ** 2))
    assert amp == pytest.approx(exact, rel=2e-3)


def test_the_banded_solver_steps_a_model_with_bearings_as_the_dense_inverse_does():
    """The drive line (164 DOFs, 5 ball bearings in hysteretic rings, base-shaken) stepped with K_hat's banded
    LU factors and with its dense inverse: the link influence Z = K_hat^-1 S^T and every step's solve must agree
    to round-off. Catches a wrong factor (a misplaced band index, a pivot skipped, a margin not cleared between
    solves), which the dense path used by the paper's machine would never show."""
    from rotor_core import Simulation
    from rotor_core.assembly import build_system
    from rotor_core.model.resolve import bind_model

    p = bind_model(RotorParams.preset("paper"), "tail-rotor-driveline")
    p.param.update(speed_rpm=4500.0, base_amplitude_m=1e-4, base_frequency_hz=90.0)
    system = build_system(p)
    runs = {}
    for solver in ("dense", "banded"):
        sim = Simulation(p, system=system, record_every=10, linear_solver=solver)
        sim.advance(3000)  # 39 ms: several base periods, clearance opening and closing
        assert sim.status == Status.OK
        runs[solver] = sim.x.copy()
    scale = np.max(np.abs(runs["dense"]))
    assert np.max(np.abs(runs["banded"] - runs["dense"])) <= 1e-9 * scale


def test_a_speed_ramp_in_segments_is_one_call_bit_for_bit(monkeypatch):
    """A run-up's kernel calls are cut into segments (so Ctrl-C is seen between them); each goes on from the
    speed its predecessor factored the linear part at, so the steps are those of one call, bit for bit. The
    ramp (1e4 rad/s^2 over 4000 steps: about 90 refactorings) makes a segment that refactored at its own start
    differ (measured 1e-9 of the amplitude)."""
    import importlib

    from rotor_core.params import RotorParams
    from rotor_core.simulate import Simulation

    simulate = importlib.import_module("rotor_core.simulate")  # the module (the package exports a function too)

    p = RotorParams.preset(
        "passive", speed_rpm=3000.0, angular_accel_rad_s2=1e4, final_speed_rpm=20000.0, unbalance_kgm=1e-5
    )

    def run(segment):
        monkeypatch.setattr(simulate, "SEGMENT_STEPS", segment)
        sim = Simulation(p, record="all")
        return sim.advance(4000).values

    one = run(10**9)
    assert np.array_equal(run(333), one)


@pytest.mark.parametrize("w_h", [0.05, 0.2, 0.6])
def test_newmark_period_error_is_the_trapezoidal_rules_closed_form(w_h):
    """An undamped oscillator (w = 2 pi 10 rad/s) stepped by the kernel with the project's default Newmark
    constants (``RotorParams``: average acceleration, beta 1/4, gamma 1/2), started at x = 1 at rest. The
    average-acceleration step maps each step to a rotation by exactly 2 arctan(w h / 2) with no amplitude
    change (Hughes, *The Finite Element Method*, 2000, sec. 9.3), so x_n = cos(n * 2 arctan(w h / 2)): the
    period is stretched by (w h / 2) / arctan(w h / 2) = 1 + (w h)^2 / 12 + O(h^4), second order. Checked
    over 200 periods to 1e-9, and the stretch against its series. Catches: beta 0.3 (amplitude decay and
    another period), gamma above 1/2 (numerical damping), a first-order step."""
    p = RotorParams()
    w = 2 * np.pi * 10.0
    h = w_h / w
    n = int(round(200 * 2 * np.pi / w_h))
    M, K = np.array([[2.0]]), np.array([[2.0 * w * w]])
    t, x, _, _ = _run(M, np.zeros((1, 1)), K, np.array([1.0]), n, h, beta=p.newmark_beta, gamma=p.newmark_gamma)
    rotation = 2 * np.arctan(w_h / 2)
    steps = np.round(t / h)  # the recorder keeps the state after each step
    assert np.max(np.abs(x[:, 0] - np.cos(steps * rotation))) < 1e-9
    stretch = w_h / rotation
    assert stretch - 1 == pytest.approx(w_h**2 / 12, rel=w_h**2 / 5 + 1e-9)
