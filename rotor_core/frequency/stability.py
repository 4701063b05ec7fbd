"""Stability of a harmonic-balance steady state: Hill's method on the torus, and the averaged linearisation.

A small perturbation of the steady state obeys ``M dx'' + (C + Omega G) dx' + K dx = S^T dg(theta(t)) S dx``,
with dg = dg/du the links' tangent along the orbit: a linear system whose coefficients are quasi-periodic over
the same torus as the solution. Hill's method (Floquet theory in the frequency domain; for several base
frequencies the ansatz is the same, the exponents are those of the quasi-periodic linear system) writes the
perturbation as ``e^{mu t} sum_p eta_p e^{i w_p t}`` over the full lattice p (both signs, orders ``hill_orders``)
and solves for mu: an eigenproblem whose diagonal blocks are the averaged system shifted by ``-i w_p`` and whose
off-diagonal blocks couple harmonics p and q through the tangent's Fourier coefficient at k_p - k_q.

Two reductions keep it small, both stated in the result:
- The averaged system is diagonalised once (its modes: the closed-clearance linearisation of ``modal`` taken at
  the actual orbit) and only its modes below ``mode_cutoff_hz`` are kept: the Hill matrix is
  ``diag(lambda_r - i w_p) + left D(k_p - k_q) right`` on them (a Galerkin truncation; the modes left out are
  far above every frequency of the lattice, and their coupling through the links is what is neglected).
  The left-out modes are not dropped outright: their quasi-static response to the varying link force (their
  share of the static flexibility, as the link coordinates see it) is kept, a residual-flexibility correction.
  Without it the exponents depended on the cutoff (paper's ring, Rayleigh 2 %, 150 Hz: +6.7 1/s with 10 modes,
  +2.1 with 36); with it 10 modes give +2.0 (before the selection below).
- Of the Hill matrix's eigenvalues, each exponent appears once per lattice shift i w_p; the ones kept are the r
  (one per kept mode) whose eigenvectors weigh most on the mean block p = 0, which also drops the truncation's
  spurious edge eigenvalues, and any other (not a shifted copy) with at least :data:`CENTRAL_WEIGHT` of its
  vector there. Stability is max Re(mu) over them <= 0. The least stable oscillatory exponent is reported as the
  point's margin (its frequency: the harmonic block its bearings' and midspan displacements show most) and a
  real one (a relaxation pole: the hysteretic ring's internal state) apart.
- The tangent's coefficients are read off a torus grid of at least 8 o_j points per frequency (the solution's own
  where finer), so that k_p - k_q up to twice the orders is not wrapped round. The tangent is not smooth (balls
  leave contact), and its coefficients still move with the grid beyond that: docs/model.md gives the figures.

How settled a verdict is in the truncation: :func:`hill_converged` raises every order a rung at a time until two
rungs agree, and states the rungs.

With the tangent's variation switched off (hill_orders 0) this is exactly :func:`averaged_stability`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..threads import single_blas_thread
from .harmonic_balance import HBSolution
from .lattice import Lattice

#: the averaged modes below this are always kept. The left-out ones are taken as quasi-static (residual
#: flexibility), which holds only well above the perturbation's frequencies: with 500 Hz, the skew ring's
#: 112 Hz parametric whirl at f_base = 10 Hz (its copy at 112 + 224 Hz near a 600 Hz mode) was missed
MIN_CUTOFF_HZ = 2000.0
RELAXATION_HZ = 0.5  # an exponent whose dominant frequency is below this is a relaxation pole, not a whirl


#: beyond one exponent a kept mode, every other exponent (not a shifted copy of one kept) with at least this share
#: of its eigenvector on the mean block is kept too: where the coupling spreads the eigenvectors over many blocks
#: (higher truncations), the r best-centred can all be well-damped modes' and leave out a growing one (passive
#: ring, 2100 rpm, orders f_vc 5, f_rot 5: +8.1 1/s with 12 % on the mean block, the time runs +8.2)
CENTRAL_WEIGHT = 0.1

#: a Hill matrix with more unknowns than this is not solved whole: its eigenvalues near the imaginary axis are
#: found by shift-invert at shifts along it (:func:`_near_axis`), with the same exponents (21 of 21 points and
#: rungs compared: growth, frequency, whirl and verdict to 4 digits; tests/test_hill.py holds some). Measured,
#: one core: 1404 unknowns about 1.6-1.9 s either way; 4524 unknowns 6.8 s by shifts
DENSE_MAX_UNKNOWNS = 1500
#: the shifts: every kept mode's frequency and this grid up to the highest [Hz], each this far right of the
#: imaginary axis [1/s] (the eigenvalues nearest a shift are then the rightmost at its height), this many
#: eigenvalues nearest each
SHIFT_STEP_HZ = 20.0
SHIFT_RIGHT_1_S = 50.0
NEAREST_PER_SHIFT = 6
#: ARPACK's Krylov space per shift and its tolerance: with its default (2k + 1 = 13 vectors) a shift among the
#: thousands of eigenvalues of a high rung took ~1350 solves (52 s for 4524 unknowns); 60 vectors, 6.8 s
KRYLOV_VECTORS = 60
ARPACK_TOL = 1e-8


def hill_exponents(
    lam: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    coupling,
    ks: np.ndarray,
    omegas: np.ndarray,
    residual: np.ndarray | None = None,
    observe: np.ndarray | None = None,
    real_form: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Floquet exponents of ``eta' = diag(lam) eta + left dG(t) right eta`` by Hill's method.

    ``lam`` (r,): the averaged system's eigenvalues; ``left`` (r, n_u) and ``right`` (n_u, r): how a link force
    enters the modal coordinates and how the link coordinates read them; ``coupling(dk)`` the tangent's Fourier
    coefficients (..., n_u, n_u) at integer lattice differences dk (..., dims) (its mean is in ``lam``: only
    dk != 0 is asked for); ``ks`` (n_F, dims) the full Hill lattice, row 0 the mean, ``omegas`` (n_F,) their
    angular frequencies [rad/s]; ``residual`` (n_u, n_u): the quasi-static flexibility of the modes left out, as
    the link coordinates see it (None: none). Returns the r exponents (one per kept mode) whose eigenvectors are
    most concentrated on the mean harmonic block (each exponent appears once per lattice shift i w_p; the copy
    centred on p = 0 is the best resolved, and the truncation's spurious eigenvalues sit at its edge, away from
    it), the angular frequency of each one's dominant harmonic block, that block (the perturbation's shape there,
    in modal coordinates, one row per exponent), each one's weight off the mean block (0: all on it), and whether
    the real form below was solved (None: the matrix, above :data:`DENSE_MAX_UNKNOWNS` unknowns, was not solved
    whole; its eigenvalues near the imaginary axis were found by shifts, :func:`_near_axis`). The
    dominant block is the one of largest modal weight, or with ``observe`` (n_obs, r: displacements read from the
    modal coordinates) the one of largest displacement there: the frequency a time run watching them would see.

    ``real_form``: where the perturbation system is real (the modes come in conjugate pairs and the lattice in
    +-p), the Hill matrix is similar to a real one and is solved as such (:func:`_hill_eig`); False, or a system
    without that symmetry, solves the complex matrix as it is (the same exponents to round-off, about three times
    slower).

    The selection is by the weight on p = 0 itself, not by the eigenvector's centroid in the lattice: a vector
    spread evenly over p = +1 and -1 has its centroid at 0 with nothing on the mean block, and on the coupled
    model such vectors carried growing spurious exponents (+5.7 1/s at 150 Hz where the time runs decay)."""
    r = len(lam)
    n_f = len(ks)
    n_u = left.shape[1]
    diff = ks[:, None, :] - ks[None, :, :]
    off = ~np.eye(n_f, dtype=bool)
    D = np.zeros((n_f, n_f, n_u, n_u), complex)
    D[off] = coupling(diff[off])
    Dm = D.transpose(0, 2, 1, 3).reshape(n_f * n_u, n_f * n_u)
    if residual is not None:
        # the modes left out answer the varying link force quasi-statically, u_res = residual f: the link
        # coordinates are u = right eta + residual D u, so u = (I - residual D)^-1 right eta
        R = np.kron(np.eye(n_f), residual)
        Dm = Dm @ np.linalg.inv(np.eye(n_f * n_u) - R @ Dm)
    # H = diag(lam - i w_p) + kron(I, left) Dm kron(I, right): the coupling has rank n_f n_u, far below n_f r
    diag = (lam[None, :] - 1j * omegas[:, None]).reshape(-1)
    whole = n_f * r <= DENSE_MAX_UNKNOWNS
    if whole:
        H = (np.kron(np.eye(n_f), left) @ Dm @ np.kron(np.eye(n_f), right)).astype(complex)
        H[np.diag_indices_from(H)] += diag
        mu, Y, real = _hill_eig(H, _conjugation(lam, left, right, ks) if real_form else None)
    else:
        mu, Y = _near_axis(lam, left, right, Dm, diag, n_f)
        real = None
    weight = np.sum(np.abs(Y.reshape(n_f, r, -1)) ** 2, axis=1)
    weight /= weight.sum(axis=0)  # (n_f, candidates): each eigenvector's share per harmonic block
    # greedily by weight on p = 0, one copy per exponent: a candidate whose real part matches a kept one's and
    # whose imaginary part differs from it by a lattice frequency is that exponent again (shifted); without this
    # an exponent shared evenly between two blocks could be kept twice and another missed. Of a partial
    # spectrum (near the axis) the r best-centred are not known: only the ones with CENTRAL_WEIGHT are kept, and
    # an eigenvalue two shifts found is one candidate
    scale = max(float(np.max(np.abs(lam))), 1.0)
    steps = np.unique(np.abs(omegas))
    idx: list[int] = []
    for i in np.argsort(-weight[0], kind="stable"):
        if (len(idx) >= r or not whole) and weight[0, i] < CENTRAL_WEIGHT:
            break
        copy = any(
            abs(mu[i] - mu[j]) <= 1e-6 * scale
            or abs(mu[i].real - mu[j].real) <= 1e-6 * scale + 1e-3 * abs(mu[j].real)
            and np.min(np.abs(np.abs(mu[i].imag - mu[j].imag) - steps)) <= 1e-6 * scale + 1e-3 * abs(mu[j].imag)
            for j in idx
        )
        if not copy:
            idx.append(i)
    idx = np.array(idx, int)
    if observe is None:
        dominant = np.argmax(weight, axis=0)
    else:
        seen = np.einsum("or,prj->poj", observe, Y.reshape(n_f, r, -1)[:, :, idx], optimize=True)
        dominant = np.zeros(Y.shape[1], int)
        dominant[idx] = np.argmax(np.sum(np.abs(seen) ** 2, axis=1), axis=0)
    return mu[idx], omegas[dominant[idx]], Y.reshape(n_f, r, -1)[dominant[idx], :, idx], 1.0 - weight[0, idx], real


def _near_axis(lam, left, right, Dm, diag, n_f: int) -> tuple[np.ndarray, np.ndarray]:
    """The Hill matrix's eigenvalues near the imaginary axis and their eigenvectors, without forming it:
    H = diag(d) + L Dm R with L = kron(I, left), R = kron(I, right) is diagonal plus rank m = n_f n_u, so
    (H - s)^-1 b = E b - E L Dm C^-1 R E b with E = diag(1 / (d - s)) and C = I + R E L Dm (Woodbury): an m x m
    factorisation per shift, and O(m^2) a solve. ARPACK's shift-invert mode then finds the eigenvalues nearest
    each shift s = SHIFT_RIGHT_1_S + i w, for w at every kept mode's frequency and on a SHIFT_STEP_HZ grid up to
    the highest (the conjugates, a real system's, are not needed: they share the growth rates)."""
    import scipy.sparse.linalg as sla

    r, n_u = left.shape
    N = n_f * r

    def apply(x):  # H x
        t = (x.reshape(n_f, r) @ right.T).reshape(-1)
        return diag * x + ((Dm @ t).reshape(n_f, n_u) @ left.T).reshape(-1)

    top = float(np.max(np.abs(lam.imag)))
    heights = np.union1d(np.abs(lam.imag), np.arange(0.0, top + 1e-9, 2 * math.pi * SHIFT_STEP_HZ))
    heights = heights[np.r_[True, np.diff(heights) > 1e-6 * max(top, 1.0)]]
    H = sla.LinearOperator((N, N), matvec=apply, dtype=complex)
    with single_blas_thread():  # ~10^4 small solves: 20x slower beside BLAS's own threads (measured in pytest)
        pairs = [_nearest(H, SHIFT_RIGHT_1_S + 1j * w, diag, left, right, Dm, n_f) for w in heights]
    return np.concatenate([v for v, _ in pairs]), np.hstack([V for _, V in pairs])


def _nearest(H, shift: complex, diag, left, right, Dm, n_f: int) -> tuple[np.ndarray, np.ndarray]:
    """The NEAREST_PER_SHIFT eigenpairs of ``H`` nearest ``shift``, by ARPACK's shift-invert mode with the
    Woodbury solve of :func:`_near_axis`."""
    import scipy.sparse.linalg as sla

    r, n_u = left.shape
    N = n_f * r
    inv = 1.0 / (diag - shift)
    G = np.einsum("ur,pr,rv->puv", right, inv.reshape(n_f, r), left)  # R E L: block-diagonal, n_u x n_u blocks
    # C = I + blockdiag(G) Dm, block row by block row: O(m^2 n_u), where the dense product was O(m^3)
    C = (G @ Dm.reshape(n_f, n_u, n_f * n_u)).reshape(n_f * n_u, n_f * n_u)
    C[np.diag_indices_from(C)] += 1.0
    lu = scipy.linalg.lu_factor(C, check_finite=False)

    def solve(b):  # (H - shift)^-1 b
        u = inv * b.reshape(-1)
        s = scipy.linalg.lu_solve(lu, (u.reshape(n_f, r) @ right.T).reshape(-1), check_finite=False)
        return u - inv * ((Dm @ s).reshape(n_f, n_u) @ left.T).reshape(-1)

    OPinv = sla.LinearOperator((N, N), matvec=solve, dtype=complex)
    ncv = min(KRYLOV_VECTORS, N - 1)
    try:
        return sla.eigs(H, k=NEAREST_PER_SHIFT, sigma=shift, OPinv=OPinv, tol=ARPACK_TOL, ncv=ncv)
    except sla.ArpackNoConvergence as e:  # the ones that converged
        return e.eigenvalues, e.eigenvectors


def _conjugation(lam: np.ndarray, left: np.ndarray, right: np.ndarray, ks: np.ndarray) -> np.ndarray | None:
    """The Hill index (p, r) -> (-p, conjugate of mode r) as a permutation of ``p * len(lam) + r``, or None where
    the modes do not pair up as a real system's do (each eigenvalue's conjugate among them, with the conjugate
    link gains) or the lattice is not symmetric. Partners are matched by eigenvalue and gains together, so that
    equal eigenvalues (an isotropic rotor's two whirls) pair with their own conjugate vectors."""
    r = len(lam)
    scale = max(float(np.max(np.abs(lam))), 1.0)
    gains = np.hstack([left, right.T])  # (r, 2 n_u): mode r's gains, conjugated in its partner
    size = np.maximum(np.linalg.norm(gains, axis=1), 1e-300)
    pair = -np.ones(r, int)
    for i in range(r):
        if pair[i] >= 0:
            continue
        miss = np.abs(lam - np.conj(lam[i])) / scale + np.linalg.norm(gains - np.conj(gains[i]), axis=1) / size[i]
        miss[pair >= 0] = np.inf
        j = int(np.argmin(miss))
        if miss[j] > 1e-8:
            return None
        pair[i], pair[j] = j, i
    where = {tuple(k): p for p, k in enumerate(ks)}
    neg = [where.get(tuple(-k)) for k in ks]
    if any(q is None for q in neg):
        return None
    return (np.asarray(neg)[:, None] * r + pair[None, :]).reshape(-1)


def _hill_eig(H: np.ndarray, perm: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, bool]:
    """Eigenvalues and eigenvectors of the Hill matrix. With ``perm`` (J, the involution of
    :func:`_conjugation`) and H = J conj(H) J, H is similar to the real matrix Q^-1 H Q, Q = (I + i J)/sqrt 2
    (Q^-1 = (I - i J)/sqrt 2): real LAPACK on it is about three times faster than complex on H, and H's
    eigenvectors are Q times its. A matrix that is not so symmetric to 1e-9 of its size is solved as it is.
    The third value says which was done (True: the real form)."""
    if perm is not None:
        JHJ = H[perm][:, perm]
        if np.max(np.abs(H - JHJ.conj())) <= 1e-9 * np.max(np.abs(H)):
            HJ, JH = H[:, perm], H[perm]
            M = 0.5 * (H + JHJ + 1j * (HJ - JH))
            mu, Z = scipy.linalg.eig(M.real, check_finite=False)
            return mu, (Z + 1j * Z[perm]) / math.sqrt(2.0), True
    mu, Y = scipy.linalg.eig(H, check_finite=False)
    return mu, Y, False


@dataclass
class AveragedModes:
    """The perturbation system of a harmonic-balance solution reduced as Hill's method uses it: the averaged
    system's modes (``lam``, all of them; ``keep`` the ones below ``mode_cutoff_hz``, ``Vk`` their shapes), how a
    link force enters the kept modal coordinates (``left``, (r, n_u)) and how the link coordinates read them
    (``right``, (n_u, r)), the left-out modes' quasi-static flexibility (``residual``, None: not kept), the
    state-space output map (``out``: state to displacements), the tangent's torus spectrum (``D`` on ``grid``) and
    the full Hill lattice of ``orders`` (``ks``) with its angular frequencies (``omegas``)."""

    grid: Lattice
    D: np.ndarray
    lam: np.ndarray
    keep: np.ndarray
    Vk: np.ndarray
    out: np.ndarray
    left: np.ndarray
    right: np.ndarray
    residual: np.ndarray | None
    mode_cutoff_hz: float
    ks: np.ndarray
    omegas: np.ndarray


def averaged_modes(
    sol: HBSolution, orders: tuple, mode_cutoff_hz: float | None = None, residual_flexibility: bool = True
) -> AveragedModes:
    """Hill's reduction of ``sol``'s perturbation system for the lattice ``orders`` (one per base frequency; the
    default cutoff: 1.5 times that lattice's highest frequency, at least twice the highest base frequency and
    :data:`MIN_CUTOFF_HZ`); shared with the monodromy matrix of :mod:`rotor_core.frequency.shooting`."""
    from ..modal import state_space

    hb = sol.hb
    s = hb.system
    n_u, n_c = hb.n_u, hb.lattice.n_coefficients
    # Hill couples harmonics p and q through the tangent's coefficient at k_p - k_q, up to twice the orders: a
    # grid of N_j > 4 o_j holds them without wrapping round (on a 16-point grid, D(10) reads D(-6)), so the
    # orbit is sampled on a finer grid when the solution's own is coarser than 8 o_j
    grid = hb.lattice
    if any(n < 8 * o for n, o in zip(grid.shape, orders)):
        grid = Lattice(grid.dims, grid.orders, tuple(max(n, 8 * o) for n, o in zip(grid.shape, orders)))
    u = grid.basis() @ sol.c.reshape(n_u, n_c).T
    _, dg = hb.grid_forces(u, hb.shaft_angles_on(grid))
    D = grid.spectrum(dg)  # (grid, n_u, n_u): Fourier coefficients of dg/du over the torus
    spin = 2 * math.pi * sol.lin.speed_rpm / 60.0
    K = s.stiffness_at(spin) - hb.S.T @ D[0].real @ hb.S  # the links' tangent averaged over the torus (T = -dg)
    A, B, out = state_space(s.mass, s.damping + spin * s.gyroscopic, K)
    lam, V = scipy.linalg.eig(A, check_finite=False)
    base_hz = sol.lin.base_hz
    ks = _full_lattice(orders)
    omegas = 2 * math.pi * ks @ base_hz
    if mode_cutoff_hz is None:
        top = float(np.max(np.abs(omegas))) / (2 * math.pi)
        mode_cutoff_hz = max(1.5 * top, 2 * float(np.max(base_hz)), MIN_CUTOFF_HZ)
    keep = np.abs(lam) <= 2 * math.pi * mode_cutoff_hz
    if not keep.any():
        keep[np.argmin(np.abs(lam))] = True
    Vk = V[:, keep]
    full_left = np.linalg.solve(V, B @ hb.S.T)  # (2n, n_u): a link force into every modal coordinate
    left = full_left[keep]  # (r, n_u): into the kept ones
    right = hb.S @ out @ Vk  # (n_u, r)
    drop = ~keep
    residual = None
    if residual_flexibility and drop.any():
        # the left-out modes' quasi-static response of the link coordinates to a link force (their share of the
        # averaged system's static flexibility S K^-1 S^T)
        residual = np.real_if_close(-(hb.S @ out @ V[:, drop]) @ (full_left[drop] / lam[drop, None]))
    return AveragedModes(grid, D, lam, keep, Vk, out, left, right, residual, float(mode_cutoff_hz), ks, omegas)


def _default_orders(hb) -> dict:
    """Hill's default orders: each of the solution's orders // 4, between 1 and 2."""
    names = hb.names
    default = {n: max(1, min(2, h // 4)) for n, h in zip(names, hb.lattice.orders)}
    return default


def hill_stability(
    sol: HBSolution,
    hill_orders: dict | int | None = None,
    mode_cutoff_hz: float | None = None,
    residual_flexibility: bool = True,
    real_form: bool = True,
) -> dict:
    """Hill's-method stability of a harmonic-balance solution: ``{stable, growth_rate_1_s, mode_hz, whirl,
    unstable, method, hill_orders, modes_kept, mode_cutoff_hz, eigenproblem}`` (``unstable``: every growing
    central exponent, fastest first; ``eigenproblem``: "real form", "complex" or "near the axis, by shifts").
    ``hill_orders``: the perturbation's lattice (default: each of the solution's orders // 4, between 1 and 2:
    order 1 holds the principal parametric and combination tongues, 2 the next ones); ``mode_cutoff_hz``: the
    averaged modes kept (default: 1.5 times the Hill lattice's highest frequency, at least twice the highest base
    frequency and :data:`MIN_CUTOFF_HZ`); ``real_form``: see :func:`hill_exponents`."""
    from ..modal import _whirl

    hb = sol.hb
    s = hb.system
    names = hb.names
    default = _default_orders(hb)
    if isinstance(hill_orders, dict):
        orders = tuple(int(hill_orders.get(n, default[n])) for n in names)
    elif hill_orders is not None:
        orders = (int(hill_orders),) * len(names)
    else:
        orders = tuple(default.values())
    red = averaged_modes(sol, orders, mode_cutoff_hz, residual_flexibility)
    lam, keep, out, left, right, Vk = red.lam, red.keep, red.out, red.left, red.right, red.Vk
    # the frequency reported is the one the bearings' relative displacements and the midspan show most
    mid = [s.dofs.shaft(s.dofs.n_elements // 2, c) for c in "xy"]
    watch = np.vstack([right, (out @ Vk)[mid]])
    mu, shift, Y0, centre, real = hill_exponents(
        lam[keep],
        left,
        right,
        lambda dk: red.D[red.grid.index(dk)],
        red.ks,
        red.omegas,
        red.residual,
        observe=watch,
        real_form=real_form,
    )
    dominant = mu.imag + shift  # the perturbation's dominant angular frequency (its strongest harmonic block)
    freq_hz = np.abs(dominant) / (2 * math.pi)
    # the shape at that block, turned to positive frequency (a negative one reverses the whirl's sense)
    shapes = out @ Vk @ Y0.T
    shapes[:, dominant < 0] = shapes[:, dominant < 0].conj()
    x_idx, y_idx = s.dofs.shaft_indices("x"), s.dofs.shaft_indices("y")
    scale = max(float(np.max(np.abs(lam[keep]))), 1.0)
    # copies of one exponent (lattice shifts, and the conjugate) share its growth rate and dominant frequency:
    # grouped, each reported by its most central copy
    groups: list[list[int]] = []
    for i in np.argsort(-mu.real):
        for g in groups:
            if abs(freq_hz[g[0]] - freq_hz[i]) <= 5e-3 * max(freq_hz[i], 1.0) and abs(
                mu[g[0]].real - mu[i].real
            ) <= 1e-2 * max(abs(mu[g[0]].real), 1e-3):
                g.append(i)
                break
        else:
            groups.append([i])
    reps = [min(g, key=lambda i: centre[i]) for g in groups]
    found = [
        dict(
            freq_hz=float(freq_hz[i]),
            growth_rate_1_s=float(mu[g[0]].real),
            whirl=_whirl(shapes[:, i], x_idx, y_idx),
            off_mean_weight=float(centre[i]),
        )
        for g, i in zip(groups, reps)
    ]
    # a relaxation pole (a ring's internal state, or the frame of a massless DOF) has a real exponent: no
    # oscillation to whirl; reported apart, so the oscillatory modes' margin shows
    relaxing = [f for f in found if f["freq_hz"] <= RELAXATION_HZ]
    oscillatory = [f for f in found if f["freq_hz"] > RELAXATION_HZ]
    for f in relaxing:
        f["whirl"] = None
    unstable = [f for f in found if f["growth_rate_1_s"] > 1e-9 * scale]
    least = (oscillatory or found)[0]
    return dict(
        stable=not unstable,
        growth_rate_1_s=least["growth_rate_1_s"],
        mode_hz=least["freq_hz"],
        whirl=least["whirl"],
        unstable=unstable,
        relaxation=relaxing[0] if relaxing else None,
        method="hill",
        hill_orders=dict(zip(names, orders)),
        modes_kept=int(keep.sum()),
        mode_cutoff_hz=red.mode_cutoff_hz,
        residual_flexibility=red.residual is not None,
        eigenproblem={True: "real form", False: "complex", None: "near the axis, by shifts"}[real],
    )


def _full_lattice(orders: tuple) -> np.ndarray:
    """The full lattice (both signs) of the given orders; a frequency of order 0 does not vary."""
    ks = np.zeros((1, len(orders)), int)
    live = [j for j, h in enumerate(orders) if h > 0]
    if live:
        sub = Lattice(len(live), tuple(orders[j] for j in live)).full()
        ks = np.zeros((len(sub), len(orders)), int)
        ks[:, live] = sub
    return ks


def averaged_stability(sol: HBSolution) -> dict:
    """Eigenvalues of the model linearised about the solution with the links' tangent averaged over the torus:
    ``{stable, growth_rate_1_s, mode_hz, whirl}`` of the least stable mode (growth rate = max Re(lambda)) and
    ``unstable``: every growing mode, fastest first. It sees the skew ring's circulatory instability and any
    mode the orbit's mean contact stiffness destabilises, not parametric instability (:func:`hill_stability`
    does)."""
    from ..modal import modes_of

    hb = sol.hb
    s = hb.system
    n_u, n_c = hb.n_u, hb.lattice.n_coefficients
    u = hb.gamma @ sol.c.reshape(n_u, n_c).T
    _, dg = hb.grid_forces(u)
    T = -dg.mean(axis=0)  # the links' stiffness averaged over the torus
    rpm = sol.lin.speed_rpm
    K = s.stiffness_at(rpm * 2 * np.pi / 60) + hb.S.T @ T @ hb.S
    modes = modes_of(
        s.mass,
        s.damping + rpm * 2 * np.pi / 60 * s.gyroscopic,
        K,
        s.dofs.shaft_indices("x"),
        s.dofs.shaft_indices("y"),
        rpm,
        rotating_damping=s.circulatory is not None,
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
        method="averaged",
    )


#: a Hill verdict has converged in the truncation when two successive rungs (every order raised by one) agree:
#: the same verdict, the leading growth rate within CONVERGED_1_S or CONVERGED_REL of it, its frequency within 5 %
CONVERGED_1_S = 0.5
CONVERGED_REL = 0.05
#: the ladder stops before a rung whose Hill matrix would have more unknowns (lattice points x modes kept) than
#: this: a size, not a time, so the ladder (and the verdict) is the same on every machine. Set when such a matrix
#: was solved whole (about 1.2 GB with its eigenvectors, ~20 s); above DENSE_MAX_UNKNOWNS it is now solved near
#: the axis in a few seconds (4524 unknowns: 5.4 s, was 44.6 s), and the limit is kept so verdicts stay as stated
LADDER_MAX_UNKNOWNS = 6000


def hill_converged(sol: HBSolution, max_unknowns: int = LADDER_MAX_UNKNOWNS, max_rungs: int = 6) -> dict:
    """Hill's method with its truncation raised until the leading exponent stops moving: the default orders,
    then every order + 1, and so on, until two successive rungs agree (:data:`CONVERGED_1_S`,
    :data:`CONVERGED_REL`, the same verdict, the frequency within 5 %), ``max_rungs`` are done, or the next rung
    would exceed ``max_unknowns``. Returns the last rung's :func:`hill_stability` with ``convergence``:
    ``rungs`` (orders, growth rate, frequency, verdict and seconds of each), ``converged`` and ``stopped_by``
    ("agreement", "rungs", "size"). The verdict is the last rung's, converged or not: the stated rungs show how
    far it is settled."""
    import time

    names = sol.hb.names
    orders = tuple(_default_orders(sol.hb).values())
    rungs: list[dict] = []
    result = None
    stopped_by = "rungs"
    for _ in range(max_rungs):
        t0 = time.perf_counter()
        h = hill_stability(sol, hill_orders=dict(zip(names, orders)))
        dt = time.perf_counter() - t0
        rungs.append(
            dict(
                hill_orders=h["hill_orders"],
                growth_rate_1_s=h["growth_rate_1_s"],
                mode_hz=h["mode_hz"],
                stable=h["stable"],
                seconds=dt,
            )
        )
        result = h
        if len(rungs) >= 2:
            a, b = rungs[-2], rungs[-1]
            close = abs(a["growth_rate_1_s"] - b["growth_rate_1_s"]) <= max(
                CONVERGED_1_S, CONVERGED_REL * abs(b["growth_rate_1_s"])
            )
            same_mode = abs(a["mode_hz"] - b["mode_hz"]) <= 0.05 * max(b["mode_hz"], 1.0)
            if close and same_mode and a["stable"] == b["stable"]:
                stopped_by = "agreement"
                break
        nxt = tuple(o + 1 for o in orders)
        if len(_full_lattice(nxt)) * h["modes_kept"] > max_unknowns:
            stopped_by = "size"
            break
        orders = nxt
    result["convergence"] = dict(rungs=rungs, converged=stopped_by == "agreement", stopped_by=stopped_by)
    result["method"] = "hill-converged"
    return result


def convergence_text(conv: dict) -> str:
    """One line of a :func:`hill_converged` ladder, e.g. "(1, 2) -27.3 -> (2, 3) -3.66 -> ...: converged"."""
    steps = " -> ".join(
        f"({', '.join(str(v) for v in r['hill_orders'].values())}) {r['growth_rate_1_s']:.3g} 1/s"
        for r in conv["rungs"]
    )
    tail = dict(
        agreement="converged (the last two agree)",
        rungs="not converged in the rungs allowed",
        size=f"not converged: the next rung would exceed {LADDER_MAX_UNKNOWNS} unknowns",
    )[conv["stopped_by"]]
    return f"{steps}: {tail}"
