"""The harmonics of a multi-frequency response and the torus grid they are evaluated on.

A steady response forced at d incommensurate base frequencies f_1..f_d (the base excitation f_base, the
ball-pass frequency f_vc, the rotation f_rot) lives on a d-torus: u(t) = U(theta_1, ..., theta_d) with
theta_j = 2 pi f_j t. Its harmonics are the lattice frequencies k . f for integer vectors k; the truncation
keeps every k with |k|_1 <= ``order`` (the sum of |k_j|, so combination tones up to that order) and, of k and
-k, the one whose first nonzero component is positive. In real form each coordinate is
``a_0 + sum_k a_k cos(k . theta) + b_k sin(k . theta)``; :meth:`Lattice.basis` evaluates those functions on a
uniform grid of the torus (``points`` per dimension, more than twice the order so that the basis stays
orthogonal there) and :meth:`Lattice.projection` takes grid samples back to coefficients, the discrete Fourier
transform of the alternating frequency-time scheme (as matrices: the sizes here are small).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Lattice:
    dims: int
    order: int
    points: int | None = None  # grid points per torus dimension; None: 4 x order (at least 16), even
    ks: np.ndarray = field(init=False)  # (n_h, dims) integer; row 0 is k = 0

    def __post_init__(self) -> None:
        if self.dims < 1 or self.order < 1:
            raise ValueError(f"lattice: dims and order must be >= 1, got {self.dims}, {self.order}")
        rng = range(-self.order, self.order + 1)
        keep = [np.zeros(self.dims, int)]
        for k in itertools.product(rng, repeat=self.dims):
            k = np.array(k)
            if 0 < np.abs(k).sum() <= self.order and k[np.flatnonzero(k)[0]] > 0:
                keep.append(k)
        self.ks = np.array(keep)
        n = self.points or max(16, 4 * self.order)
        self.points = int(n + (n % 2))
        if self.points <= 2 * self.order:
            raise ValueError(f"lattice: {self.points} grid points per dimension cannot hold order {self.order}")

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
        """(points^dims, dims) torus angles [rad] of the uniform grid."""
        axis = 2 * np.pi * np.arange(self.points) / self.points
        return np.array(list(itertools.product(axis, repeat=self.dims)))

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
