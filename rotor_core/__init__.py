"""rotor_core: a flexible rotor on nonlinear ball bearings and rubber damping rings under base excitation.

Public API: :class:`RotorParams` (every parameter, presets), :func:`build_system` (the assembled model and its
DOF map), :func:`static_equilibrium`, :func:`coupled_modes` / :func:`shaft_modes` / :func:`campbell`,
:class:`Simulation` / :func:`simulate` (time integration), :class:`SimulationResult`.
"""
from .params import RotorParams
from .assembly import DofMap, CoupledSystem, build_system
from .statics import static_equilibrium
from .modal import coupled_modes, shaft_modes, campbell, linearise
from .results import SimulationResult
from .simulate import Simulation, simulate

__all__ = ["RotorParams", "DofMap", "CoupledSystem", "build_system", "static_equilibrium", "coupled_modes",
           "shaft_modes", "campbell", "linearise", "SimulationResult", "Simulation", "simulate"]
__version__ = "0.1.0"
