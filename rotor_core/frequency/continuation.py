"""Frequency-response curves by pseudo-arclength continuation of the harmonic balance, with folds and stability.

The branch is followed in x = (c / c_0, lambda / span): c the link coordinates' harmonics, lambda the
parameter (f_base [Hz], the base amplitude A [m] or the speed [rpm]) scaled by the range asked for, c_0 the
largest harmonic at the start. Each step
predicts along the tangent (the null vector of [dr/dc, dr/dlambda]) and corrects by Newton on the residual plus
the arclength condition; the step grows after an easy correction, halves after a failed one. A fold is where
the tangent's lambda component changes sign; it is located by linear interpolation between the two points.

Stability of each point: the eigenvalues of the linearisation about the harmonic-balance solution with the
links' tangent averaged over the torus (:func:`averaged_stability`). That is the closed-clearance
linearisation of ``modal`` taken at the actual orbit: it sees the skew ring's circulatory instability, and
any mode the orbit's mean contact stiffness destabilises; it does not see parametric (Floquet) instability from
the tangent's variation along the orbit. Curves are cross-checked by Newmark runs started from their states
(tests).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .harmonic_balance import HarmonicBalance, HBSolution, _grid_forces

PARAMETERS = {"f_base": "base_frequency_hz", "amplitude": "base_amplitude_m", "speed": "speed_rpm"}


@dataclass
class CurvePoint:
    value: float  # the parameter [Hz, m or rpm]
    solution: HBSolution
    tangent_dlam: float  # the tangent's parameter component (its sign change marks a fold)
    iterations: int


@dataclass
class Curve:
    parameter: str
    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)  # [{value, index}]
    stopped: str = ""  # why the continuation ended early (empty: it reached the end)
    wall_s: float = 0.0


def _lin(hb: HarmonicBalance, parameter: str, value: float):
    if parameter == "f_base":
        return hb.linear_parts(f_base_hz=value)
    if parameter == "amplitude":
        return hb.linear_parts(amplitude_m=value)
    return hb.linear_parts(speed_rpm=value)


def continuation(
    hb: HarmonicBalance,
    parameter: str,
    start: float,
    stop: float,
    max_step: float = 1 / 150,
    max_arc: float = 0.25,
    min_step: float = 1e-5,
    max_points: int = 2000,
    tol: float = 1e-9,
    progress=None,
) -> Curve:
    """Follow the branch from ``start`` to ``stop`` (the parameter's SI unit). A step moves the parameter by at
    most ``max_step`` of the range (1 / 150: at least 150 points) and the response by at most ``max_arc`` of the
    start's largest harmonic; it shrinks when the corrector struggles. ``progress(fraction)`` after each
    point."""
    if parameter not in PARAMETERS:
        raise ValueError(f"parameter: one of {', '.join(PARAMETERS)}, got {parameter!r}")
    t0 = time.perf_counter()
    span = stop - start
    if span == 0:
        raise ValueError("continuation: start and stop are equal")
    lin = _lin(hb, parameter, start)
    first = hb.solve(lin, tol=tol)
    # the harmonics are measured in units of the start's largest one: a change of the response by its own
    # size weighs as much as the whole parameter range
    scale_c = max(float(np.max(np.abs(first.c))), hb.system.clearance_m, 1e-9)
    curve = Curve(parameter)
    if not first.converged:
        curve.stopped = f"no solution at the start ({start:g}): Newton did not converge (residual {first.residual:.2g})"
        return curve
    x = np.append(first.c / scale_c, 0.0)  # lambda scaled: 0 at start, 1 at stop
    tangent = None
    ds = max_step / 4
    curve.points.append(CurvePoint(start, first, 1.0, first.iterations))

    def lam_of(z: float) -> float:
        return start + z * span

    def system(xv: np.ndarray):
        """Residual (scaled by the clearance) and its Jacobian in x, with the linear parts at lambda."""
        lam = lam_of(xv[-1])
        lin = _lin(hb, parameter, lam)
        r, J = hb.residual(xv[:-1] * scale_c, lin)
        eps = 1e-6
        lin2 = _lin(hb, parameter, lam_of(xv[-1] + eps))
        r2, _ = hb.residual(xv[:-1] * scale_c, lin2, jacobian=False)
        dr = (r2 - r) / eps
        return r / scale_c, np.hstack([J, dr[:, None] / scale_c]), lin

    _, Jx, _ = system(x)
    while len(curve.points) < max_points:
        tangent = _null_vector(Jx, tangent)
        accepted = False
        # the step is limited twice: by the parameter resolution asked for (max_step of the range) and by how
        # far the response may move in one step (max_arc, in units of the start's largest harmonic)
        ds = min(ds, max_arc, max_step / max(abs(tangent[-1]), 1e-12))
        while ds >= min_step:
            xp = x + ds * tangent
            xc, ok, its, lin, Jc = _correct(system, xp, tangent, tol)
            if ok:
                accepted = True
                break
            ds /= 2
        if not accepted:
            curve.stopped = f"the step fell below {min_step:g} at {lam_of(x[-1]):.6g} (no convergence)"
            break
        sol = HBSolution(hb, lin, xc[:-1] * scale_c, True, its, 0.0)
        r, _ = hb.residual(sol.c, lin, jacobian=False)
        sol.residual = float(np.max(np.abs(r))) / scale_c
        # the tangent at the new point (from the corrector's last Jacobian), oriented along the direction of
        # travel: its parameter component changes sign at a fold
        tn = _null_vector(Jc, tangent)
        prev = curve.points[-1]
        if tn[-1] * prev.tangent_dlam < 0 and len(curve.points) > 1:
            w = prev.tangent_dlam / (prev.tangent_dlam - tn[-1])
            curve.folds.append(dict(value=lam_of(x[-1] + w * (xc[-1] - x[-1])), index=len(curve.points)))
        curve.points.append(CurvePoint(lam_of(xc[-1]), sol, float(tn[-1]), its))
        x, tangent, Jx = xc, tn, Jc
        ds = ds * (1.6 if its <= 3 else 1.0 if its <= 6 else 0.5)
        if progress:
            progress(min(max(xc[-1], 0.0), 1.0))
        if xc[-1] >= 1.0 or xc[-1] < -0.05:
            break
    curve.wall_s = time.perf_counter() - t0
    return curve


def _null_vector(J: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """Unit null vector of the N x (N+1) Jacobian, oriented like ``previous`` (or with increasing lambda)."""
    n = J.shape[0]
    A = np.vstack([J, (previous if previous is not None else np.eye(n + 1)[-1])[None, :]])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    t = np.linalg.solve(A, b)
    t /= np.linalg.norm(t)
    ref = previous if previous is not None else np.eye(n + 1)[-1]
    return t if t @ ref >= 0 else -t


def _correct(system, xp: np.ndarray, tangent: np.ndarray, tol: float, max_iter: int = 10):
    """Newton on (r(x) = 0, tangent . (x - xp) = 0); (x, converged, iterations, linear parts, Jacobian at x).
    Converged when the residual (in units of the start's largest harmonic) is below ``tol``."""
    x = xp.copy()
    lin, Jx = None, None
    for it in range(1, max_iter + 1):
        r, Jx, lin = system(x)
        if np.max(np.abs(r)) < tol and it > 1:
            return x, True, it - 1, lin, Jx
        F = np.append(r, tangent @ (x - xp))
        A = np.vstack([Jx, tangent[None, :]])
        try:
            dx = np.linalg.solve(A, -F)
        except np.linalg.LinAlgError:
            return x, False, it, lin, Jx
        if not np.all(np.isfinite(dx)):
            return x, False, it, lin, Jx
        x += dx
    return x, False, max_iter, lin, Jx


def averaged_stability(sol: HBSolution) -> dict:
    """Eigenvalues of the model linearised about the solution with the links' tangent averaged over the torus:
    ``{stable, growth_rate_1_s, mode_hz, whirl}`` of the least stable mode (growth rate = max Re(lambda)) and
    ``unstable``: every growing mode, fastest first."""
    from ..modal import modes_of

    hb = sol.hb
    s = hb.system
    n_u, n_c = hb.n_u, hb.lattice.n_coefficients
    u = hb.gamma @ sol.c.reshape(n_u, n_c).T
    _, dg = _grid_forces(hb.groups, hb.law_data, u, hb.shaft_angles, n_u)
    T = -dg.mean(axis=0)  # the links' stiffness averaged over the torus
    K = s.stiffness + hb.S.T @ T @ hb.S
    rpm = hb.p.speed_rpm
    modes = modes_of(
        s.mass,
        s.damping + rpm * 2 * np.pi / 60 * s.gyroscopic,
        K,
        s.dofs.shaft_indices("x"),
        s.dofs.shaft_indices("y"),
        rpm,
    )
    lam = modes.eigenvalues
    j = int(np.argmax(lam.real))
    rate = float(lam[j].real)
    scale = max(float(np.max(np.abs(lam))), 1.0)
    unstable = [
        dict(freq_hz=float(abs(lam[i].imag) / (2 * math.pi)), growth_rate_1_s=float(lam[i].real), whirl=modes.whirl[i])
        for i in np.argsort(-lam.real)
        if lam[i].real > 1e-9 * scale
    ]
    return dict(
        stable=not unstable,
        growth_rate_1_s=rate,
        mode_hz=float(abs(lam[j].imag) / (2 * math.pi)),
        whirl=modes.whirl[j] if j < len(modes.whirl) else None,
        unstable=unstable,
    )


def sweep(
    hb: HarmonicBalance, parameter: str, values, tol: float = 1e-10, progress=None, after: Curve | None = None
) -> Curve:
    """Natural-parameter continuation: solve at each value in turn, starting from the previous two solutions'
    secant extrapolation. A fold between two values shows as a jump (the solution moves by more than half its
    size from the prediction) and is listed in ``folds`` with ``jump=True``: the arclength
    :func:`continuation` follows the branch through it. ``after``: a curve this one continues (its last two
    solutions start the secant)."""
    if parameter not in PARAMETERS:
        raise ValueError(f"parameter: one of {', '.join(PARAMETERS)}, got {parameter!r}")
    t0 = time.perf_counter()
    curve = Curve(parameter)
    prev: list = [(pt.value, pt.solution.c) for pt in (after.points if after else []) if pt.solution.converged][-2:]
    values = [float(v) for v in values]
    for i, v in enumerate(values):
        lin = _lin(hb, parameter, v)
        guess = None
        if len(prev) == 1:
            guess = prev[-1][1]
        elif len(prev) >= 2:
            (v1, c1), (v2, c2) = prev[-2], prev[-1]
            guess = c2 + (c2 - c1) * (v - v2) / (v2 - v1) if v2 != v1 else c2
        sol = hb.solve(lin, guess=guess, tol=tol)
        if not sol.converged and guess is not None:
            sol = hb.solve(lin, tol=tol)  # from the linear guess instead
        if guess is not None and sol.converged:
            size = max(float(np.max(np.abs(sol.c))), 1e-300)
            if np.max(np.abs(sol.c - guess)) > 0.5 * size:
                curve.folds.append(dict(value=0.5 * (v + prev[-1][0]), index=len(curve.points), jump=True))
        curve.points.append(CurvePoint(v, sol, 1.0, sol.iterations))
        if sol.converged:
            prev = (prev + [(v, sol.c)])[-2:]
        if progress:
            progress((i + 1) / len(values))
    curve.wall_s = time.perf_counter() - t0
    return curve
