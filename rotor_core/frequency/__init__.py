"""Steady states in the frequency domain: multi-frequency harmonic balance (:mod:`.harmonic_balance`) on the
torus lattice of :mod:`.lattice`, and its continuation (:mod:`.continuation`)."""

from .harmonic_balance import HarmonicBalance, HBSolution, LinearParts
from .lattice import Lattice

__all__ = ["HBSolution", "HarmonicBalance", "Lattice", "LinearParts"]
