"""Analyses that take results (arrays, :class:`~rotor_core.results.SimulationResult`), not models."""
from .spectrum import amplitude_spectrum, decimate_max, spectral_peaks
from .combination import combination_table, explain, relation_text, result_combination_table
from .response import (amplitude_ratio, campbell_crossings, response_peaks, runup_envelope, single_amplitude,
                       transmissibility)

__all__ = ["amplitude_spectrum", "decimate_max", "spectral_peaks", "combination_table", "explain", "relation_text",
           "result_combination_table", "amplitude_ratio", "campbell_crossings", "response_peaks",
           "runup_envelope", "single_amplitude", "transmissibility"]
