"""The v0.1 time-step kernel, kept verbatim for one purpose: ``bench_solver.py`` times it beside the current
kernel on the same model in the same run (issue 7: speed measured side by side). Not used by rotor_core.

Row-major band storage, 33 positional arguments, the Hertz law called directly. See rotor_core/integrate.py.
"""
import numpy as np
from numba import njit

@njit(cache=True)
def local_force(r, c0, s0, params, g, dg):
    nb = int(params[0])
    gap = params[1]
    kp = params[2]
    for p in range(r.shape[0] // 2):
        dx = r[2 * p]
        dy = r[2 * p + 1]
        fx = 0.0; fy = 0.0; kxx = 0.0; kxy = 0.0; kyy = 0.0
        for i in range(nb):
            ci = params[3 + i]
            si = params[3 + nb + i]
            c = c0 * ci - s0 * si       # cos(phase + 2 pi i / N)
            s = s0 * ci + c0 * si
            d = dx * c + dy * s - gap
            if d > 0.0:
                sq = np.sqrt(d)
                f = kp * d * sq
                k = 1.5 * kp * sq
                fx += f * c; fy += f * s
                kxx += k * c * c; kxy += k * c * s; kyy += k * s * s
        g[2 * p] = -fx
        g[2 * p + 1] = -fy
        dg[2 * p, 2 * p] = -kxx; dg[2 * p, 2 * p + 1] = -kxy
        dg[2 * p + 1, 2 * p] = -kxy; dg[2 * p + 1, 2 * p + 1] = -kyy


STATUS_OK, STATUS_DIVERGED, STATUS_NEWTON_FAILED = 0, 1, 2
# Let LLVM reassociate sums and fuse multiply-adds (vectorised band products); no 'nnan'/'ninf', so the
# divergence check for non-finite values keeps working.
_FAST = {"reassoc", "contract"}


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
def _speed(t, omega0, alpha, omega_max):
    """(Omega, dOmega/dt, angle) of the speed profile at time t."""
    if alpha <= 0.0:
        return omega0, 0.0, omega0 * t
    t_top = (omega_max - omega0) / alpha
    if t < t_top:
        return omega0 + alpha * t, alpha, omega0 * t + 0.5 * alpha * t * t
    return omega_max, 0.0, omega0 * t_top + 0.5 * alpha * t_top * t_top + omega_max * (t - t_top)


@njit(cache=True)
def _invert(A, out):
    """out = A^-1 by Gauss-Jordan elimination with partial pivoting (A is overwritten).

    Written out rather than np.linalg.inv: LAPACK through OpenBLAS starts its own threads, and two worker
    processes each running them on two cores were measured 10x slower; this is single-threaded and the same
    on every machine."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 1.0 if i == j else 0.0
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k]); p = i
        if big == 0.0:
            raise ZeroDivisionError("singular effective stiffness")
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
                out[k, j], out[p, j] = out[p, j], out[k, j]
        inv = 1.0 / A[k, k]
        for j in range(n):
            A[k, j] *= inv
            out[k, j] *= inv
        for i in range(n):
            if i != k:
                f = A[i, k]
                if f != 0.0:
                    for j in range(n):
                        A[i, j] -= f * A[k, j]
                        out[i, j] -= f * out[k, j]


@njit(cache=True)
def _factor(Mb, Cb, Gb, Kb, omega, a0, a1, bw, Ceff, Kinv, S, Z, A):
    """C_eff = C + omega G (band), K_hat^-1 (dense), Z = K_hat^-1 S^T and A = S Z for this speed."""
    n = Mb.shape[0]
    m = S.shape[0]
    Khat = np.zeros((n, n))
    for i in range(n):
        for k in range(2 * bw + 1):
            Ceff[i, k] = Cb[i, k] + omega * Gb[i, k]
            j = i + k - bw
            if 0 <= j < n:
                Khat[i, j] = Kb[i, k] + a0 * Mb[i, k] + a1 * Ceff[i, k]
    _invert(Khat, Kinv)
    for i in range(n):
        for c in range(m):
            s = 0.0
            for j in range(n):
                s += Kinv[i, j] * S[c, j]
            Z[i, c] = s
    for r in range(m):
        for c in range(m):
            s = 0.0
            for i in range(n):
                s += S[r, i] * Z[i, c]
            A[r, c] = s


@njit(cache=True)
def _solve_small(J, b):
    """Gaussian elimination with partial pivoting on a small dense system (m <= ~8); overwrites J and b."""
    m = b.shape[0]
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
def _selection_rows(S):
    """Sparse form of S (each row has a few nonzeros): (row pointers, columns, values)."""
    m, n = S.shape
    nnz = 0
    for i in range(m):
        for j in range(n):
            if S[i, j] != 0.0:
                nnz += 1
    ptr = np.zeros(m + 1, np.int64); col = np.empty(nnz, np.int64); val = np.empty(nnz)
    q = 0
    for i in range(m):
        for j in range(n):
            if S[i, j] != 0.0:
                col[q] = j; val[q] = S[i, j]; q += 1
        ptr[i + 1] = q
    return ptr, col, val


@njit(cache=True, fastmath=_FAST)
def run_chunk(n_steps, step0, h, x, v, a,
              Mb, Cb, Gb, Kb, bw,
              f0, harm_dof, harm_sin, harm_cos, harm_w,
              rot_dof, rot_u,
              omega0, alpha, omega_max,
              S, phase0, phase_ratio, nl_params, nl_state,
              beta, gamma,
              rec_idx, rec_every, rec_out, rec_t,
              limit, newton_tol, newton_max, refactor_tol):
    """Advance (x, v, a) in place by up to n_steps steps from step index step0 (t = step index * h).

    ``nl_state`` (2 x m) holds r at the last two steps (Newton's extrapolated start); it is read and updated, so
    a run split into chunks is bit-for-bit the same as one run. Records x[rec_idx] every rec_every-th step (global step index) into rec_out / rec_t. A step fails when any
    |x| (m or rad) exceeds ``limit`` or is not finite, or Newton does not reach ``newton_tol`` in newton_max.
    Returns (status, steps_done, n_recorded, total_newton_iterations).
    """
    n = x.shape[0]
    m = S.shape[0]
    a0 = 1.0 / (beta * h * h); a1 = gamma / (beta * h); a2 = 1.0 / (beta * h)
    a3 = 1.0 / (2.0 * beta) - 1.0; a4 = gamma / beta - 1.0; a5 = h * (gamma / (2.0 * beta) - 1.0)
    ramp = alpha > 0.0
    nb = 2 * bw + 1
    Ceff = np.empty_like(Cb); Kinv = np.empty((n, n))
    Z = np.empty((n, m)); A = np.empty((m, m))
    om, _, _ = _speed((step0 + 1) * h, omega0, alpha, omega_max)
    _factor(Mb, Cb, Gb, Kb, om, a0, a1, bw, Ceff, Kinv, S, Z, A)
    om_factored = om
    s_ptr, s_col, s_val = _selection_rows(S)

    # tmp1, tmp2 carry bw zeros on each side so every band row is one fixed-length product
    tmp1 = np.zeros(n + 2 * bw); tmp2 = np.zeros(n + 2 * bw); rhs = np.empty(n); xl = np.empty(n)
    r = np.empty(m); r_old = np.empty(m); r_lin = np.empty(m); g = np.empty(m); dg = np.zeros((m, m))
    res = np.empty(m); J = np.empty((m, m))
    for i in range(m):
        r[i] = nl_state[0, i]
        r_old[i] = nl_state[1, i]
    n_rec = 0
    total_it = 0
    for k in range(n_steps):
        step = step0 + k + 1
        t = step * h
        om, al, ang = _speed(t, omega0, alpha, omega_max)
        if ramp and abs(om - om_factored) > refactor_tol * max(omega_max, 1.0):
            _factor(Mb, Cb, Gb, Kb, om, a0, a1, bw, Ceff, Kinv, S, Z, A)
            om_factored = om
        # Effective load: F(t) + M (a0 x + a2 v + a3 a) + C_eff (a1 x + a4 v + a5 a), one pass over both bands.
        for i in range(n):
            tmp1[bw + i] = a0 * x[i] + a2 * v[i] + a3 * a[i]
            tmp2[bw + i] = a1 * x[i] + a4 * v[i] + a5 * a[i]
        for i in range(n):
            s = f0[i]
            for kk in range(nb):
                s += Mb[i, kk] * tmp1[i + kk] + Ceff[i, kk] * tmp2[i + kk]
            rhs[i] = s
        for q in range(harm_dof.shape[0]):
            rhs[harm_dof[q]] += harm_sin[q] * np.sin(harm_w[q] * t) + harm_cos[q] * np.cos(harm_w[q] * t)
        if rot_u != 0.0:
            c = np.cos(ang); s = np.sin(ang)
            rhs[rot_dof[0]] += rot_u * (om * om * c + al * s)
            rhs[rot_dof[1]] += rot_u * (om * om * s - al * c)
        for i in range(n):                 # x_lin = K_hat^-1 rhs
            s = 0.0
            for j in range(n):
                s += Kinv[i, j] * rhs[j]
            xl[i] = s
        for i in range(m):
            s = 0.0
            for q in range(s_ptr[i], s_ptr[i + 1]):
                s += s_val[q] * xl[s_col[q]]
            r_lin[i] = s
        # Newton on r = r_lin + A g(r), from a linear extrapolation of the last two steps.
        phase = phase0 + phase_ratio * ang
        cph = np.cos(phase); sph = np.sin(phase)
        for i in range(m):
            guess = 2.0 * r[i] - r_old[i]
            r_old[i] = r[i]
            r[i] = guess
        it = 0
        converged = m == 0
        while not converged and it < newton_max:
            it += 1
            local_force(r, cph, sph, nl_params, g, dg)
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
                # g at the final r to first order (the step is below tolerance): saves a force evaluation
                for i in range(m):
                    s = g[i]
                    for j in range(m):
                        s += dg[i, j] * res[j]
                    g[i] = s
        total_it += it
        if not converged:
            _store(nl_state, r, r_old)
            return STATUS_NEWTON_FAILED, k, n_rec, total_it
        # New state: x = x_lin + Z g; Newmark updates of a and v.
        bad = False
        for i in range(n):
            xn = xl[i]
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
            _store(nl_state, r, r_old)
            return STATUS_DIVERGED, k + 1, n_rec, total_it
    _store(nl_state, r, r_old)
    return STATUS_OK, n_steps, n_rec, total_it


@njit(cache=True)
def _store(nl_state, r, r_old):
    for i in range(r.shape[0]):
        nl_state[0, i] = r[i]
        nl_state[1, i] = r_old[i]
