"""Analyses that take results (arrays, :class:`~rotor_core.results.SimulationResult`), not models."""
from .spectrum import amplitude_spectrum, spectral_peaks

__all__ = ["amplitude_spectrum", "spectral_peaks"]
