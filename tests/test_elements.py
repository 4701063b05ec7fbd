"""The element seam: DOF map, assembly from elements, and a second link law through its own compiled kernel."""

from dataclasses import dataclass

import numpy as np
import pytest
import scipy.special

from rotor_core import RotorParams, build_system
from rotor_core.assembly import DofMap
from rotor_core.elements import Body, LinkSet
from rotor_core.elements.compiled import bind, evaluator_for, law_function
from rotor_core.elements.cubic_spring import CubicSpring
from rotor_core.elements.protocol import CompiledLaw, stacked_data
from rotor_core.integrate import Controls, Links, Loads, Recorder, Speed, State, Status, banded, kernel_for, sparse_rows


def test_dof_map_is_the_documented_chain_and_matrices_are_banded(paper):
    s = build_system(paper)
    d = s.dofs
    assert d.names[:4] == ["support_left.x", "support_left.y", "outer_ring_left.x", "outer_ring_left.y"]
    assert d.names[-4:] == ["outer_ring_right.x", "outer_ring_right.y", "support_right.x", "support_right.y"]
    assert d.shaft(10, "y") == d.index("shaft[10].y") == 4 + 4 * 10 + 1
    assert list(d.shaft_indices("x")[:2]) == [4, 8]
    from rotor_core.integrate import bandwidth

    assert bandwidth(s.mass, s.damping, s.gyroscopic, s.stiffness) == 7
    # link coordinates: shaft end node minus its outer ring, left then right
    rows = [(d.names[np.flatnonzero(r > 0)[0]], d.names[np.flatnonzero(r < 0)[0]]) for r in s.selection]
    assert rows[0] == ("shaft[0].x", "outer_ring_left.x") and rows[3] == ("shaft[20].y", "outer_ring_right.y")
    with pytest.raises(ValueError):
        DofMap([Body("a"), Body("a")])


def test_assembled_mass_is_every_body_once(paper):
    """Total translational mass seen by a rigid X translation: shaft + inner rings + outer rings + supports."""
    s = build_system(paper)
    e = np.zeros(s.n_dof)
    e[[i for i, n in enumerate(s.dofs.names) if n.endswith(".x")]] = 1.0
    expected = s.shaft.mass_kg + 2 * (paper.inner_ring_mass_kg + paper.outer_ring_mass_kg + paper.support_mass_kg)
    assert e @ s.mass @ e == pytest.approx(expected, rel=1e-12)
    # the weight of all of it, through the gravity load
    assert -s.gravity_load.sum() == pytest.approx(expected * paper.gravity_m_s2, rel=1e-12)


def _compiled_forces(groups: list, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """g and dg/du of the compiled laws at each row of u (shaft angle 0), as the harmonic balance evaluates them."""
    params, work = stacked_data(groups)
    g, dg = np.zeros(u.shape), np.zeros((u.shape[0], u.shape[1], u.shape[1]))
    evaluator_for(bind(groups))(np.ascontiguousarray(u), np.zeros(u.shape[0]), params, work, g, dg)
    return g, dg


def test_cubic_twin_matches_reference():
    link = CubicSpring(["a.x", "a.y"], [None, "b.y"], 2e5, 3e13)
    r = np.array([3e-4, -7e-4])
    g, dg = _compiled_forces([link.compiled()], r[None, :])
    np.testing.assert_allclose(g[0], link.force(r, 0.0, 0.0), rtol=1e-14)
    np.testing.assert_allclose(-dg[0], link.tangent(r, 0.0, 0.0), rtol=1e-14)


def test_second_law_runs_in_its_own_kernel_with_the_exact_duffing_period():
    """m x'' + k1 x + k3 x^3 = 0 from rest at amplitude A: the period is 4 K(m) / sqrt(w0^2 + a A^2) with
    a = k3 / m and elliptic parameter m = a A^2 / (2 (w0^2 + a A^2)). A kernel that ignored the cubic term,
    or called the bearing law instead, would give the linear period (30% off here)."""
    mass, k1, k3, amp = 2.0, 8e5, 4e13, 2e-4
    link = CubicSpring(["m.x"], [None], k1, k3)
    groups = LinkSet([link]).compiled_groups()
    kernel = kernel_for(groups)
    d = DofMap([Body("m", ("x",))])
    S = d.selection(link.coordinates())
    M, C, K = np.array([[mass]]), np.zeros((1, 1)), np.zeros((1, 1))
    w0 = np.sqrt(k1 / mass)
    a = k3 / mass
    period = 4 * scipy.special.ellipk(a * amp**2 / (2 * (w0**2 + a * amp**2))) / np.sqrt(w0**2 + a * amp**2)
    assert period < 0.8 * 2 * np.pi / w0  # the cubic term matters
    h = period / 2000
    n = int(round(6 * period / h))
    x, v = np.array([amp]), np.zeros(1)
    acc = np.array([link.force(x, 0, 0)[0] / mass])
    out, t = np.empty((n + 1, 1)), np.empty(n + 1)
    params, work = stacked_data(groups)
    st, done, nrec, _, _ = kernel(
        n,
        0,
        h,
        State(x, v, acc, np.vstack([x, x, x])),
        banded(M, C, np.zeros((1, 1)), K),
        Loads(np.zeros(1), np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(2, np.int64), 0.0),
        Speed(0.0, 0.0, 0.0),
        Links(*sparse_rows(S), params, work),
        Controls(0.25, 0.5, 1.0, 1.0, 1e-16, 20, 1e-3),
        Recorder(np.zeros(1, np.int64), 1, out, t),
    )
    assert st == Status.OK and done == n
    xs = out[:nrec, 0]
    up = np.flatnonzero((xs[:-1] < 0) & (xs[1:] >= 0))  # upward zero crossings, interpolated
    tc = t[up] + (0 - xs[up]) / (xs[up + 1] - xs[up]) * h
    assert np.mean(np.diff(tc)) == pytest.approx(period, rel=2e-5)
    assert np.max(np.abs(xs)) == pytest.approx(amp, rel=1e-4)  # undamped: the amplitude stays


def test_paper_model_calls_the_bearing_law_itself():
    """One group (both bearings) binds the law's own functions: no stacking wrapper on the hot path."""
    from rotor_core import Simulation
    from rotor_core.elements import ball_bearing

    sim = Simulation(RotorParams.preset("paper"))
    binding = bind(sim.system.links.compiled_groups())
    assert binding.prepare is ball_bearing._prepare and binding.force is ball_bearing._force
    assert sim._kernel is kernel_for(sim.system.links.compiled_groups())


# ---------------------------------------------------------------------- a law added from this file, not the package
# A linear anisotropic bearing, g = -K r on (x, y) per instance; params row [kxx, kxy, kyx, kyy]. It is written
# here, in a test, to show that a law needs no edit of the package: the kernel and the harmonic balance bind it.


@law_function
def _aniso_prepare(t, shaft_angle, params, work):
    pass


@law_function
def _aniso_force(r, params, work, g, dg):
    for b in range(params.shape[0]):
        i = 2 * b
        for p in range(2):
            g[i + p] = -(params[b, 2 * p] * r[i] + params[b, 2 * p + 1] * r[i + 1])
            for q in range(2):
                dg[i + p, i + q] = -params[b, 2 * p + q]


@dataclass(frozen=True)
class AnisotropicBearing:
    plus: tuple[str, str]
    stiffness_n_m: tuple[tuple[float, float], tuple[float, float]]

    def bodies(self):
        return []

    def blocks(self):
        return []

    length_scale_m = 0.0  # a linear law has no natural length

    def coordinates(self):
        return [(self.plus[0], None), (self.plus[1], None)]

    def force(self, r, t, shaft_angle):
        return -np.asarray(self.stiffness_n_m) @ r

    def tangent(self, r, t, shaft_angle, averaged=False):
        return np.asarray(self.stiffness_n_m, dtype=float)

    def compiled(self):
        return CompiledLaw(_aniso_prepare, _aniso_force, np.asarray(self.stiffness_n_m, float).reshape(1, 4), 1, 2)


def _free_vibration(links: list, dofs: DofMap, masses: np.ndarray, x0: np.ndarray, h: float, n: int):
    """Undamped free vibration of point masses held only by ``links``, from rest at x0, by the kernel."""
    groups = LinkSet(links).compiled_groups()
    S = dofs.selection([c for lk in links for c in lk.coordinates()])
    M, Z = np.diag(masses), np.zeros((len(masses), len(masses)))
    x, v = x0.astype(float).copy(), np.zeros(len(masses))
    acc = (S.T @ LinkSet(links).force(S @ x)) / masses
    out, t = np.empty((n + 1, len(masses))), np.empty(n + 1)
    params, work = stacked_data(groups)
    r0 = S @ x
    st, done, nrec, _, _ = kernel_for(groups)(
        n,
        0,
        h,
        State(x, v, acc, np.vstack([r0, r0, r0])),
        banded(M, Z, Z, Z),
        Loads(
            np.zeros(len(masses)),
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(0),
            np.zeros(0),
            np.zeros(2, np.int64),
            0.0,
        ),
        Speed(0.0, 0.0, 0.0),
        Links(*sparse_rows(S), params, work),
        Controls(0.25, 0.5, 1.0, 1.0, 1e-16, 20, 1e-3),
        Recorder(np.arange(len(masses), dtype=np.int64), 1, out, t),
    )
    assert st == Status.OK and done == n
    return t[:nrec], out[:nrec]


def _mean_period(t: np.ndarray, xs: np.ndarray) -> float:
    up = np.flatnonzero((xs[:-1] < 0) & (xs[1:] >= 0))
    tc = t[up] - xs[up] / (xs[up + 1] - xs[up]) * (t[1] - t[0])
    return float(np.mean(np.diff(tc)))


def test_a_law_from_a_test_file_runs_beside_another_in_one_kernel_and_in_the_harmonic_balance():
    """Two laws in one model, the test's own bearing law second (rows and coordinates offset by the cubic
    spring before it). Started along an eigenvector of K / m, the anisotropic mass oscillates at that mode's
    frequency and stays on the eigenvector; the cubic mass keeps the exact Duffing period. Offsets mixed up,
    or the law's kxy ignored, change the periods or tilt the orbit."""
    mass, k1, k3, amp = 2.0, 8e5, 4e13, 2e-4
    K = ((6e5, 2.5e5), (2.5e5, 3e5))
    cubic = CubicSpring(["c.x"], [None], k1, k3)
    bearing = AnisotropicBearing(("m.x", "m.y"), K)
    dofs = DofMap([Body("c", ("x",)), Body("m")])
    lam, vec = np.linalg.eigh(np.asarray(K) / mass)
    x0 = np.concatenate([[amp], 1e-4 * vec[:, 0]])
    w0, a = np.sqrt(k1 / mass), k3 / mass
    duffing = 4 * scipy.special.ellipk(a * amp**2 / (2 * (w0**2 + a * amp**2))) / np.sqrt(w0**2 + a * amp**2)
    h = duffing / 2000
    t, xs = _free_vibration([cubic, bearing], dofs, np.full(3, mass), x0, h, int(6 * 2 * np.pi / np.sqrt(lam[0]) / h))
    assert _mean_period(t, xs[:, 0]) == pytest.approx(duffing, rel=2e-5)
    newmark = 2 * np.pi / np.sqrt(lam[0]) * (1 + lam[0] * h**2 / 12)  # average acceleration's period elongation
    assert _mean_period(t, xs[:, 1]) == pytest.approx(newmark, rel=2e-5)
    off_mode = xs[:, 1:] @ vec[:, 1]
    assert np.max(np.abs(off_mode)) < 1e-9 * np.max(np.abs(xs[:, 1:]))
    # the harmonic balance's evaluation binds the same laws: equal to the reference, force and Jacobian
    links = LinkSet([cubic, bearing])
    u = np.random.default_rng(1).normal(scale=1e-4, size=(5, 3))
    g, dg = _compiled_forces(links.compiled_groups(), u)
    for row in range(len(u)):
        np.testing.assert_allclose(g[row], links.force(u[row]), rtol=1e-13)
        np.testing.assert_allclose(-dg[row], links.tangent(u[row]), rtol=1e-13)


def test_a_law_that_is_an_njit_dispatcher_is_refused_with_the_reason():
    from numba import njit

    law = CubicSpring(["c.x"], [None], 1.0, 1.0).compiled()
    with pytest.raises(TypeError, match="@law_function"):
        bind([law._replace(force=njit(lambda r, params, work, g, dg: None))])


CACHE_PROBE = r"""
import json, sys
import numpy as np
from rotor_core import RotorParams, Simulation
from rotor_core.frequency.harmonic_balance import HarmonicBalance
sim = Simulation(RotorParams.preset("paper"))
sim.advance(10)
hb = HarmonicBalance(RotorParams.preset("paper"))
hb.grid_forces(np.zeros((4, hb.n_u)))
from rotor_core.elements.compiled import bind, evaluator_for
ev = evaluator_for(bind(hb.groups))
print(json.dumps(dict(kernel=[sum(sim._kernel.stats.cache_hits.values()), sum(sim._kernel.stats.cache_misses.values())],
                      evaluator=[sum(ev.stats.cache_hits.values()), sum(ev.stats.cache_misses.values())])))
"""


def test_the_kernel_and_the_harmonic_balance_evaluation_compile_once_then_load_from_the_cache(tmp_path):
    """A second process loads both from numba's cache: no code generation and nothing that changes the cache
    key from one process to the next (a closure over an @njit dispatcher would miss every time)."""
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def probe():
        out = subprocess.run([sys.executable, "-c", CACHE_PROBE], env=env, cwd=root, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout.strip().splitlines()[-1])

    first, second = probe(), probe()
    assert first["kernel"] == [0, 1] and first["evaluator"] == [0, 1]
    assert second["kernel"] == [1, 0] and second["evaluator"] == [1, 0]


# ---------------------------------------------------------------------- a ring law added from this file


@dataclass(frozen=True)
class TwiceDampedRing:
    """A test ring law: the viscous ring's stiffness k1 with twice its damper, 2 eta k1 / (2 pi f_ref)."""

    stiffness: float
    damping: float
    side: str

    def bodies(self):
        return []

    def blocks(self):
        from rotor_core.elements import Block, two_point

        dofs = [f"outer_ring_{self.side}.{c}" for c in "xy"] + [f"support_{self.side}.{c}" for c in "xy"]
        return [
            Block(dofs, stiffness=two_point(self.stiffness * np.eye(2)), damping=two_point(self.damping * np.eye(2)))
        ]


def _refuse_stiff_loss(p):
    if p.loss_factor > 1.0:
        raise ValueError(f"twice_damped: loss_factor {p.loss_factor:g} > 1 is outside this law")


def test_a_ring_law_from_a_test_file_is_a_ring_model_with_its_own_properties():
    """Registered from here, the law is a ring_model at once: the assembly builds it (its modes are the viscous
    ring's with eta doubled, which no built-in law with this eta gives), its check refuses parameters with its
    reason, and the diverged-run explanation and the assumptions line read its entry, not a list of names."""
    from rotor_core.elements import RING_LAWS, RingLaw, register_ring_law
    from rotor_core.modal import coupled_modes
    from rotor_core.params import ModelError, assumption_text
    from rotor_core.results import divergence_explanation

    law = RingLaw(
        "twice_damped",
        lambda p, side: TwiceDampedRing(
            p.ring_stiffness, 2 * p.loss_factor * p.ring_stiffness / (2 * np.pi * p.ring_reference_hz), side
        ),
        passive=True,
        uses_reference_hz=True,
        energy="a test law that dissipates on every orbit",
        check=_refuse_stiff_loss,
    )
    register_ring_law(law)
    try:
        with pytest.raises(ValueError, match="already registered"):
            register_ring_law(law)
        p = RotorParams.preset("paper", ring_model="twice_damped", loss_factor=0.12)
        mine = coupled_modes(p)
        doubled = coupled_modes(RotorParams.preset("paper", ring_model="viscous", loss_factor=0.24))
        same_eta = coupled_modes(RotorParams.preset("paper", ring_model="viscous", loss_factor=0.12))
        np.testing.assert_allclose(mine.eigenvalues, doubled.eigenvalues, rtol=1e-9)
        assert np.max(np.abs(mine.damping_ratios[:4] - same_eta.damping_ratios[:4])) > 1e-3
        with pytest.raises(ModelError, match="outside this law"):
            RotorParams.preset("paper", ring_model="twice_damped", loss_factor=1.5).check()
        assert "a test law that dissipates on every orbit" in divergence_explanation(p)
        assert "twice_damped ring (f_ref 75 Hz)" in assumption_text(p)
    finally:
        RING_LAWS.pop("twice_damped", None)
        RotorParams.param.ring_model.objects.remove("twice_damped")
