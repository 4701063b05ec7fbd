"""Floquet multipliers by shooting: the monodromy matrix of a periodic steady state, a second opinion on Hill's
method where the response has a short common period.

When the base frequencies are commensurate (every f_j an integer multiple of 1/T for a T no longer than
``max_period_s``), the steady state is T-periodic and so is the system linearised along it. Its Floquet
multipliers are the eigenvalues of the monodromy matrix Phi(T), the state transition over one period, and the
exponents are ``ln(rho) / T``: stable when every |rho| <= 1. Nothing is truncated in harmonics, which is where
Hill's method can go wrong (its orders, its selection of one copy of each exponent).

The orbit is the time integrator's: Newmark started on the harmonic-balance state (as the time checks are) and
run ``settle_periods`` periods, the last of them kept; how closed it is (the displacement after it against the one
before, relative to the orbit's size) is stated. The harmonic-balance orbit itself is not used: where balls hit,
its truncated harmonics ring (passive ring, 112 Hz: 12 um of a 34 um bearing orbit), and the tangent along it gave
+4.3 1/s where the tangent along the integrated orbit gives -6.2 and a 5 s Newmark run does not grow.

Nothing is truncated in modes either: the averaged system (Hill's, :func:`rotor_core.frequency.stability.
averaged_modes`, every mode kept) is diagonal in its modal coordinates, and the tangent's variation enters through
the link coordinates only, a rank-n_u term:

    eta' = diag(lam) eta + left dG(t) right eta,   dG(t) = dg/du(u(t)) - its torus mean,

with u(t) the orbit's link coordinates at each step's midpoint. Each step is split symmetrically (Strang): half a
step of the diagonal part exactly, the rank-n_u part exactly with the midpoint tangent (``I + U phi_1(dt W U) W
dt``, U = left dG, W = right, phi_1(X) = (e^X - I)/X on an n_u x n_u matrix), the other half of the diagonal. The
stiff modes are exact exponentials, so any step is stable; a step costs O(n_u n^2). The tangent is not smooth
(balls leave contact), and the same product at half the steps (each pair of midpoints' mean held over the pair) is
computed too: both leading rates are reported, their difference is the step's error. (Hill's reduction, the modes
below a cutoff plus the others' residual flexibility (I - R dG)^-1, is not used either: along a commensurate
orbit the tangent's mean is not the torus mean, and the quasi-static correction then gave a growing real exponent
no time run shows.)

Along a closed orbit the time-periodic system is the one the run actually sees; Hill's method treats the
frequencies as independent (the whole torus). Where the two disagree at a commensurate point, the phase of the
orbit on the torus matters there, and a time run follows this one.
Where there is no short common period (a quasi-periodic orbit), :func:`lyapunov_stability` carries the same
steps on a few random directions instead of the whole matrix, for as long as asked, and averages their growth:
the orbit's leading Lyapunov exponents (Benettin's method, QR every chunk). ``frc --check`` makes it a point's
verdict where its time runs contradict Hill's.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numba import njit

from .harmonic_balance import HBSolution
from .lattice import common_period

#: the longest common period tried [s]: beyond it the product of step matrices is long and the point is called
#: quasi-periodic for this purpose (a 0.25 s period at 2e-5 s steps is 12,500 steps, a few seconds)
MAX_PERIOD_S = 0.25
#: a longer common period than the one allowed is stated up to this [s] (what ``frc --monodromy-period`` allows)
LONGEST_STATED_S = 10.0
#: periods run from the harmonic-balance state before the one kept (its truncation error dies out on a stable
#: orbit; on an unstable one it grows, so not many)
SETTLE_PERIODS = 3
#: monodromy steps per integrator step (the orbit straight between the integrator's records): at the
#: integrator's own step the half-step product differed by up to 6 1/s (paper's ring, 112 Hz)
SUBSTEPS = 4
CHUNK_STEPS = 512  # even, so that the half-step pairs never straddle two chunks; the tangents a chunk at a time


def monodromy_stability(
    sol: HBSolution,
    max_period_s: float = MAX_PERIOD_S,
    settle_periods: int = SETTLE_PERIODS,
    substeps: int = SUBSTEPS,
    max_steps: int | None = None,
) -> dict:
    """Stability of ``sol``'s steady state by the monodromy matrix over its common period, along the orbit the
    time integrator runs from it (``settle_periods`` periods, the last kept; each integrator step split in
    ``substeps``): ``{method: "monodromy", stable, growth_rate_1_s, growth_rate_half_steps_1_s, mode_hz,
    multiplier_angle_hz, multipliers_abs, period_s, steps, states, orbit_closure}``.

    ``stable`` is None (with ``reason``) where the base frequencies have no common period up to ``max_period_s``
    or the time step does not divide it. ``stable`` is max ln|rho| / T <= 0 over every multiplier;
    ``growth_rate_1_s`` is the leading oscillatory one's ln|rho| / T, and ``relaxation`` the leading relaxation
    pole's (a multiplier on the positive real axis at the rate of a real exponent of the averaged system: the
    hysteretic ring's internal state), None if there is none. ``mode_hz`` is NaN: the leading
    multiplier's angle over 2 pi T (``multiplier_angle_hz``) is the growing motion's frequency only modulo 1/T (a
    multiplier cannot tell the lattice's copies apart), so no frequency is claimed. ``multipliers_abs``: the five
    largest moduli; ``orbit_closure``: how far the kept period is from closing (displacements, relative to their
    range over it); ``states``: the averaged system's, every one kept. ``max_steps``: a period that takes more
    monodromy steps than this gets no verdict either (its cost: about 0.3 ms a step for 208 states)."""
    from .check import _start
    from .stability import _default_orders, averaged_modes

    hb = sol.hb
    base_hz = np.asarray(sol.lin.base_hz, float)
    period = common_period(base_hz, max_period_s)
    # a verdict's keys are there without one (a curve's row reads them); a multiplier gives no whirl
    out = dict(method="monodromy", period_s=period, growth_rate_1_s=math.nan, mode_hz=math.nan, whirl=None)
    if period is None:
        freqs = ", ".join(f"{n} {f:.6g} Hz" for n, f in zip(hb.names, base_hz))
        longer = common_period(base_hz, LONGEST_STATED_S)
        said = f"; theirs is {longer:.4g} s (--monodromy-period)" if longer is not None else ""
        return dict(out, stable=None, reason=f"no common period up to {max_period_s:g} s ({freqs}){said}")
    sim = sol.simulation(record="all")
    steps = int(round(period / sim.dt))
    if steps < 32 or abs(steps * sim.dt - period) > 1e-9 * period:
        return dict(out, stable=None, reason=f"the time step {sim.dt:.6g} s does not divide the period {period:.6g} s")
    if max_steps is not None and steps * max(1, int(substeps)) > max_steps:
        return dict(
            out,
            stable=None,
            reason=f"the common period {1e3 * period:.4g} ms takes {steps * max(1, int(substeps))} steps, above the "
            f"{max_steps} allowed here (--stability monodromy runs it)",
        )
    _start(sim, sol)
    sim.advance(steps * max(0, int(settle_periods) - 1))
    before = np.array(sim.x, float)
    kept = sim.advance(steps)  # the kept period: its records are the states after each step
    X = np.vstack([before[None], kept.values])
    # each integrator step split in ``substeps``, the orbit taken as straight between its records
    m = max(1, int(substeps))
    d = X[1:] - X[:-1]
    X = np.vstack(
        [(X[:-1, None, :] + (np.arange(m) / m)[None, :, None] * d[:, None, :]).reshape(-1, X.shape[1]), X[-1:]]
    )
    red = averaged_modes(sol, tuple(_default_orders(hb).values()), math.inf, residual_flexibility=False)
    lam = red.lam
    t0 = float(kept.t[0]) - float(sim.dt)
    dt = float(sim.dt) / m
    steps *= m
    n = len(lam)
    phi, phi_half = np.eye(n, dtype=complex), np.eye(n, dtype=complex)
    for k0 in range(0, steps, CHUNK_STEPS):
        k1 = min(k0 + CHUNK_STEPS, steps)
        mid = 0.5 * (X[k0:k1] + X[k0 + 1 : k1 + 1])  # the state at each step's midpoint
        t_mid = t0 + (np.arange(k0, k1) + 0.5) * dt
        dG = _tangent_variation(sol, red, mid @ hb.S.T, t_mid)
        phi = _strang_steps(lam, red.left, red.right, dG, dt, phi)
        pairs = len(dG) // 2  # chunks are even but the last: an odd last step is held alone over dt
        phi_half = _strang_steps(
            lam, red.left, red.right, 0.5 * (dG[0 : 2 * pairs : 2] + dG[1 : 2 * pairs : 2]), 2 * dt, phi_half
        )
        if len(dG) % 2:
            phi_half = _strang_steps(lam, red.left, red.right, dG[-1:], dt, phi_half)
    rho = np.linalg.eigvals(phi)
    rho_half = np.linalg.eigvals(phi_half)
    order = np.argsort(-np.abs(rho))
    top = math.log(abs(rho[order[0]])) / period  # every multiplier's: the verdict
    scale = max(float(np.max(np.abs(lam))), 1.0)
    size = float(np.max(np.ptp(X, axis=0)))
    # the margin reported is the leading oscillatory multiplier's; a relaxation pole (the hysteretic ring's
    # internal state: a real exponent of the averaged system, a multiplier on the positive real axis) apart, as
    # Hill's method reports it, so that the oscillatory modes' margin shows
    relaxing = _relaxing(rho, lam, period)
    osc = [i for i in order if not relaxing[i]] or list(order)
    lead = rho[osc[0]]
    rate = math.log(abs(lead)) / period
    relax_half = _relaxing(rho_half, lam, period)
    half = np.abs(rho_half[~relax_half]) if (~relax_half).any() else np.abs(rho_half)
    rel = [i for i in order if relaxing[i]]
    return dict(
        out,
        stable=bool(top <= 1e-9 * scale),
        growth_rate_1_s=float(rate),
        growth_rate_half_steps_1_s=float(math.log(float(np.max(half))) / period),
        relaxation=dict(growth_rate_1_s=float(math.log(abs(rho[rel[0]])) / period), freq_hz=0.0, whirl=None)
        if rel
        else None,
        multiplier_angle_hz=float(abs(np.angle(lead)) / (2 * math.pi * period)),
        multipliers_abs=[float(abs(x)) for x in rho[order[:5]]],
        steps=int(steps),
        states=int(n),
        orbit_closure=float(np.max(np.abs(X[-1] - X[0])) / size) if size > 0 else 0.0,
    )


def _relaxing(rho: np.ndarray, lam: np.ndarray, period: float) -> np.ndarray:
    """Which multipliers are relaxation poles: on the positive real axis (no oscillation modulo 1/T) at the rate
    of one of the averaged system's real exponents (within 0.5 1/s or 5 %)."""
    from .stability import RELAXATION_HZ

    real = lam.real[np.abs(lam.imag) <= 2 * math.pi * RELAXATION_HZ]
    mu = np.log(np.maximum(np.abs(rho), 1e-300)) / period
    flat = np.abs(np.angle(rho)) <= 2 * math.pi * RELAXATION_HZ * period
    if not len(real):
        return np.zeros(len(rho), bool)
    near = np.abs(mu[:, None] - real[None, :]) <= np.maximum(0.5, 0.05 * np.abs(real))[None, :]
    return flat & near.any(axis=1)


def _tangent_variation(sol: HBSolution, red, u: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(len(t), n_u, n_u): the links' tangent dg/du at link coordinates ``u`` (len(t), n_u) [m] and times ``t``
    [s] (the cage angle the bearing law reads), about the torus mean the averaged modes hold."""
    hb = sol.hb
    theta_vc = 2 * math.pi * float(np.asarray(sol.lin.base_hz)[hb.names.index("f_vc")]) * t
    shaft = np.mod(theta_vc, 2 * math.pi) / hb.p.b_n_used  # as on the harmonic-balance grid
    _, dg = hb.grid_forces(np.ascontiguousarray(u), np.ascontiguousarray(shaft))
    return dg - red.D[0].real


#: at most this many columns are carried by the compiled loop (:func:`_carry`: the Lyapunov directions), more by
#: BLAS in Python (the monodromy's whole matrix)
CARRY_COMPILED_MAX = 16
#: phi_1 by its Taylor series where every step's ||X||_1 is below this (then 14 terms leave < 1e-16), else expm
PHI1_TAYLOR_NORM = 0.5
PHI1_TERMS = 14


def _phi1(X: np.ndarray) -> np.ndarray:
    """phi_1(X) = (e^X - I) / X for a stack of small square matrices (k, n, n): Horner's rule on sum X^j / (j+1)!
    where they are all small (the usual case: a step's rank-n_u part), else read off the exponential of
    [[X, I], [0, 0]] (its top right block)."""
    n = X.shape[-1]
    eye = np.eye(n)
    size = float(np.max(np.sum(np.abs(X), axis=-2))) if len(X) else 0.0
    if size <= PHI1_TAYLOR_NORM:
        # terms until the next one is below 1e-17 of the first (at most PHI1_TERMS)
        terms = next((j for j in range(1, PHI1_TERMS) if size ** (j + 1) / math.factorial(j + 2) < 1e-17), PHI1_TERMS)
        P = np.broadcast_to(eye, X.shape).astype(X.dtype)
        for j in range(terms, 0, -1):
            P = eye + np.matmul(X, P) / (j + 1)
        return P
    aug = np.zeros((len(X), 2 * n, 2 * n), X.dtype)
    aug[:, :n, :n] = X
    aug[:, :n, n:] = eye
    return scipy.linalg.expm(aug)[:, :n, n:]


def _strang_steps(lam, left, right, dG, dt: float, phi: np.ndarray, seen: list | None = None) -> np.ndarray:
    """``phi`` carried over the steps of length ``dt`` whose midpoint tangents are ``dG`` (k, n_u, n_u); with
    ``seen``, the link coordinates of its first column at each step's middle are appended to it."""
    half = np.exp(lam * (0.5 * dt))[:, None]
    # the rank-n_u part of step k is left dG_k right dt: its n_u x n_u core (right left) dG_k dt
    X = np.matmul(right @ left, dG) * dt  # (k, n_u, n_u)
    phi1 = _phi1(X)
    # each step is half e^(lam dt/2), the rank-n_u part, half again: one step's closing half and the next's
    # opening half are taken together, one diagonal scaling a step (compiled: a Python loop over the steps cost
    # ~100 us a step on a few directions, more than the arithmetic)
    record = seen is not None
    if phi.shape[1] > CARRY_COMPILED_MAX:
        # the monodromy's whole matrix: BLAS on n x n, where the compiled loop's temporaries made it slower
        # (the skew ring at 80 Hz: 11.2-12.4 s against 7.3-7.5 s)
        dGdt = dG * dt
        full = half * half
        phi = half * phi
        for k in range(len(dG)):
            at = right @ phi
            if record:
                seen.append(at[:, 0])
            phi += left @ (dGdt[k] @ (phi1[k] @ at))
            phi *= full if k < len(dG) - 1 else half
        return phi
    at = np.zeros((len(dG) if record else 0, len(right)), complex)
    phi = _carry(
        np.array(phi, complex),  # a copy: carried in place
        np.ascontiguousarray(left, complex),
        np.ascontiguousarray(dG * dt, complex),
        np.ascontiguousarray(phi1, complex),
        np.ascontiguousarray(right, complex),
        np.ascontiguousarray(half[:, 0], complex),
        at,
    )
    if record:
        seen.extend(at)
    return phi


@njit(cache=True)
def _carry(phi, left, dGdt, phi1, right, half, seen):  # pragma: no cover - compiled
    """The steps of :func:`_strang_steps`: phi <- half (phi + left dGdt_k phi1_k right phi) half, k by k; ``seen``
    (k, n_u) or (0, n_u): the link coordinates of phi's first column at each step's middle."""
    n, q = phi.shape
    steps = dGdt.shape[0]
    for i in range(n):
        for j in range(q):
            phi[i, j] *= half[i]
    for k in range(steps):
        at = right @ phi
        if seen.shape[0]:
            seen[k, :] = at[:, 0]
        phi = phi + left @ (dGdt[k] @ (phi1[k] @ at))
        last = k == steps - 1
        for i in range(n):
            s = half[i] if last else half[i] * half[i]
            for j in range(q):
                phi[i, j] *= s
    return phi


#: the Lyapunov verdict's defaults: how long the tangent is carried [s] after the orbit has run SETTLE_S from the
#: harmonic-balance state (0: the orbit is the run's own, from its start; a settle only shortens what an unstable
#: orbit's run allows before it leaves), how many random directions (the leading exponents, by QR every chunk),
#: the substeps
LYAPUNOV_S = 2.0
LYAPUNOV_SETTLE_S = 0.0
#: the first this long [s] of the tangent is not counted: the random directions align with the leading one
#: (the skew ring at 80 Hz: its first 0.1 s reads -48 to +390 1/s in turn, later blocks 23-35 about 32)
LYAPUNOV_ALIGN_S = 0.1
LYAPUNOV_VECTORS = 4
LYAPUNOV_SUBSTEPS = 2
#: the exponent's standard error is read off this many blocks of the run (each block's mean growth)
LYAPUNOV_BLOCKS = 8
#: the tangent is carried only while the run stays on the orbit: an unstable orbit's run leaves it (seeded by the
#: harmonic balance's truncation error), and past this share of the midspan p-p it is no longer that orbit's
LYAPUNOV_DEPARTURE = 0.1


def lyapunov_stability(
    sol: HBSolution,
    duration_s: float = LYAPUNOV_S,
    vectors: int = LYAPUNOV_VECTORS,
    substeps: int = LYAPUNOV_SUBSTEPS,
    settle_s: float = LYAPUNOV_SETTLE_S,
    align_s: float = LYAPUNOV_ALIGN_S,
    seed: int = 0,
    deadline=None,
) -> dict:
    """Stability of ``sol``'s steady state by its leading Lyapunov exponents: the linearised system along the orbit
    the time integrator runs from it (``settle_s`` first), carried ``duration_s`` on ``vectors`` random real
    directions with the monodromy's steps (:func:`_strang_steps`, every mode kept), re-orthonormalised by QR every
    chunk (Benettin's method): ``{method: "lyapunov", stable, growth_rate_1_s, growth_rate_se_1_s, exponents_1_s,
    mode_hz, whirl, duration_s, departed_at_s, steps, states, blocks_1_s, settled}``. The tangent is carried while
    the run stays within :data:`LYAPUNOV_DEPARTURE` of the midspan p-p of the harmonic-balance orbit
    (``departed_at_s``: where it left, None if it did not): an unstable orbit's run leaves it, and then
    ``duration_s`` is shorter.

    Where the base frequencies have no short common period (a quasi-periodic orbit), no monodromy exists and this
    is the exponent the orbit has: the mean growth over the run, which a single period or a short fit only
    samples (the drive line at 60 Hz: a period's growth varies 3.9-9.9 1/s along the run). The first
    ``align_s`` of the tangent (the random directions aligning with the leading ones) is not counted.
    ``blocks_1_s``: each of
    :data:`LYAPUNOV_BLOCKS` equal blocks' mean growth of the leading direction after it; ``growth_rate_se_1_s``
    their spread over sqrt(blocks), and ``settled`` whether the exponent is more than twice that from 0 (the verdict's
    sign is then not in doubt from the run's length). ``mode_hz``: the leading direction's dominant frequency at
    the link coordinates over the run's second half."""
    from ..analysis.spectrum import amplitude_spectrum
    from .check import _start
    from .harmonic_balance import past
    from .stability import _default_orders, averaged_modes

    hb = sol.hb
    p = sol.params()
    sim = sol.simulation(record="all")
    _start(sim, sol)
    sim.advance(int(round(settle_s / sim.dt)))
    mid = [sim.dof_names.index(f"shaft[{p.middle_node}].{c}") for c in "xy"]
    pp = float(max(sol.pp(p.middle_node)))
    departed = None
    red = averaged_modes(sol, tuple(_default_orders(hb).values()), math.inf, residual_flexibility=False)
    lam, V = red.lam, red.Vk
    n = len(lam)
    rng = np.random.default_rng(seed)
    q = max(1, min(int(vectors), n))
    phi = np.linalg.solve(V, rng.standard_normal((n, q)))  # real physical directions, in modal coordinates
    m = max(1, int(substeps))
    dt = float(sim.dt) / m
    total = int(round(duration_s / sim.dt))
    per = CHUNK_STEPS // m
    grows: list[np.ndarray] = []  # per chunk: each direction's log growth
    spans: list[float] = []  # per chunk: its length [s]
    seen: list[np.ndarray] = []  # the leading direction at the link coordinates, each step of the second half
    seen_log: list[tuple[int, float]] = []  # where each chunk's records start in it, and its log scale
    x_prev = np.array(sim.x, float)
    done = 0
    while done < total:
        if past(deadline):
            break
        chunk = sim.advance(min(per, total - done))
        if len(chunk.t) == 0:
            break
        X = np.vstack([x_prev[None], chunk.values])
        d = X[1:] - X[:-1]
        Xs = np.vstack(
            [(X[:-1, None, :] + (np.arange(m) / m)[None, :, None] * d[:, None, :]).reshape(-1, X.shape[1]), X[-1:]]
        )
        k = len(Xs) - 1
        t_mid = float(chunk.t[0]) - float(sim.dt) + (np.arange(k) + 0.5) * dt
        dG = _tangent_variation(sol, red, 0.5 * (Xs[:-1] + Xs[1:]) @ hb.S.T, t_mid)
        if done >= total // 2:
            seen_log.append((len(seen), float(sum(g[0] for g in grows))))
        phi = _strang_steps(lam, red.left, red.right, dG, dt, phi, seen if done >= total // 2 else None)
        # Gram-Schmidt in the physical state (real), so that the directions stay real ones
        Q, R = np.linalg.qr((V @ phi).real)
        grows.append(np.log(np.abs(np.diag(R))))
        spans.append(len(chunk.t) * float(sim.dt))
        sign = np.where(np.diag(R) < 0, -1.0, 1.0)
        phi = np.linalg.solve(V, Q * sign)
        x_prev = np.array(chunk.values[-1], float)
        done += len(chunk.t)
        here = sol.signals([sim.dof_names[i] for i in mid], chunk.t[-1:])[0]
        if np.max(np.abs(x_prev[mid] - here)) > LYAPUNOV_DEPARTURE * pp:
            departed = float(chunk.t[-1])
            break
    carried = done * float(sim.dt)
    out = dict(
        method="lyapunov",
        duration_s=carried,
        departed_at_s=departed,
        steps=int(done * m),
        states=int(n),
        mode_hz=math.nan,
    )
    # the random directions' alignment with the leading ones (align_s) is left out of the mean and the blocks
    G, span = np.asarray(grows), np.asarray(spans)
    first = int(np.searchsorted(np.cumsum(span), align_s * (1 - 1e-9)))
    G, span = G[first:], span[first:]
    if len(G) < 2 * LYAPUNOV_BLOCKS:
        return dict(
            out,
            stable=None,
            reason=f"the tangent was carried {carried:.3g} s, too short past its {align_s:g} s alignment",
            growth_rate_1_s=math.nan,
            whirl=None,
        )
    parts = np.array_split(np.arange(len(G)), LYAPUNOV_BLOCKS)
    blocks = np.array([G[b, 0].sum() / span[b].sum() for b in parts])
    exps = G.sum(axis=0) / span.sum()
    se = float(np.std(blocks, ddof=1) / math.sqrt(len(blocks)))
    freq = math.nan
    if len(seen) > 8:
        # the leading direction without its renormalisations and its exponential trend: its oscillation
        u = np.real(np.asarray(seen))  # (steps, n_u)
        t = np.arange(len(u)) * dt
        scale_log = np.zeros(len(u))
        for j, (at, c) in enumerate(seen_log):
            end = seen_log[j + 1][0] if j + 1 < len(seen_log) else len(u)
            scale_log[at:end] = c
        u = u * np.exp(scale_log - scale_log[0] - exps[0] * t)[:, None]
        row = int(np.argmax(np.ptp(u, axis=0)))
        f, amp = amplitude_spectrum(t, u[:, row])
        freq = float(f[1 + int(np.argmax(amp[1:]))]) if len(f) > 1 else math.nan
    scale = max(float(np.max(np.abs(lam))), 1.0)
    return dict(
        out,
        stable=bool(exps[0] <= 1e-9 * scale),
        growth_rate_1_s=float(exps[0]),
        growth_rate_se_1_s=se,
        exponents_1_s=[float(e) for e in exps],
        blocks_1_s=[float(b) for b in blocks],
        settled=bool(abs(exps[0]) > 2 * se),
        mode_hz=freq,
        whirl=None,
    )
