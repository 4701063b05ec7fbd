"""Analyses that take results (arrays, :class:`~rotor_core.results.SimulationResult`), not models."""

from .combination import combination_table, explain, relation_text
from .growth import dominant_frequency, growth_rate
from .poincare import classify, poincare_samples, zero_one_test
from .response import (
    amplitude_ratio,
    campbell_crossings,
    response_peaks,
    runup_envelope,
    single_amplitude,
    transmissibility,
)
from .spectrum import amplitude_spectrum, spectral_peaks
from .steady import Spectrum, SteadyState, result_combination_table, steady_state, tone_table, window_spectrum
from .thin import every_kth, peak_preserving

__all__ = [
    "Spectrum",
    "SteadyState",
    "amplitude_ratio",
    "amplitude_spectrum",
    "campbell_crossings",
    "classify",
    "combination_table",
    "every_kth",
    "dominant_frequency",
    "explain",
    "growth_rate",
    "peak_preserving",
    "poincare_samples",
    "relation_text",
    "response_peaks",
    "result_combination_table",
    "runup_envelope",
    "single_amplitude",
    "spectral_peaks",
    "steady_state",
    "tone_table",
    "transmissibility",
    "window_spectrum",
    "zero_one_test",
]
