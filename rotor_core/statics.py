"""Nonlinear static equilibrium under gravity: the shaft sags into the bearing clearance."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import CoupledSystem
from .params import ModelError


@dataclass(frozen=True)
class StaticState:
    displacement: np.ndarray  # X [m, rad], every DOF
    bearing_forces: np.ndarray  # (links, 2): force of each bearing on the shaft (left, right) x (X, Y) [N]
    residual_n: float  # |K X - S^T g - F|, max-norm [N]
    iterations: int


def link_tangent(system: CoupledSystem, X: np.ndarray, averaged: bool) -> np.ndarray:
    """Block-diagonal stiffness of the links on S X at t = 0 [N/m] (``averaged``: over each law's own period,
    e.g. a ball pass)."""
    return system.links.tangent(system.selection @ X, 0.0, 0.0, averaged)


def static_stiffness(system: CoupledSystem) -> np.ndarray:
    """The structure's stiffness the static load meets: ``K + Omega N`` at the system's starting speed."""
    return system.stiffness_at(system.speed.omega0)


def static_equilibrium(system: CoupledSystem, tol_n: float = 1e-9, max_iter: int = 100) -> StaticState:
    """Solve ``K X - S^T g(S X) = F_gravity`` by damped Newton.

    K is the stiffness at the system's starting speed (``K + Omega N``): rotating damping turns a spinning
    shaft's sag partly sideways, since the shaft sees the constant load rotate backwards through its material.

    Inside the clearance a shaft carried by one ball can slide sideways freely (the Jacobian is singular
    there), so each Newton step is the minimum-norm least-squares step: directions the equations do not fix
    keep their initial (centred) value.
    """
    K, S, F = static_stiffness(system), system.selection, system.gravity_load
    scale = max(np.abs(F).sum(), 1.0)
    # Start from a linear solve with stiff bearings, shaft lowered by the clearance along gravity.
    k_guess = 1e8
    X = np.linalg.solve(K + k_guess * S.T @ S, F)
    ss = system.dofs.shaft_slice
    if F[ss].sum() < 0:
        X[system.dofs.shaft_indices("y")] -= system.clearance_m

    def residual(X):
        return K @ X - S.T @ system.link_forces(X) - F

    R = residual(X)
    it = 0
    k_max = float(np.max(np.abs(K)))
    for it in range(1, max_iter + 1):  # noqa: B007 (it is the iteration count reported)
        # the residual a solve can reach is round-off of K X: a model with stiff springs (1e12 N/m bearings) sits
        # above tol_n x load however exact its solve; 1e-14 |K| |X| is below tol_n x load for the paper's machine
        floor = 1e-14 * k_max * float(np.max(np.abs(X)))
        if np.max(np.abs(R)) < max(tol_n * scale, floor):
            break
        J = K + S.T @ link_tangent(system, X, averaged=False) @ S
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
        raise ModelError(
            f"static equilibrium did not converge (residual {np.max(np.abs(R)):.3g} N): the parameters do not hold "
            "the rotor up (support or ring stiffness, contact stiffness or gravity out of proportion)"
        )
    X = centre_free_directions(system, X)
    R = residual(X)
    return StaticState(X, system.link_forces(X).reshape(-1, 2), float(np.max(np.abs(R))), it)


def centre_free_directions(system: CoupledSystem, X: np.ndarray, rcond: float = 1e-10) -> np.ndarray:
    """Fix the directions the static equations leave free by centring the links along them.

    A shaft carried by one ball in each bearing can slide sideways and tilt in the clearance at no cost: the
    Jacobian has a null space (the shaft's rigid X translation and XZ tilt), and where Newton leaves it along
    that space is round-off of the least-squares solver (0.09 um of tilt was seen, different on another
    LAPACK). Here the state is moved along the null space so the link coordinates' components in it vanish
    (each shaft end centred on its outer ring), which leaves the residual unchanged to first order and makes
    the equilibrium the same on every machine."""
    S = system.selection
    J = static_stiffness(system) + S.T @ link_tangent(system, X, averaged=False) @ S
    N = scipy.linalg.null_space(J, rcond=rcond)
    if N.shape[1] == 0:
        return X
    c = np.linalg.lstsq(S @ N, -(S @ X), rcond=None)[0]
    return X + N @ c


def static_report(system: CoupledSystem, state: StaticState) -> dict:
    """The equilibrium in numbers (JSON form of ``statics --json``): per shaft node, per bearing station (in
    the model's order; the paper's: left, right). A station without an outer ring or a support reports None
    there; ball loads are per ball of a ball bearing, None for a linear one."""
    X = state.displacement
    d = system.dofs
    r = system.selection @ X
    link_of = {}
    for link, sl in zip(system.links.links, system.links.slices):
        link_of[getattr(link, "side", None)] = (link, sl)

    def body(key: str, kind: str, comp: str):
        name = f"{kind}_{key}.{comp}"
        return float(X[d.index(name)]) if name in d else None

    keys = [k for k, _ in system.stations]
    loads, relative = [], []
    for k in keys:
        link, sl = link_of.get(k, (None, None))
        if link is not None and hasattr(link, "ball_loads"):
            rr = r[sl]
            loads.append(link.ball_loads(rr[0], rr[1], link.cage_angle(0.0)).tolist())
            relative.append(rr.tolist())
        else:
            loads.append(None)
            relative.append(None)
    return dict(
        stations=keys,
        shaft_x_m=X[d.shaft_indices("x")].tolist(),
        shaft_y_m=X[d.shaft_indices("y")].tolist(),
        ring_x_m=[body(k, "outer_ring", "x") for k in keys],
        ring_y_m=[body(k, "outer_ring", "y") for k in keys],
        support_x_m=[body(k, "support", "x") for k in keys],
        support_y_m=[body(k, "support", "y") for k in keys],
        bearing_relative_m=relative,
        ball_loads_n=loads,
        bearing_forces_n=state.bearing_forces.tolist(),
        residual_n=state.residual_n,
        iterations=state.iterations,
    )
