"""Nonlinear static equilibrium under gravity: the shaft sags into the bearing clearance."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import CoupledSystem


@dataclass(frozen=True)
class StaticState:
    displacement: np.ndarray        # X [m, rad], every DOF
    bearing_forces: np.ndarray      # (2, 2): force of each bearing on the shaft (left, right) x (X, Y) [N]
    residual_n: float               # |K X - S^T g - F|, max-norm [N]
    iterations: int


def bearing_forces(system: CoupledSystem, X: np.ndarray, cage_angle: float) -> np.ndarray:
    r = system.selection @ X
    return np.array([system.bearing.force(r[0], r[1], cage_angle), system.bearing.force(r[2], r[3], cage_angle)])


def bearing_tangent(system: CoupledSystem, X: np.ndarray, cage_angle: float, averaged: bool) -> np.ndarray:
    """4x4 block-diagonal stiffness of the two bearings on S X [N/m]."""
    r = system.selection @ X
    f = system.bearing.mean_tangent if averaged else system.bearing.tangent
    T = np.zeros((4, 4))
    T[:2, :2] = f(r[0], r[1], cage_angle)
    T[2:, 2:] = f(r[2], r[3], cage_angle)
    return T


def static_equilibrium(system: CoupledSystem, tol_n: float = 1e-9, max_iter: int = 100) -> StaticState:
    """Solve ``K X - S^T g(S X) = F_gravity`` by damped Newton.

    Inside the clearance a shaft carried by one ball can slide sideways freely (the Jacobian is singular
    there), so each Newton step is the minimum-norm least-squares step: directions the equations do not fix
    keep their initial (centred) value.
    """
    K, S, F = system.stiffness, system.selection, system.gravity_load
    cage = system.cage_angle0_rad
    scale = max(np.abs(F).sum(), 1.0)
    # Start from a linear solve with stiff bearings, shaft lowered by the clearance along gravity.
    k_guess = 1e8
    X = np.linalg.solve(K + k_guess * S.T @ S, F)
    ss = system.dofs.shaft_slice
    if F[ss].sum() < 0:
        X[ss.start + 1:ss.stop:4] -= system.bearing.clearance_m

    def residual(X):
        return K @ X - S.T @ np.concatenate(bearing_forces(system, X, cage)) - F

    R = residual(X)
    it = 0
    for it in range(1, max_iter + 1):
        if np.max(np.abs(R)) < tol_n * scale:
            break
        J = K + S.T @ bearing_tangent(system, X, cage, averaged=False) @ S
        dX = scipy.linalg.lstsq(J, -R, lapack_driver="gelsd")[0]
        step, r0 = 1.0, np.linalg.norm(R)
        while step > 1e-6:
            Xn = X + step * dX
            Rn = residual(Xn)
            if np.linalg.norm(Rn) < r0:
                break
            step *= 0.5
        X, R = Xn, Rn
    else:
        raise RuntimeError(f"static equilibrium did not converge: residual {np.max(np.abs(R)):.3g} N")
    return StaticState(X, bearing_forces(system, X, cage), float(np.max(np.abs(R))), it)
