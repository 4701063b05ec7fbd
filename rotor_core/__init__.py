"""rotor_core: a flexible rotor on nonlinear ball bearings and rubber damping rings under base excitation.

Public API: :class:`RotorParams` (every parameter, presets), :func:`build_system` (the assembled model and its
DOF map), :func:`static_equilibrium`, :func:`coupled_modes` / :func:`shaft_modes` / :func:`campbell`,
:class:`Simulation` / :func:`simulate` (time integration), :class:`SimulationResult`, and the analyses in
:mod:`rotor_core.analysis` (:func:`~rotor_core.analysis.steady_state` summarises any run).
"""

from .assembly import CoupledSystem, DofMap, build_system
from .modal import campbell, coupled_modes, linearise, shaft_modes
from .params import RotorParams
from .results import SimulationResult
from .simulate import Simulation, simulate
from .statics import static_equilibrium
from .threads import single_blas_thread
from .version import __version__  # noqa: F401  (rotor_core.__version__)

__all__ = [
    "CoupledSystem",
    "DofMap",
    "RotorParams",
    "Simulation",
    "SimulationResult",
    "build_system",
    "campbell",
    "coupled_modes",
    "linearise",
    "shaft_modes",
    "simulate",
    "single_blas_thread",
    "static_equilibrium",
]
