"""Steady states in the frequency domain: multi-frequency harmonic balance (:mod:`.harmonic_balance`) on the
torus lattice of :mod:`.lattice`, its continuation (:mod:`.continuation`), the stability of its solutions by
Hill's method (:mod:`.stability`) and their check in the time domain (:mod:`.check`)."""

from .continuation import stability
from .harmonic_balance import HarmonicBalance, HBSolution, LinearParts, default_orders
from .lattice import Lattice
from .stability import averaged_stability, hill_stability

__all__ = [
    "HBSolution",
    "HarmonicBalance",
    "Lattice",
    "LinearParts",
    "averaged_stability",
    "default_orders",
    "hill_stability",
    "stability",
]
