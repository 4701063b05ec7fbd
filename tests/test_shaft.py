"""Timoshenko shaft elements against analytic results."""

import numpy as np
import pytest
import scipy.linalg

from rotor_core import RotorParams, shaft_modes
from rotor_core.elements.shaft import assemble_shaft, element_matrices, hollow_section, simply_supported_timoshenko_hz

P = RotorParams.preset("paper")


def _shaft(ne):
    return assemble_shaft(
        P.length_m, ne, P.inner_radius_m, P.outer_radius_m, P.youngs_modulus_pa, P.poisson, P.density_kg_m3
    )


def _pinned_frequencies(ne):
    sh = _shaft(ne)
    n = sh.n_dof
    fixed = [0, 1, n - 4, n - 3]  # x, y at both end nodes; rotations free
    keep = np.setdiff1d(np.arange(n), fixed)
    w2 = scipy.linalg.eigh(sh.stiffness[np.ix_(keep, keep)], sh.mass[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(w2) / (2 * np.pi), sh.section


def test_element_stiffness_matches_closed_form():
    sec = hollow_section(P.inner_radius_m, P.outer_radius_m, P.poisson)
    L, E = 0.07, P.youngs_modulus_pa
    e = element_matrices(L, sec, E, P.poisson, P.density_kg_m3)
    G = E / (2 * (1 + P.poisson))
    phi = 12 * E * sec.second_moment_m4 / (sec.shear_coefficient * G * sec.area_m2 * L**2)
    k = E * sec.second_moment_m4 / (L**3 * (1 + phi))
    closed = k * np.array(
        [
            [12, 6 * L, -12, 6 * L],
            [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
            [-12, -6 * L, 12, -6 * L],
            [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
        ]
    )
    xz = [0, 3, 4, 7]  # (x, psi) plane: psi = dx/dz
    np.testing.assert_allclose(e.stiffness[np.ix_(xz, xz)], closed, rtol=1e-10)
    yz = [1, 2, 5, 6]  # (y, phi) plane: phi = -dy/dz flips the rotation signs
    sign = np.array([1, -1, 1, -1])
    np.testing.assert_allclose(e.stiffness[np.ix_(yz, yz)], closed * np.outer(sign, sign), rtol=1e-10)
    assert np.allclose(e.gyroscopic, -e.gyroscopic.T)
    # total translational mass of the element and its weight
    assert np.isclose(-e.gravity[[1, 5]].sum(), P.density_kg_m3 * sec.area_m2 * L)


@pytest.mark.parametrize("mode,rel", [(1, 3e-4), (2, 2e-3), (3, 6e-3)])
def test_simply_supported_frequencies_match_timoshenko_formula(mode, rel):
    f, sec = _pinned_frequencies(20)
    exact = simply_supported_timoshenko_hz(mode, P.length_m, sec, P.youngs_modulus_pa, P.poisson, P.density_kg_m3)
    fe = f[2 * (mode - 1)]  # x and y planes give each frequency twice
    assert np.isclose(f[2 * mode - 1], fe, rtol=1e-9)
    assert fe == pytest.approx(exact, rel=rel)
    assert fe >= exact * (1 - 1e-9)  # consistent FE converges from above


def _pinned_errors(shear_coefficient):
    errs = []
    for ne in (4, 8, 16):
        sh = assemble_shaft(
            P.length_m,
            ne,
            P.inner_radius_m,
            P.outer_radius_m,
            P.youngs_modulus_pa,
            P.poisson,
            P.density_kg_m3,
            shear_coefficient,
        )
        n = sh.n_dof
        keep = np.setdiff1d(np.arange(n), [0, 1, n - 4, n - 3])
        w2 = scipy.linalg.eigh(sh.stiffness[np.ix_(keep, keep)], sh.mass[np.ix_(keep, keep)], eigvals_only=True)
        exact = simply_supported_timoshenko_hz(
            2, P.length_m, sh.section, P.youngs_modulus_pa, P.poisson, P.density_kg_m3
        )
        errs.append((np.sqrt(w2[2]) / (2 * np.pi) - exact) / exact)
    return np.array(errs)


def test_simply_supported_error_falls_with_mesh():
    # With this tube's shear flexibility the element converges at second order; in the slender
    # (Euler-Bernoulli) limit, an enormous shear coefficient, the cubic element's fourth order comes back.
    errs = _pinned_errors(None)
    assert np.all(errs > 0) and np.all(errs[:-1] / errs[1:] > 3.8)
    slender = _pinned_errors(1e6)
    assert np.all(slender > 0) and np.all(slender[:-1] / slender[1:] > 14.0)
    # shear matters for this stubby tube: Euler-Bernoulli would be clearly higher
    f, sec = _pinned_frequencies(20)
    EI = P.youngs_modulus_pa * sec.second_moment_m4
    eb = (np.pi / P.length_m) ** 2 * np.sqrt(EI / (P.density_kg_m3 * sec.area_m2)) / (2 * np.pi)
    assert eb > 1.02 * f[0]


@pytest.mark.parametrize("end_stiffness", [0.0, 1.5e6])
def test_free_and_spring_supported_frequencies_converge(end_stiffness):
    f = [
        shaft_modes(RotorParams.preset("paper", n_elements=ne), end_stiffness, 0.0).frequencies_hz
        for ne in (5, 10, 20, 40)
    ]
    flex = [fi[fi > 1.0][:6] for fi in f]
    d1 = np.abs(flex[1] - flex[0])
    d2 = np.abs(flex[2] - flex[1])
    d3 = np.abs(flex[3] - flex[2])
    assert np.all(d2 / d3 > 3.5) and np.all(d1 / d2 > 2.5)  # second-order convergence
    assert np.all(d3 / flex[3] < 5e-3)
    if end_stiffness == 0.0:
        assert np.allclose(f[-1][:4], 0.0)  # two translations, two tilts


def test_gyroscopic_splitting_forward_up_backward_down():
    p = RotorParams.preset("paper")
    base = shaft_modes(p, 1.5e6, 0.0)
    lo, hi = shaft_modes(p, 1.5e6, 10000.0), shaft_modes(p, 1.5e6, 30000.0)

    # the conical (tilting) rigid-body pair on the springs is the most gyroscopic
    def pair(m, f0):
        sel = [i for i, f in enumerate(m.frequencies_hz) if abs(f - f0) < 0.5 * f0]
        fw = [m.frequencies_hz[i] for i in sel if m.whirl[i] == "forward"]
        bw = [m.frequencies_hz[i] for i in sel if m.whirl[i] == "backward"]
        return min(fw, key=lambda f: abs(f - f0)), min(bw, key=lambda f: abs(f - f0))

    f0 = base.frequencies_hz[base.frequencies_hz > 1][2]  # the second (tilting) mode pair
    fw1, bw1 = pair(lo, f0)
    fw2, bw2 = pair(hi, f0)
    assert fw2 > fw1 > f0 > bw1 > bw2
    # split grows with speed
    assert (fw2 - bw2) > 2 * (fw1 - bw1)
