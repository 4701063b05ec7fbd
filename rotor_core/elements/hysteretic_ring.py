"""A causal, passive rubber ring with a constant loss factor over a stated band (``ring_model="hysteretic"``).

The paper's ring law ``k1 (1 + i eta)`` (eq. 9) is a frequency-domain statement: a constant loss factor at every
frequency. Written literally in the time domain (eq. 10, :mod:`rings`, ``skew``) it is circulatory, not a damper.
A causal material with a constant loss factor must have a storage stiffness that rises slowly with frequency
(Kramers-Kronig: about as ``f^(2 atan(eta) / pi)``, 7.6 % per decade for eta = 0.12), so no real rubber is
``k1 (1 + i eta)`` at every frequency either.

This element is a generalized Kelvin chain (a retardation spectrum): from the outer ring to the support, a glassy
spring ``k0`` then ``N`` Kelvin-Voigt units (spring ``k_j`` parallel with dashpot ``c_j``) in series, each
direction alike. Its compliance is ``J(w) = 1/k0 + sum_j 1/(k_j + i w c_j)``. Every part is a spring or a
dashpot with a non-negative constant, so the ring dissipates energy for any motion (forward or backward whirl,
straight lines) and is causal. The retardation frequencies ``k_j / (2 pi c_j)`` are spaced 1.5 per decade over
the band widened by half a decade each side; the compliances are a non-negative least-squares fit of
``J'' = eta J'`` over the band, scaled so that the storage stiffness ``Re(1/J)`` equals ``k1`` at
``reference_hz``. The spectrum is widened and refined (``TRIES``) until the loss factor stays within 2 % of eta
over the band. For the paper's ring (eta = 0.12) that is 6 units, eta within 1 % over 5-1000 Hz, the storage
stiffness 0.81 k1 at 5 Hz and 1.22 k1 at 1000 Hz (f_ref = 75 Hz), and the relaxed (static) stiffness 0.69 k1.

The chain's N massless nodes are internal coordinates (bodies ``ring_<side>_<j>``, x and y) that stand between
the support and the outer ring in the DOF map; each couples only to its neighbours, so the matrices keep the
paper layout's bandwidth. Being massless, they make the mass matrix singular: the modal analysis then solves
the generalised eigenproblem and the integrator starts them with a consistent acceleration.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg
from scipy.optimize import lsq_linear

from .protocol import Block, Body, two_point

BAND_HZ = (5.0, 1000.0)  # where the loss factor is held constant (the paper's base-excitation range and beyond)
# (decades the retardation frequencies reach beyond the band each side, units per decade), tried in turn until
# the fit holds: the first serves eta up to about 1 with 6 units; larger eta needs the wider spectrum
TRIES = [(0.5, 1.5), (0.5, 2.0), (1.0, 1.5), (1.0, 2.0), (1.0, 3.0), (1.5, 3.0)]
FIT_TOLERANCE = 0.02  # the loss factor's largest relative deviation from eta over the band


@dataclass(frozen=True)
class KelvinChain:
    """Spring-dashpot chain from the outer ring (point 0) to the support (last point): element i joins point i
    to point i+1 with stiffness ``stiffness[i]`` [N/m] and damping ``damping[i]`` [N s/m] in parallel."""

    stiffness: np.ndarray
    damping: np.ndarray

    @property
    def n_internal(self) -> int:
        return len(self.stiffness) - 1

    def matrices(self, dim: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """(K, C) on the chain's points [outer ring, internal 1..N, support], ``dim`` components per point."""
        n = len(self.stiffness) + 1
        K, C = np.zeros((n, n)), np.zeros((n, n))
        for i, (k, c) in enumerate(zip(self.stiffness, self.damping)):
            for target, value in ((K, k), (C, c)):
                target[np.ix_([i, i + 1], [i, i + 1])] += value * np.array([[1.0, -1.0], [-1.0, 1.0]])
        eye = np.eye(dim)
        return np.kron(K, eye), np.kron(C, eye)

    def complex_stiffness(self, freq_hz: np.ndarray | float) -> np.ndarray:
        """Two-point dynamic stiffness F/u [N/m] (u = outer ring - support), by condensing the internal points of
        ``K + i w C`` (no formula of the fit is used: this is what the assembled matrices do)."""
        K, C = self.matrices()
        out = []
        for f in np.atleast_1d(freq_hz):
            Z = K + 2j * np.pi * f * C
            i, e = slice(1, -1), [0, Z.shape[0] - 1]
            Zee = Z[np.ix_(e, e)]
            if self.n_internal:
                Zie = Z[i][:, e]
                Zee = Zee - Z[e][:, i] @ scipy.linalg.solve(Z[i, i], Zie)
            out.append(Zee[0, 0])  # force on the outer ring per unit outer ring displacement, support held
        return np.array(out) if np.ndim(freq_hz) else out[0]


def fit_chain(k1: float, eta: float, reference_hz: float, band_hz: tuple[float, float] = BAND_HZ) -> KelvinChain:
    """The Kelvin chain whose loss factor is eta (within FIT_TOLERANCE) over ``band_hz`` and whose storage
    stiffness is k1 at ``reference_hz``. A pure function of its arguments, fitted once per set of them (the
    parameter check, the model check and each ring's element ask for the same fit: 30 ms each); the chain's
    arrays are read-only, since every caller shares them."""
    return _fitted(float(k1), float(eta), float(reference_hz), tuple(float(b) for b in band_hz))


@functools.lru_cache(maxsize=256)
def _fitted(k1: float, eta: float, reference_hz: float, band_hz: tuple[float, float]) -> KelvinChain:
    chain = _fit_chain(k1, eta, reference_hz, band_hz)
    for a in (chain.stiffness, chain.damping):
        a.setflags(write=False)
    return chain


def _fit_chain(k1: float, eta: float, reference_hz: float, band_hz: tuple[float, float]) -> KelvinChain:
    if eta == 0.0:
        return KelvinChain(np.array([k1]), np.array([0.0]))
    f = np.logspace(np.log10(band_hz[0]), np.log10(band_hz[1]), 200)
    for pad, per_decade in TRIES:
        chain, K = _fit(k1, eta, reference_hz, band_hz, f, pad, per_decade)
        if np.max(np.abs(K.imag / K.real / eta - 1.0)) <= FIT_TOLERANCE:
            break
    deviation = np.max(np.abs(K.imag / K.real / eta - 1.0))
    if deviation > FIT_TOLERANCE:
        raise ValueError(
            f"the hysteretic ring cannot hold eta = {eta:g} within {FIT_TOLERANCE:.0%} over "
            f"{band_hz[0]:g}-{band_hz[1]:g} Hz (best fit deviates {deviation:.1%}); use a smaller loss factor"
        )
    return chain


def _fit(k1, eta, reference_hz, band_hz, f, pad, per_decade):
    lo, hi = np.log10(band_hz[0]) - pad, np.log10(band_hz[1]) + pad
    n = int(np.ceil((hi - lo) * per_decade)) + 1
    theta = 1.0 / (2 * np.pi * np.logspace(lo, hi, n))  # retardation times [s]

    def columns(freq):
        wt = 2 * np.pi * np.atleast_1d(freq)[:, None] * theta
        one = np.ones((wt.shape[0], 1))
        # compliance J = J' - i J'' of [glassy spring, unit 1..n], per unit compliance of each
        return np.hstack([one, 1 / (1 + wt**2)]), np.hstack([0 * one, wt / (1 + wt**2)])

    Jp, Jpp = columns(f)
    ref_p, _ = columns(reference_hz)
    weight = np.ones(len(f))
    for _ in range(3):  # relative residual: weight each row by the previous fit's 1 / (eta J')
        A = np.vstack([(Jpp - eta * Jp) * weight[:, None], 1e3 * ref_p])
        b = np.concatenate([np.zeros(len(f)), [1e3]])
        comp = lsq_linear(A, b, bounds=(0.0, np.inf)).x
        weight = 1.0 / (eta * (Jp @ comp))
    keep = comp[1:] > 1e-9 * comp.max()
    stiff = [1.0 / comp[0]] if comp[0] > 1e-9 * comp.max() else []
    damp = [0.0] if stiff else []
    stiff += list(1.0 / comp[1:][keep])
    damp += list(theta[keep] / comp[1:][keep])
    chain = KelvinChain(np.array(stiff), np.array(damp))
    scale = k1 / chain.complex_stiffness(reference_hz).real
    chain = KelvinChain(chain.stiffness * scale, chain.damping * scale)
    return chain, chain.complex_stiffness(f)


@dataclass(frozen=True)
class HystereticRing:
    stiffness: float  # k1 [N/m], the storage stiffness at reference_hz
    loss_factor: float  # eta [-], held over BAND_HZ
    reference_hz: float
    side: str = "left"
    model: str = field(default="hysteretic", init=False)

    @cached_property
    def chain(self) -> KelvinChain:
        return fit_chain(self.stiffness, self.loss_factor, self.reference_hz)

    def _node(self, j: int) -> str:
        return f"ring_{self.side}_{j}"

    def bodies(self) -> list[Body]:
        """Internal nodes from the support side to the outer ring side (the station's chain order)."""
        return [Body(self._node(j)) for j in range(self.chain.n_internal, 0, -1)]

    def blocks(self) -> list[Block]:
        points = [f"outer_ring_{self.side}"] + [self._node(j) for j in range(1, self.chain.n_internal + 1)]
        points.append(f"support_{self.side}")
        blocks = []
        for i, (k, c) in enumerate(zip(self.chain.stiffness, self.chain.damping)):
            dofs = [f"{points[i]}.x", f"{points[i]}.y", f"{points[i + 1]}.x", f"{points[i + 1]}.y"]
            blocks.append(Block(dofs, stiffness=two_point(np.eye(2) * k), damping=two_point(np.eye(2) * c)))
        return blocks

    def complex_stiffness(self, freq_hz):
        return self.chain.complex_stiffness(freq_hz)

    @property
    def static_stiffness(self) -> float:
        """The relaxed (zero-frequency) stiffness [N/m]: all springs in series."""
        return float(1.0 / np.sum(1.0 / self.chain.stiffness))

    def storage_rise(self, band_hz: tuple[float, float] = BAND_HZ) -> float:
        """Storage stiffness at the band's top over that at its bottom [-] (causality's price)."""
        lo, hi = self.chain.complex_stiffness(np.array(band_hz)).real
        return float(hi / lo)
