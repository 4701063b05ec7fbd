"""Newmark time integration with Newton iterations on a few nonlinear DOFs, chunked and resumable.

The integrator knows no rotordynamics. It solves

    M a + (C + Omega(t) G) v + K x = f0 + sum_h (s_h sin(w_h t) + c_h cos(w_h t)) e_h
                                     + U (Omega^2 cos th + alpha sin th, Omega^2 sin th - alpha cos th) e_rot
                                     + S^T g(S x, phase(t))

with M, C, G, K banded (half-bandwidth ``bw``), a speed profile Omega(t) (constant or ramped), harmonic and
rotating loads, and a local nonlinear force ``g`` on the few coordinates ``r = S x``. The only physics it calls
is :func:`rotor_core.contact_kernel.local_force` (``g`` and its Jacobian for given ``r`` and phase angle), the
single seam where the bearing law enters.

Each step is implicit (Newmark, average acceleration by default). Because the nonlinearity lives in
``m = len(r)`` coordinates only, the step is solved exactly around one banded LU factorisation of the
effective stiffness ``K_hat`` made once per speed:

    x = x_lin + Z g(r),    r = S x_lin + A g(r),    Z = K_hat^-1 S^T,  A = S Z   (m x m)

Newton works on the m-vector r alone; the full state follows from one rank-m update. At constant speed the
factorisation is made once; on a speed ramp it is refreshed every step (the gyroscopic term changes).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .contact_kernel import local_force

STATUS_OK, STATUS_DIVERGED, STATUS_NEWTON_FAILED = 0, 1, 2


def to_band(A: np.ndarray, bw: int) -> np.ndarray:
    """Band storage B[i, j - i + bw] = A[i, j] for |i - j| <= bw; checks nothing is lost."""
    n = A.shape[0]
    B = np.zeros((n, 2 * bw + 1))
    for i in range(n):
        lo, hi = max(0, i - bw), min(n, i + bw + 1)
        B[i, lo - i + bw:hi - i + bw] = A[i, lo:hi]
    mask = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) > bw
    if np.any(A[mask] != 0.0):
        raise ValueError(f"matrix has entries outside half-bandwidth {bw}")
    return B


def bandwidth(*mats: np.ndarray) -> int:
    bw = 0
    for A in mats:
        i, j = np.nonzero(A)
        if i.size:
            bw = max(bw, int(np.max(np.abs(i - j))))
    return bw


@njit(cache=True)
def band_matvec(B, x, bw, out):
    n = x.shape[0]
    for i in range(n):
        lo = max(0, i - bw)
        hi = min(n, i + bw + 1)
        s = 0.0
        for j in range(lo, hi):
            s += B[i, j - i + bw] * x[j]
        out[i] = s


@njit(cache=True)
def band_lu(B, bw):
    """In-place LU (Doolittle, no pivoting) in band storage. K_hat is dominated by its SPD part (the skew
    ring and gyroscopic terms are small next to K + M / (beta h^2)), so pivoting is not needed; the caller
    checks the solve's residual once."""
    n = B.shape[0]
    for k in range(n):
        piv = B[k, bw]
        for i in range(k + 1, min(n, k + bw + 1)):
            l = B[i, k - i + bw] / piv
            B[i, k - i + bw] = l
            for j in range(k + 1, min(n, k + bw + 1)):
                B[i, j - i + bw] -= l * B[k, j - k + bw]


@njit(cache=True)
def band_solve(LU, b, bw):
    n = b.shape[0]
    for i in range(n):
        s = b[i]
        for j in range(max(0, i - bw), i):
            s -= LU[i, j - i + bw] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, min(n, i + bw + 1)):
            s -= LU[i, j - i + bw] * b[j]
        b[i] = s / LU[i, bw]


@njit(cache=True)
def _speed(t, omega0, alpha, omega_max):
    """(Omega, dOmega/dt, angle) of the speed profile at time t."""
    if alpha <= 0.0:
        return omega0, 0.0, omega0 * t
    t_top = (omega_max - omega0) / alpha
    if t < t_top:
        return omega0 + alpha * t, alpha, omega0 * t + 0.5 * alpha * t * t
    return omega_max, 0.0, omega0 * t_top + 0.5 * alpha * t_top * t_top + omega_max * (t - t_top)


@njit(cache=True)
def _factor(Mb, Cb, Gb, Kb, omega, a0, a1, bw, Ceff, Khat, S, Z, A):
    n = Mb.shape[0]
    m = S.shape[0]
    for i in range(n):
        for k in range(2 * bw + 1):
            Ceff[i, k] = Cb[i, k] + omega * Gb[i, k]
            Khat[i, k] = Kb[i, k] + a0 * Mb[i, k] + a1 * Ceff[i, k]
    band_lu(Khat, bw)
    col = np.empty(n)
    for c in range(m):
        for i in range(n):
            col[i] = S[c, i]
        band_solve(Khat, col, bw)
        for i in range(n):
            Z[i, c] = col[i]
    for r in range(m):
        for c in range(m):
            s = 0.0
            for i in range(n):
                s += S[r, i] * Z[i, c]
            A[r, c] = s


@njit(cache=True)
def _solve_small(J, b):
    """Gaussian elimination with partial pivoting on a small dense system (m <= ~8); overwrites b."""
    m = b.shape[0]
    J = J.copy()
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(J[i, k]) > abs(J[p, k]):
                p = i
        if p != k:
            for j in range(m):
                J[k, j], J[p, j] = J[p, j], J[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, m):
            l = J[i, k] / J[k, k]
            for j in range(k, m):
                J[i, j] -= l * J[k, j]
            b[i] -= l * b[k]
    for i in range(m - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, m):
            s -= J[i, j] * b[j]
        b[i] = s / J[i, i]


@njit(cache=True)
def run_chunk(n_steps, step0, h, x, v, a,
              Mb, Cb, Gb, Kb, bw,
              f0, harm_dof, harm_sin, harm_cos, harm_w,
              rot_dof, rot_u,
              omega0, alpha, omega_max,
              S, phase0, phase_ratio, nl_params,
              beta, gamma,
              rec_idx, rec_every, rec_out, rec_t,
              limit, newton_tol, newton_max):
    """Advance (x, v, a) in place by up to n_steps steps from step index step0 (t = step index * h).

    Records x[rec_idx] every rec_every-th step (global step index) into rec_out / rec_t.
    Returns (status, steps_done, n_recorded, max_newton_iterations).
    """
    n = x.shape[0]
    m = S.shape[0]
    a0 = 1.0 / (beta * h * h); a1 = gamma / (beta * h); a2 = 1.0 / (beta * h)
    a3 = 1.0 / (2.0 * beta) - 1.0; a4 = gamma / beta - 1.0; a5 = h * (gamma / (2.0 * beta) - 1.0)
    ramp = alpha > 0.0
    Ceff = np.empty_like(Cb); Khat = np.empty_like(Kb)
    Z = np.empty((n, m)); A = np.empty((m, m))
    om, _, _ = _speed((step0 + 1) * h, omega0, alpha, omega_max)
    _factor(Mb, Cb, Gb, Kb, om, a0, a1, bw, Ceff, Khat, S, Z, A)
    om_factored = om

    tmp1 = np.empty(n); tmp2 = np.empty(n); rhs = np.empty(n)
    r = np.empty(m); r_lin = np.empty(m); g = np.empty(m); dg = np.zeros((m, m))
    res = np.empty(m); J = np.empty((m, m))
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += S[i, j] * x[j]
        r[i] = s
    n_rec = 0
    max_it = 0
    for k in range(n_steps):
        step = step0 + k + 1
        t = step * h
        om, al, ang = _speed(t, omega0, alpha, omega_max)
        if ramp and om != om_factored:
            _factor(Mb, Cb, Gb, Kb, om, a0, a1, bw, Ceff, Khat, S, Z, A)
            om_factored = om
        # Effective load: F(t) + M (a0 x + a2 v + a3 a) + C_eff (a1 x + a4 v + a5 a)
        for i in range(n):
            tmp1[i] = a0 * x[i] + a2 * v[i] + a3 * a[i]
            tmp2[i] = a1 * x[i] + a4 * v[i] + a5 * a[i]
        band_matvec(Mb, tmp1, bw, rhs)
        band_matvec(Ceff, tmp2, bw, tmp1)
        for i in range(n):
            rhs[i] += tmp1[i] + f0[i]
        for q in range(harm_dof.shape[0]):
            rhs[harm_dof[q]] += harm_sin[q] * np.sin(harm_w[q] * t) + harm_cos[q] * np.cos(harm_w[q] * t)
        if rot_u != 0.0:
            c = np.cos(ang); s = np.sin(ang)
            rhs[rot_dof[0]] += rot_u * (om * om * c + al * s)
            rhs[rot_dof[1]] += rot_u * (om * om * s - al * c)
        band_solve(Khat, rhs, bw)          # rhs is now x_lin
        for i in range(m):
            s = 0.0
            for j in range(n):
                s += S[i, j] * rhs[j]
            r_lin[i] = s
        # Newton on r = r_lin + A g(r), starting from last step's r.
        phase = phase0 + phase_ratio * ang
        it = 0
        converged = m == 0
        while not converged and it < newton_max:
            it += 1
            local_force(r, phase, nl_params, g, dg)
            for i in range(m):
                s = r[i] - r_lin[i]
                for j in range(m):
                    s -= A[i, j] * g[j]
                res[i] = -s
                for j in range(m):
                    sj = 0.0
                    for q in range(m):
                        sj -= A[i, q] * dg[q, j]
                    J[i, j] = sj + (1.0 if i == j else 0.0)
            _solve_small(J, res)
            dmax = 0.0
            for i in range(m):
                r[i] += res[i]
                if abs(res[i]) > dmax:
                    dmax = abs(res[i])
            if dmax < newton_tol:
                converged = True
        if it > max_it:
            max_it = it
        if not converged:
            return STATUS_NEWTON_FAILED, k, n_rec, max_it
        if m > 0:
            local_force(r, phase, nl_params, g, dg)
        # New state: x = x_lin + Z g; Newmark updates of a and v.
        bad = False
        for i in range(n):
            xn = rhs[i]
            for j in range(m):
                xn += Z[i, j] * g[j]
            an = a0 * (xn - x[i]) - a2 * v[i] - a3 * a[i]
            v[i] = v[i] + h * ((1.0 - gamma) * a[i] + gamma * an)
            a[i] = an
            x[i] = xn
            if not (abs(xn) < limit):     # also catches NaN
                bad = True
        if step % rec_every == 0 and n_rec < rec_out.shape[0]:
            for q in range(rec_idx.shape[0]):
                rec_out[n_rec, q] = x[rec_idx[q]]
            rec_t[n_rec] = t
            n_rec += 1
        if bad:
            return STATUS_DIVERGED, k + 1, n_rec, max_it
    return STATUS_OK, n_steps, n_rec, max_it
