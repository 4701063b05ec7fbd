"""Hertzian ball bearing: load-deflection, clearance, tangent, and the compiled kernel against the reference."""

import numpy as np
import pytest

from rotor_core.elements.ball_bearing import BallBearing

B = BallBearing(n_balls=8, clearance_m=20e-6, contact_stiffness=7.05e9, damping=300.0, b_n=3.2)


def direct_force(dx, dy, cage):
    fx = fy = 0.0
    for i in range(8):
        th = cage + 2 * np.pi * i / 8
        d = dx * np.cos(th) + dy * np.sin(th) - 20e-6
        if d > 0:
            fx -= 7.05e9 * d**1.5 * np.cos(th)
            fy -= 7.05e9 * d**1.5 * np.sin(th)
    return np.array([fx, fy])


def test_single_ball_load_deflection_is_hertz():
    # ball 7 of 8 at 270 degrees (straight down) when the cage angle is 0 (i = 6: 6 * 45 = 270)
    for delta in (1e-6, 4e-6, 7e-6):  # neighbours at 225/315 deg stay clear below ~8 um
        f = B.contact_force(0.0, -(20e-6 + delta), 0.0)
        assert f[1] == pytest.approx(7.05e9 * delta**1.5, rel=1e-12)
        assert abs(f[0]) < 1e-9 * f[1]


def test_force_matches_direct_sum_and_is_zero_in_clearance():
    rng = np.random.default_rng(1)
    for _ in range(50):
        dx, dy = rng.uniform(-40e-6, 40e-6, 2)
        cage = rng.uniform(0, 2 * np.pi)
        np.testing.assert_allclose(B.contact_force(dx, dy, cage), direct_force(dx, dy, cage), rtol=1e-12, atol=1e-12)
    for r in (0.0, 5e-6, 19.99e-6):
        for ang in np.linspace(0, 2 * np.pi, 13):
            assert np.all(B.contact_force(r * np.cos(ang), r * np.sin(ang), 0.3) == 0.0)


def test_force_is_restoring_and_varies_with_cage_angle():
    f = [B.contact_force(0.0, -30e-6, c) for c in np.linspace(0, 2 * np.pi / 8, 9)]
    assert all(fi[1] > 0 for fi in f)
    fy = np.array([fi[1] for fi in f])
    assert fy.max() / fy.min() > 1.05  # VC: stiffness changes with the ball positions
    assert fy[0] == pytest.approx(fy[-1], rel=1e-12)  # periodic over one ball pass


def test_tangent_is_the_derivative():
    for dx, dy, cage in [(3e-6, -28e-6, 0.1), (-25e-6, 10e-6, 1.0), (20e-6, 20e-6, 2.0)]:
        h = 1e-10
        num = np.column_stack(
            [
                (B.contact_force(dx + h, dy, cage) - B.contact_force(dx - h, dy, cage)) / (2 * h),
                (B.contact_force(dx, dy + h, cage) - B.contact_force(dx, dy - h, cage)) / (2 * h),
            ]
        )
        np.testing.assert_allclose(-num, B.contact_tangent(dx, dy, cage), rtol=1e-5, atol=1.0)


def test_compiled_twin_matches_reference_for_two_stacked_bearings():
    """The integrator's compiled law (both bearings stacked in one call, cages at their own angles) equals the
    numpy reference link by link: force and Jacobian."""
    from rotor_core.elements import LinkSet
    from rotor_core.elements.protocol import stacked_data

    left = BallBearing(8, 20e-6, 7.05e9, 300.0, 3.2, cage_angle0_rad=0.0, side="left", node=0)
    right = BallBearing(8, 25e-6, 5e9, 300.0, 3.2, cage_angle0_rad=0.4, side="right", node=20)
    links = LinkSet([left, right])
    (law,) = links.compiled_groups()
    assert law.instances == 2
    params, work = stacked_data([law])
    rng = np.random.default_rng(2)
    for _ in range(30):
        r = rng.uniform(-40e-6, 40e-6, 4)
        angle = rng.uniform(-10, 10)
        g = np.empty(4)
        dg = np.zeros((4, 4))
        law.prepare(0.0, angle, params, work)
        law.force(r, params, work, g, dg)
        np.testing.assert_allclose(g, links.force(r, 0.0, angle), rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(-dg, links.tangent(r, 0.0, angle), rtol=1e-10, atol=1e-3)
