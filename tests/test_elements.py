"""The element seam: DOF map, assembly from elements, and a second link law through its own compiled kernel."""

import numpy as np
import pytest
import scipy.special

from rotor_core import RotorParams, build_system
from rotor_core.assembly import DofMap
from rotor_core.elements import Body, LinkSet
from rotor_core.elements.cubic_spring import CubicSpring
from rotor_core.elements.protocol import stacked_data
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


def test_cubic_twin_matches_reference():
    link = CubicSpring(["a.x", "a.y"], [None, "b.y"], 2e5, 3e13)
    law = link.compiled()
    params, work = stacked_data([law])
    r = np.array([3e-4, -7e-4])
    g, dg = np.empty(2), np.zeros((2, 2))
    law.prepare(0.0, 0.0, params, work)
    law.force(r, params, work, g, dg)
    np.testing.assert_allclose(g, link.force(r, 0.0, 0.0), rtol=1e-14)
    np.testing.assert_allclose(-dg, link.tangent(r, 0.0, 0.0), rtol=1e-14)


def test_second_law_runs_in_its_own_kernel_with_the_exact_duffing_period():
    """m x'' + k1 x + k3 x^3 = 0 from rest at amplitude A: the period is 4 K(m) / sqrt(w0^2 + a A^2) with
    a = k3 / m and elliptic parameter m = a A^2 / (2 (w0^2 + a A^2)). A kernel that ignored the cubic term,
    or called the bearing law instead, would give the linear period (30% off here)."""
    mass, k1, k3, amp = 2.0, 8e5, 4e13, 2e-4
    link = CubicSpring(["m.x"], [None], k1, k3)
    groups = LinkSet([link]).compiled_groups()
    kernel = kernel_for(groups)
    from rotor_core import kernel as default

    assert kernel is not default.run_chunk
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
    st, done, nrec, _ = kernel(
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


def test_paper_preset_uses_the_default_kernel():
    from rotor_core import Simulation
    from rotor_core import kernel as default

    sim = Simulation(RotorParams.preset("paper"))
    assert sim._kernel is default.run_chunk
