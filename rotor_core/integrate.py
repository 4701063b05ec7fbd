"""Newmark time integration with Newton iterations on a few nonlinear coordinates, chunked and resumable.

The integrator knows no rotordynamics. It solves

    M a + (C + Omega(t) G) v + K x = f0 + sum_h (s_h sin(w_h t) + c_h cos(w_h t)) e_h
                                     + U (Omega^2 cos th + alpha sin th, Omega^2 sin th - alpha cos th) e_rot
                                     + S^T g(S x, t, th)

with M, C, G, K banded (half-bandwidth ``bw``), a speed profile Omega(t) (constant or ramped) with shaft angle
th, harmonic and rotating loads, and a local nonlinear force ``g`` on the few coordinates ``r = S x``. ``g`` is
a :class:`~rotor_core.elements.protocol.CompiledLaw` per group of links, bound as data
(:mod:`rotor_core.elements.compiled`): numba compiles, and caches across processes, one kernel per combination of
laws, so a new law needs no edit here and costs no speed.

Each step is implicit (Newmark, average acceleration by default). Because the nonlinearity lives in
``m = len(r)`` coordinates only, the step is solved exactly around one factorisation of the effective stiffness
``K_hat = K + a0 M + a1 (C + Omega G)``:

    x = x_lin + Z g(r),    r = S x_lin + A g(r),    Z = K_hat^-1 S^T,  A = S Z   (m x m)

Newton works on the m-vector r alone; the full state follows from one rank-m update.

Why a dense inverse: for the ~100 DOFs of this model a dense, contiguous matrix-vector product with K_hat^-1
(four rows at a time, 0.80 us measured for n = 92) beats the banded triangular solves (a dependency chain
through every row, ~1.6 us measured). The M and C products stay banded, stored diagonal by diagonal so each
diagonal is one contiguous vectorised sweep (0.35 us for both, against 0.97 us row by row: see
``benchmarks/bench_solver.py``). The inverse is made once at constant speed. On a speed ramp it is remade
whenever the speed has moved by more than ``refactor_tol`` times the top speed since the last one, so the
gyroscopic term is within that fraction of its top-speed value of the exact ramp's (1e-3 by default: about 1000
inversions over the paper's run-up; the unbalance force and the link laws follow the exact ramp every step).
The inverse is written out (Gauss-Jordan) rather than taken from LAPACK so it runs in the calling thread on
every machine, whatever BLAS threading is set.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np


class Status(IntEnum):
    """How a chunk ended."""

    OK = 0
    DIVERGED = 1  # a link coordinate (a bearing's relative displacement) left its bound: the physical verdict
    NEWTON_FAILED = 2  # the link forces could not be balanced within newton_max iterations
    NUMERIC_GUARD = 3  # some DOF left the numerical guard or became non-finite


class Banded(NamedTuple):
    """M, C, G, K in diagonal-major band storage ``B[k, i] = A[i, i + k - bw]`` (see :func:`to_band`)."""

    mass: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    stiffness: np.ndarray
    bw: int


class Loads(NamedTuple):
    """Constant, harmonic and rotating (unbalance) loads."""

    constant: np.ndarray  # f0 [N]
    harm_dof: np.ndarray  # int64
    harm_sin: np.ndarray  # [N]
    harm_cos: np.ndarray  # [N]
    harm_w: np.ndarray  # [rad/s]
    rot_dof: np.ndarray  # int64 (x, y) of the unbalance node
    rot_u: float  # U [kg m]


class Speed(NamedTuple):
    omega0: float  # [rad/s]
    alpha: float  # [rad/s^2]
    omega_max: float  # [rad/s]


class Links(NamedTuple):
    """The link coordinates r = S x (S in sparse row form) and the compiled law's data (one row each)."""

    ptr: np.ndarray
    col: np.ndarray
    val: np.ndarray
    params: np.ndarray
    work: np.ndarray


class Controls(NamedTuple):
    beta: float
    gamma: float
    limit: float  # |x| guard [m or rad] on every DOF (numerics, not physics)
    link_limit: float  # |r| bound [m] on every link coordinate past which the run has diverged
    newton_tol: float  # [m], on the link coordinates
    newton_max: int
    refactor_tol: float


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


def banded(M: np.ndarray, C: np.ndarray, G: np.ndarray, K: np.ndarray) -> Banded:
    bw = bandwidth(M, C, G, K)
    return Banded(to_band(M, bw), to_band(C, bw), to_band(G, bw), to_band(K, bw), bw)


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
