"""Newmark time integration with Newton iterations on a few nonlinear coordinates, chunked and resumable.

The integrator knows no rotordynamics. It solves

    M a + (C + Omega(t) G) v + (K + Omega(t) N) x = f0 + sum_h (s_h sin(w_h t) + c_h cos(w_h t)) e_h
                                     + U (Omega^2 cos th + alpha sin th, Omega^2 sin th - alpha cos th) e_rot
                                     + S^T g(S x, t, th)

with M, C, G, K, N banded (half-bandwidth ``bw``; N, rotating damping's circulatory part, is zero unless a
model states rotating damping), a speed profile Omega(t) (constant or ramped) with shaft angle
th, harmonic and rotating loads, and a local nonlinear force ``g`` on the few coordinates ``r = S x``. ``g`` is
a :class:`~rotor_core.elements.protocol.CompiledLaw` per group of links, bound as data
(:mod:`rotor_core.elements.compiled`): numba compiles, and caches across processes, one kernel per combination of
laws, so a new law needs no edit here and costs no speed.

Each step is implicit (Newmark, average acceleration by default). Because the nonlinearity lives in
``m = len(r)`` coordinates only, the step is solved exactly around one factorisation of the effective stiffness
``K_hat = K + Omega N + a0 M + a1 (C + Omega G)``:

    x = x_lin + Z g(r),    r = S x_lin + A g(r),    Z = K_hat^-1 S^T,  A = S Z   (m x m)

Newton works on the m-vector r alone; the full state follows from one rank-m update.

Why a dense inverse, and when a band instead: for about 100 DOFs a dense, contiguous matrix-vector product
with K_hat^-1 (four rows at a time) beats triangular solves in the band, whose cost per row has a fixed part;
its cost grows as n^2, the band's as n bw, so above n ~ 100 + 5 bw (:func:`prefers_band`) the kernel solves with
K_hat's banded LU factors instead, column-oriented so each solved unknown updates the next bw rows in one
contiguous sweep (figures: ``benchmarks/bench_models.py`` and the README). The M and C products stay banded,
stored diagonal by diagonal so each diagonal is one contiguous vectorised sweep (``benchmarks/bench_solver.py``).
The inverse is made once at constant speed. On a speed ramp it is remade
whenever the speed has moved by more than ``refactor_tol`` times the top speed since the last one, so the
gyroscopic (and circulatory) term is within that fraction of its top-speed value of the exact ramp's (1e-3 by
default: about 1000 inversions over the paper's run-up; the unbalance force and the link laws follow the exact
ramp every step).
The inverse (Gauss-Jordan) and the factors are written out rather than taken from LAPACK so they run in the
calling thread on every machine, whatever BLAS threading is set.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .status import Status  # noqa: F401  (rotor_core.integrate.Status: what a chunk returns)


class Banded(NamedTuple):
    """M, C, G, K, N in diagonal-major band storage ``B[k, i] = A[i, i + k - bw]`` (see :func:`to_band`)."""

    mass: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    stiffness: np.ndarray
    bw: int
    circulatory: np.ndarray  # N, per unit spin speed; zeros without rotating damping


class Loads(NamedTuple):
    """Constant, harmonic and rotating (unbalance) loads."""

    constant: np.ndarray  # f0 [N]
    harm_dof: np.ndarray  # int64
    harm_sin: np.ndarray  # [N]
    harm_cos: np.ndarray  # [N]
    harm_w: np.ndarray  # [rad/s]
    rot_dof: np.ndarray  # int64 (x, y) of the unbalance node
    rot_u: float  # U [kg m]
    # foundation motion sampled on the step grid (sample j at t = j h, repeating past the end):
    # rhs[table_dof] += table_k u_b[j, table_axis] + table_c u_b'[j, table_axis]
    table_dof: np.ndarray = np.zeros(0, np.int64)
    table_axis: np.ndarray = np.zeros(0, np.int64)
    table_k: np.ndarray = np.zeros(0)  # [N/m]
    table_c: np.ndarray = np.zeros(0)  # [N s/m]
    table_x: np.ndarray = np.zeros((1, 2))  # [m]
    table_v: np.ndarray = np.zeros((1, 2))  # [m/s]


class Speed(NamedTuple):
    omega0: float  # [rad/s]
    alpha: float  # [rad/s^2]
    omega_max: float  # [rad/s]
    factor_at: float = math.nan  # [rad/s] a ramp's segment: the speed the previous one last factored at


class Links(NamedTuple):
    """The link coordinates r = S x (S in sparse row form) and the compiled law's data (one row each)."""

    ptr: np.ndarray
    col: np.ndarray
    val: np.ndarray
    params: np.ndarray
    work: np.ndarray


class BandFactors(NamedTuple):
    """Room for K_hat's banded LU factors (n x bw columns of L and U, the pivots' reciprocals and a sweep of
    n + 2 bw), or (1, 1) placeholders: the kernel then uses the dense inverse. See :func:`band_factors`."""

    lower: np.ndarray
    upper: np.ndarray
    pivot_inv: np.ndarray
    work: np.ndarray


NO_BAND = BandFactors(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1), np.zeros(1))


def prefers_band(n: int, bw: int) -> bool:
    """Whether banded triangular solves beat the dense inverse's product for n DOFs at half-bandwidth bw.
    Measured on this project's machine (``benchmarks/bench_models.py``): a solve costs about 12 ns + 0.6 bw ns
    a row, the dense product 0.125 n ns a row, so the band pays above n ~ 100 + 5 bw. The paper's machine
    (92 DOFs, bw 7) and the drive line (164, bw 23) stay dense, bit for bit as before."""
    return n > 100 + 5 * bw


def band_factors(n: int, bw: int, solver: str = "auto") -> BandFactors:
    """The kernel's linear solver for n DOFs at half-bandwidth bw: ``solver`` "dense" (K_hat^-1, a contiguous
    product a step), "banded" (LU factors in the band, two sweeps a step) or "auto" (:func:`prefers_band`)."""
    if solver not in ("auto", "dense", "banded"):
        raise ValueError(f"linear solver: 'auto', 'dense' or 'banded', got {solver!r}")
    if solver == "dense" or n < 2 or bw < 1 or (solver == "auto" and not prefers_band(n, bw)):
        return NO_BAND
    return BandFactors(np.zeros((n, bw)), np.zeros((n, bw)), np.zeros(n), np.zeros(n + 2 * bw))


class Controls(NamedTuple):
    beta: float
    gamma: float
    limit: float  # |x| guard [m or rad] on every DOF (numerics, not physics)
    link_limit: float  # |r| bound [m] on every link coordinate past which the run has diverged
    newton_tol: float  # [m], on the link coordinates
    newton_max: int
    refactor_tol: float
    band: BandFactors = NO_BAND  # the linear solver: banded factors, or placeholders for the dense inverse


class Recorder(NamedTuple):
    idx: np.ndarray  # DOF indices to keep
    every: int  # keep every k-th step (global step index)
    out: np.ndarray  # (capacity, len(idx))
    t: np.ndarray  # (capacity,)


class State(NamedTuple):
    """x, v, a (advanced in place) and the link coordinates at the last three steps (Newton's start)."""

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    link_history: np.ndarray  # (3, m)


def to_band(A: np.ndarray, bw: int) -> np.ndarray:
    """Diagonal-major band storage B[k, i] = A[i, i + k - bw] for |k - bw| <= bw; checks nothing is lost."""
    n = A.shape[0]
    B = np.zeros((2 * bw + 1, n))
    for k in range(2 * bw + 1):
        off = k - bw
        i = np.arange(max(0, -off), min(n, n - off))
        B[k, i] = A[i, i + off]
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


def banded(M: np.ndarray, C: np.ndarray, G: np.ndarray, K: np.ndarray, N: np.ndarray | None = None) -> Banded:
    """The band storage of M, C, G, K and the circulatory N (None: zeros)."""
    bw = bandwidth(M, C, G, K, *(() if N is None else (N,)))
    Kb = to_band(K, bw)
    Nb = np.zeros_like(Kb) if N is None else to_band(N, bw)
    return Banded(to_band(M, bw), to_band(C, bw), to_band(G, bw), Kb, bw, Nb)


def sparse_rows(S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(row pointers, columns, values) of a matrix with few nonzeros per row."""
    ptr = np.zeros(S.shape[0] + 1, np.int64)
    cols, vals = [], []
    for i, row in enumerate(S):
        nz = np.flatnonzero(row)
        cols.extend(nz)
        vals.extend(row[nz])
        ptr[i + 1] = len(cols)
    return ptr, np.array(cols, np.int64), np.array(vals, float)


# ---------------------------------------------------------------------- one kernel per combination of laws
_KERNELS: dict = {}


def kernel_for(groups: list) -> object:
    """The compiled ``run_chunk`` for link laws ``groups`` (:class:`~rotor_core.elements.protocol.CompiledLaw`
    per group of stacked links, in coordinate order): the kernel of their binding
    (:func:`rotor_core.elements.compiled.bind`), made once per binding in this process and cached by numba
    across processes."""
    from .elements.compiled import bind
    from .kernel import run_chunk_for

    binding = bind(groups)
    if binding.key not in _KERNELS:
        _KERNELS[binding.key] = run_chunk_for(binding.prepare, binding.force, binding.salt)
    return _KERNELS[binding.key]


def run_chunk(
    n_steps: int,
    step0: int,
    h: float,
    state: State,
    lin: Banded,
    loads: Loads,
    speed: Speed,
    links: Links,
    ctl: Controls,
    rec: Recorder,
) -> tuple[int, int, int, int]:
    """The kernel of a model with no nonlinear links (a linear one); :func:`kernel_for` gives any other."""
    return kernel_for([])(n_steps, step0, h, state, lin, loads, speed, links, ctl, rec)
