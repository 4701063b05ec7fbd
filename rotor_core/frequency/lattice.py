"""The harmonics of a multi-frequency response and the torus grid they are evaluated on.

A steady response forced at d incommensurate base frequencies f_1..f_d (the base excitation f_base, the
ball-pass frequency f_vc, the rotation f_rot) lives on a d-torus: u(t) = U(theta_1, ..., theta_d) with
theta_j = 2 pi f_j t. Its harmonics are the lattice frequencies k . f for integer vectors k. The truncation
keeps every k with ``sum_j |k_j| / H_j <= 1`` (H_j: the order of frequency j; with one order H for all, the
combination tones up to |k|_1 <= H) and, of k and -k, the one whose first nonzero component is positive.
Orders per frequency exist because the clearance makes one excitation's harmonics far richer than the
others': the bearing closes once per f_base cycle, so f_base's 8th-12th harmonics can excite a shaft mode
(about 1.9 kHz here) while the VC modulation needs few sidebands (benchmarks/bench_frc.py measures it).

In real form each coordinate is ``a_0 + sum_k a_k cos(k . theta) + b_k sin(k . theta)``;
:meth:`Lattice.basis` evaluates those functions on a uniform grid of the torus (``points_j`` per dimension,
more than twice H_j so that the basis stays orthogonal there) and :meth:`Lattice.projection` takes grid samples
back to coefficients, the discrete Fourier transform of the alternating frequency-time scheme (as matrices: the
sizes here are small). :meth:`Lattice.spectrum` is the same transform by FFT for every lattice vector at once,
which the Jacobian and Hill's method read at sums and differences of harmonics.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np


@dataclass
class Lattice:
    dims: int
    order: int | tuple  # H, or H_j per dimension
    points: int | tuple | None = None  # grid points per dimension; None: 4 H_j (at least 16), even
    ks: np.ndarray = field(init=False)  # (n_h, dims) integer; row 0 is k = 0
    orders: tuple = field(init=False)  # H_j per dimension
    shape: tuple = field(init=False)  # grid points per dimension

    def __post_init__(self) -> None:
        orders = (self.order,) * self.dims if np.ndim(self.order) == 0 else tuple(self.order)
        if self.dims < 1 or len(orders) != self.dims or min(orders) < 1:
            raise ValueError(f"lattice: {self.dims} dimensions need as many orders >= 1, got {self.order}")
        self.orders = tuple(int(h) for h in orders)
        H = np.array(self.orders, float)
        rng = [range(-h, h + 1) for h in self.orders]
        keep = [np.zeros(self.dims, int)]
        for k in itertools.product(*rng):
            k = np.array(k)
            if np.any(k) and np.sum(np.abs(k) / H) <= 1 + 1e-12 and k[np.flatnonzero(k)[0]] > 0:
                keep.append(k)
        self.ks = np.array(keep)
        pts = self.points
        if pts is None:
            pts = tuple(max(16, 4 * h) for h in self.orders)
        elif np.ndim(pts) == 0:
            pts = (int(pts),) * self.dims
        self.shape = tuple(int(n + (n % 2)) for n in pts)
        for n, h in zip(self.shape, self.orders):
            if n <= 2 * h:
                raise ValueError(f"lattice: {n} grid points per dimension cannot hold order {h}")
        self.points = self.shape[0] if len(set(self.shape)) == 1 else self.shape

    @property
    def n_harmonics(self) -> int:
        """Harmonics including the mean."""
        return len(self.ks)

    @property
    def n_coefficients(self) -> int:
        """Real coefficients per coordinate: a_0, then a_k and b_k for every k != 0."""
        return 2 * len(self.ks) - 1

    def frequencies(self, base_hz: np.ndarray) -> np.ndarray:
        """Each harmonic's frequency k . f [Hz] (may be negative: k has mixed signs)."""
        return self.ks @ np.asarray(base_hz, float)

    def grid(self) -> np.ndarray:
        """(prod(shape), dims) torus angles [rad] of the uniform grid (the first dimension varies slowest)."""
        axes = [2 * np.pi * np.arange(n) / n for n in self.shape]
        return np.array(list(itertools.product(*axes)))

    def basis(self, angles: np.ndarray | None = None) -> np.ndarray:
        """(samples, n_coefficients): [1, cos(k . theta) ..., sin(k . theta) ...] at the given torus angles
        (default: the grid)."""
        angles = self.grid() if angles is None else np.atleast_2d(angles)
        phase = angles @ self.ks[1:].T
        return np.hstack([np.ones((len(angles), 1)), np.cos(phase), np.sin(phase)])

    def projection(self) -> np.ndarray:
        """(n_coefficients, grid samples): grid samples to coefficients (exact for the basis functions)."""
        gamma = self.basis()
        weights = np.full(self.n_coefficients, 2.0 / len(gamma))
        weights[0] = 1.0 / len(gamma)
        return weights[:, None] * gamma.T

    def spectrum(self, samples: np.ndarray) -> np.ndarray:
        """Complex Fourier coefficients of grid samples (grid, ...): ``F[m] = mean(f exp(-i m . theta))`` for
        every m modulo the grid, flattened (read them with :meth:`index`)."""
        n = len(samples)
        F = np.fft.fftn(samples.reshape(self.shape + samples.shape[1:]), axes=tuple(range(self.dims)))
        return F.reshape((n,) + samples.shape[1:]) / n

    def index(self, ks: np.ndarray) -> np.ndarray:
        """Flat positions in :meth:`spectrum` of the integer vectors ``ks`` (..., dims), modulo the grid."""
        ks = np.asarray(ks)
        wrapped = [np.mod(ks[..., j], n) for j, n in enumerate(self.shape)]
        return np.ravel_multi_index(wrapped, self.shape)

    def full(self) -> np.ndarray:
        """(2 n_h - 1, dims): the lattice with both signs, [0, k..., -k...] (Hill's method needs them all)."""
        return np.vstack([self.ks, -self.ks[1:]])


#: a frequency ratio f_j / f_1 is taken as rational p/q when |f_1 p/q - f_j| <= this times f_j, q at most
#: MAX_DENOMINATOR
RATIONAL_TOL = 1e-9
MAX_DENOMINATOR = 1000


def common_period(freqs_hz, max_period_s: float = 0.25) -> float | None:
    """The shortest T [s] with every f_j T an integer (f_j > 0 [Hz]), or None when there is none up to
    ``max_period_s`` (ratios f_j / f_1 not rational to :data:`RATIONAL_TOL` with denominators up to
    :data:`MAX_DENOMINATOR`, or a common period longer than that).

    The ratios decide it, not the frequencies themselves: with B_N = 3.2, f_vc = 16/5 f_rot at every speed, so
    the response is periodic with T = 5 / f_rot however irrational f_rot is (1234.5678 rpm: T = 0.243 s)."""
    freqs = [float(f) for f in freqs_hz]
    if not freqs or any(not math.isfinite(f) or f <= 0 for f in freqs):
        return None
    ratios = []
    for f in freqs:
        q = Fraction(f / freqs[0]).limit_denominator(MAX_DENOMINATOR)
        if abs(float(q) * freqs[0] - f) > RATIONAL_TOL * f:
            return None
        ratios.append(q)
    # f_j = f_1 p_j / q_j = (f_1 / Q) n_j with Q = lcm(q_j), n_j = p_j Q / q_j: the common f_0 = f_1 gcd(n_j) / Q
    lcm_den = math.lcm(*(q.denominator for q in ratios))
    g = math.gcd(*(q.numerator * (lcm_den // q.denominator) for q in ratios))
    period = lcm_den / (g * freqs[0])
    return period if period <= max_period_s * (1 + 1e-12) else None
