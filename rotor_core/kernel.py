"""The compiled time-step kernel (see :mod:`rotor_core.integrate` for the method and its arguments).

:func:`run_chunk_for` makes the kernel for one binding of link laws (:func:`rotor_core.elements.compiled.bind`):
a closure whose cells hold the bound ``prepare`` / ``force`` and the laws' source digest, compiled with
``cache=True``, so each combination of laws compiles once and later processes load it from numba's cache.
No source is generated; :func:`rotor_core.integrate.kernel_for` memoises one kernel per binding.
"""

import numpy as np
from numba import njit

from rotor_core.excitation import speed_state, unbalance_force
from rotor_core.status import Status

_FAST = {"reassoc", "contract"}


@njit(cache=True)
def _invert(A, out) -> None:
    """out = A^-1 by Gauss-Jordan elimination with partial pivoting (A is overwritten)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 1.0 if i == j else 0.0
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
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
def _factor(lin, omega, a0, a1, Ceff, Kinv, links, Z, A, band) -> None:
    """C_eff = C + omega G (band), K_hat = K + omega N + a0 M + a1 C_eff, then Z = K_hat^-1 S^T and A = S Z for
    this speed, through K_hat^-1 (dense, ``Kinv``) or, where ``band.lower`` is sized n x bw, through K_hat's
    banded LU factors (see :func:`_band_lu`)."""
    bw = lin.bw
    nb, n = lin.mass.shape
    m = links.ptr.shape[0] - 1
    use_band = band.lower.shape[0] == n and n > 1
    R = np.zeros((n, nb) if use_band else (1, 1))  # R[i, k] = K_hat[i, i + k - bw]
    Khat = np.zeros((1, 1) if use_band else (n, n))
    for k in range(nb):
        for i in range(n):
            Ceff[k, i] = lin.damping[k, i] + omega * lin.gyroscopic[k, i]
            j = i + k - bw
            if 0 <= j < n:
                value = lin.stiffness[k, i] + omega * lin.circulatory[k, i] + a0 * lin.mass[k, i] + a1 * Ceff[k, i]
                if use_band:
                    R[i, k] = value
                else:
                    Khat[i, j] = value
    if use_band:
        _band_lu(R, bw, band)
        col = band.work[bw : bw + n]
        for c in range(m):
            for i in range(n):
                col[i] = 0.0
            for q in range(links.ptr[c], links.ptr[c + 1]):
                col[links.col[q]] += links.val[q]
            _band_solve(band, bw, col, col)
            for i in range(n):
                Z[i, c] = col[i]
    else:
        _invert(Khat, Kinv)
        for i in range(n):
            for c in range(m):
                s = 0.0
                for q in range(links.ptr[c], links.ptr[c + 1]):
                    s += Kinv[i, links.col[q]] * links.val[q]
                Z[i, c] = s
    for r in range(m):
        for c in range(m):
            s = 0.0
            for q in range(links.ptr[r], links.ptr[r + 1]):
                s += links.val[q] * Z[links.col[q], c]
            A[r, c] = s


@njit(cache=True)
def _band_lu(R, bw, band) -> None:
    """K_hat = L U without pivoting, from its rows ``R[i, k] = K_hat[i, i + k - bw]`` (overwritten), into
    ``band``'s columns: ``lower[i, k] = L[i + 1 + k, i]``, ``upper[i, k] = U[i - bw + k, i]`` and
    ``pivot_inv[i] = 1 / U[i, i]``. No pivoting keeps the band: K_hat = K + a0 M + a1 C_eff is dominated by
    a0 M and a1 C on its diagonal (a0 ~ 1/h^2); a pivot that still collapses below 1e-10 of its row's size is
    refused rather than used."""
    n = R.shape[0]
    for k in range(n):
        size = 0.0
        for c in range(2 * bw + 1):
            size = max(size, abs(R[k, c]))
        piv = R[k, bw]
        if not abs(piv) > 1e-10 * size:
            raise ZeroDivisionError("banded LU: a pivot collapsed (the effective stiffness needs pivoting)")
        inv = 1.0 / piv
        band.pivot_inv[k] = inv
        for i in range(k + 1, min(n, k + bw + 1)):
            ell = R[i, k - i + bw] * inv
            R[i, k - i + bw] = ell
            for j in range(k + 1, min(n, k + bw + 1)):
                R[i, j - i + bw] -= ell * R[k, j - k + bw]
    for i in range(n):
        for k in range(bw):
            r = i + 1 + k
            band.lower[i, k] = R[r, i - r + bw] if r < n else 0.0
            r = i - bw + k
            band.upper[i, k] = R[r, i - r + bw] if r >= 0 else 0.0


@njit(cache=True, fastmath=_FAST)
def _band_solve(band, bw, b, out) -> None:
    """out = K_hat^-1 b from the banded LU factors, column by column (each solved unknown updates the next bw
    rows in one contiguous sweep: no dependency chain inside a row). ``band.work`` (n + 2 bw: bw of margin each
    side, so every sweep has the same length) holds the sweep; ``b`` and ``out`` may be the same array or views
    of it."""
    n = b.shape[0]
    w = band.work
    for i in range(n):
        w[bw + i] = b[i]
    for i in range(n):
        yi = w[bw + i]
        for k in range(bw):
            w[bw + i + 1 + k] -= band.lower[i, k] * yi
    for i in range(n - 1, -1, -1):
        xi = w[bw + i] * band.pivot_inv[i]
        w[bw + i] = xi
        for k in range(bw):
            w[i + k] -= band.upper[i, k] * xi
    for i in range(n):  # (the sweeps also write into the margins, which nothing reads)
        out[i] = w[bw + i]


@njit(cache=True)
def _solve_small(J, b) -> None:
    """Gaussian elimination with partial pivoting on a small dense system (m <= ~8); overwrites J (its diagonal
    with the pivots' reciprocals) and b (with the solution)."""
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
        inv = 1.0 / J[k, k]  # one division per pivot (divisions dominate a 4x4 solve)
        J[k, k] = inv
        for i in range(k + 1, m):
            ell = J[i, k] * inv
            for j in range(k + 1, m):
                J[i, j] -= ell * J[k, j]
            b[i] -= ell * b[k]
    for i in range(m - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, m):
            s -= J[i, j] * b[j]
        b[i] = s * J[i, i]


@njit(cache=True, fastmath=_FAST)
def _dense_matvec(Kinv, b, out) -> None:
    """out = Kinv b, four rows at a time (each load of b serves four rows)."""
    n = b.shape[0]
    n4 = n - n % 4
    for i in range(0, n4, 4):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        for j in range(n):
            bj = b[j]
            s0 += Kinv[i, j] * bj
            s1 += Kinv[i + 1, j] * bj
            s2 += Kinv[i + 2, j] * bj
            s3 += Kinv[i + 3, j] * bj
        out[i] = s0
        out[i + 1] = s1
        out[i + 2] = s2
        out[i + 3] = s3
    for i in range(n4, n):
        s = 0.0
        for j in range(n):
            s += Kinv[i, j] * b[j]
        out[i] = s


def run_chunk_for(link_prepare, link_force, salt: int):
    """The kernel ``run_chunk(n_steps, step0, h, state, lin, loads, speed, links, ctl, rec)`` calling the bound
    laws ``link_prepare`` (once per step) and ``link_force`` (once per Newton iteration); ``salt`` is the laws'
    source digest, carried only to key the cache."""

    @njit(cache=True, fastmath=_FAST)
    def run_chunk(n_steps, step0, h, state, lin, loads, speed, links, ctl, rec):
        """Advance ``state`` in place by up to n_steps steps from step index step0 (t = step index * h).

        ``state.link_history`` (3 x m) holds r at the last three steps (Newton's extrapolated start); it is read and
        updated, so a run split into chunks is bit-for-bit the same as one run. Records x[rec.idx] every
        rec.every-th step (global step index). A step ends the run when a link coordinate exceeds
        ``ctl.link_limit`` (:attr:`Status.DIVERGED`), when any |x| (m or rad) exceeds ``ctl.limit`` or is not finite
        (:attr:`Status.NUMERIC_GUARD`), or when Newton does not reach ``ctl.newton_tol`` in ``ctl.newton_max``
        iterations (:attr:`Status.NEWTON_FAILED`).
        Returns (status, steps_done, n_recorded, total_newton_iterations, the speed the linear part was last
        factored at [rad/s]). On a speed ramp the linear part is factored at the call's first step, or at
        ``speed.factor_at`` when that is not NaN (a segment going on from the previous one: the run then
        factors exactly where one call would have).
        """
        if salt < 0:  # never: the salt is in the closure so that it keys the cache
            return Status.OK, 0, 0, 0, 0.0
        x, v, a = state.x, state.v, state.a
        n = x.shape[0]
        m = links.ptr.shape[0] - 1
        beta, gamma = ctl.beta, ctl.gamma
        a0 = 1.0 / (beta * h * h)
        a1 = gamma / (beta * h)
        a2 = 1.0 / (beta * h)
        a3 = 1.0 / (2.0 * beta) - 1.0
        a4 = gamma / beta - 1.0
        a5 = h * (gamma / (2.0 * beta) - 1.0)
        omega0, alpha, omega_max = speed.omega0, speed.alpha, speed.omega_max
        ramp = alpha > 0.0
        bw = lin.bw
        nb = 2 * bw + 1
        Mb = lin.mass
        Ceff = np.empty_like(lin.damping)
        band = ctl.band  # banded LU factors where sized n x bw, else placeholders and the dense inverse
        use_band = band.lower.shape[0] == n and n > 1
        Kinv = np.empty((1, 1)) if use_band else np.empty((n, n))
        Z = np.empty((n, m))
        A = np.empty((m, m))
        om, _, _ = speed_state((step0 + 1) * h, omega0, alpha, omega_max)
        if speed.factor_at == speed.factor_at:  # not NaN: a segment going on from one that factored there
            om = speed.factor_at
        _factor(lin, om, a0, a1, Ceff, Kinv, links, Z, A, band)
        om_factored = om

        # tmp1, tmp2 carry bw zeros on each side so every diagonal is one fixed-length sweep
        tmp1 = np.zeros(n + 2 * bw)
        tmp2 = np.zeros(n + 2 * bw)
        rhs = np.empty(n)
        xl = np.empty(n)
        r = np.empty(m)
        r_old = np.empty(m)
        r_old2 = np.empty(m)
        r_lin = np.empty(m)
        g = np.empty(m)
        dg = np.zeros((m, m))
        res = np.empty(m)
        J = np.empty((m, m))
        hist = state.link_history
        for i in range(m):
            r[i] = hist[0, i]
            r_old[i] = hist[1, i]
            r_old2[i] = hist[2, i]
        f0 = loads.constant
        until_rec = rec.every - (step0 % rec.every)  # steps to the next recorded one (global index % every == 0)
        n_rec = 0
        total_it = 0
        for k in range(n_steps):
            step = step0 + k + 1
            t = step * h
            om, al, ang = speed_state(t, omega0, alpha, omega_max)
            if ramp and abs(om - om_factored) > ctl.refactor_tol * max(omega_max, 1.0):
                _factor(lin, om, a0, a1, Ceff, Kinv, links, Z, A, band)
                om_factored = om
            # Effective load: F(t) + M (a0 x + a2 v + a3 a) + C_eff (a1 x + a4 v + a5 a), diagonal by diagonal.
            # (Made here from the state, not fused into the previous step's update: with FMA contraction the two
            # places could round differently, and a run split into chunks must equal one run bit for bit.)
            for i in range(n):
                tmp1[bw + i] = a0 * x[i] + a2 * v[i] + a3 * a[i]
                tmp2[bw + i] = a1 * x[i] + a4 * v[i] + a5 * a[i]
                rhs[i] = f0[i]
            kk = 0
            while kk + 3 <= nb:  # three diagonals per sweep: a third of the passes over rhs
                for i in range(n):
                    rhs[i] += (
                        Mb[kk, i] * tmp1[i + kk]
                        + Ceff[kk, i] * tmp2[i + kk]
                        + Mb[kk + 1, i] * tmp1[i + kk + 1]
                        + Ceff[kk + 1, i] * tmp2[i + kk + 1]
                        + Mb[kk + 2, i] * tmp1[i + kk + 2]
                        + Ceff[kk + 2, i] * tmp2[i + kk + 2]
                    )
                kk += 3
            while kk < nb:
                for i in range(n):
                    rhs[i] += Mb[kk, i] * tmp1[i + kk] + Ceff[kk, i] * tmp2[i + kk]
                kk += 1
            w_last = np.nan  # rows of one tone share its sine and cosine (the rotor's foundation-frame damping
            sw = cw = 0.0  # adds a row per shaft DOF)
            for q in range(loads.harm_dof.shape[0]):
                w = loads.harm_w[q]
                if w != w_last:
                    sw, cw, w_last = np.sin(w * t), np.cos(w * t), w
                rhs[loads.harm_dof[q]] += loads.harm_sin[q] * sw + loads.harm_cos[q] * cw
            if loads.table_dof.shape[0] > 0:
                j = step % loads.table_x.shape[0]
                for q in range(loads.table_dof.shape[0]):
                    ax = loads.table_axis[q]
                    rhs[loads.table_dof[q]] += (
                        loads.table_k[q] * loads.table_x[j, ax] + loads.table_c[q] * loads.table_v[j, ax]
                    )
            if loads.rot_u != 0.0:
                fx, fy = unbalance_force(loads.rot_u, om, al, ang)
                rhs[loads.rot_dof[0]] += fx
                rhs[loads.rot_dof[1]] += fy
            if use_band:  # x_lin = K_hat^-1 rhs
                _band_solve(band, bw, rhs, xl)
            else:
                _dense_matvec(Kinv, rhs, xl)
            for i in range(m):
                s = 0.0
                for q in range(links.ptr[i], links.ptr[i + 1]):
                    s += links.val[q] * xl[links.col[q]]
                r_lin[i] = s
            # Newton on r = r_lin + A g(r), from a quadratic extrapolation of the last three steps.
            if m > 0:  # no links (a linear model): the law's arrays are placeholders, never indexed
                link_prepare(t, ang, links.params, links.work)
            for i in range(m):  # quadratic extrapolation of the last three steps
                guess = 3.0 * r[i] - 3.0 * r_old[i] + r_old2[i]
                r_old2[i] = r_old[i]
                r_old[i] = r[i]
                r[i] = guess
            it = 0
            converged = m == 0
            while not converged and it < ctl.newton_max:
                it += 1
                link_force(r, links.params, links.work, g, dg)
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
                if dmax < ctl.newton_tol:
                    converged = True
                    # g at the final r to first order (the step is below tolerance): saves a force evaluation
                    for i in range(m):
                        s = g[i]
                        for j in range(m):
                            s += dg[i, j] * res[j]
                        g[i] = s
            total_it += it
            if not converged:
                _store(hist, r, r_old, r_old2)
                return Status.NEWTON_FAILED, k, n_rec, total_it, om_factored
            # New state: x = x_lin + Z g; Newmark updates of a and v.
            bad = False
            escaped = False
            for i in range(m):
                if not (abs(r[i]) < ctl.link_limit):
                    escaped = True
            for i in range(n):
                xn = xl[i]
                for j in range(m):
                    xn += Z[i, j] * g[j]
                an = a0 * (xn - x[i]) - a2 * v[i] - a3 * a[i]
                v[i] = v[i] + h * ((1.0 - gamma) * a[i] + gamma * an)
                a[i] = an
                x[i] = xn
                if not (abs(xn) < ctl.limit):  # also catches NaN
                    bad = True
            until_rec -= 1
            if until_rec == 0:
                until_rec = rec.every
            if until_rec == rec.every and n_rec < rec.out.shape[0]:
                for q in range(rec.idx.shape[0]):
                    rec.out[n_rec, q] = x[rec.idx[q]]
                rec.t[n_rec] = t
                n_rec += 1
            if bad:
                _store(hist, r, r_old, r_old2)
                return Status.NUMERIC_GUARD, k + 1, n_rec, total_it, om_factored
            if escaped:
                _store(hist, r, r_old, r_old2)
                return Status.DIVERGED, k + 1, n_rec, total_it, om_factored
        _store(hist, r, r_old, r_old2)
        return Status.OK, n_steps, n_rec, total_it, om_factored

    return run_chunk


@njit(cache=True)
def _store(hist, r, r_old, r_old2) -> None:
    for i in range(r.shape[0]):
        hist[0, i] = r[i]
        hist[1, i] = r_old[i]
        hist[2, i] = r_old2[i]
