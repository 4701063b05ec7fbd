"""rotor_core: a flexible rotor on nonlinear ball bearings and rubber damping rings under base excitation.

For a notebook: :func:`load_rotor` (a model file, a ROSS file, a built-in, the paper's machine), an
:class:`OperatingPoint` (speed, unbalance, the foundation's :func:`sine` or :func:`tones` or any motion), and the
rotor's ``simulate``, ``modes`` and ``study`` giving typed results with a DataFrame table and Bokeh figures
(:mod:`rotor_core.api`).

Below it: :class:`RotorParams` (every parameter, presets), :func:`build_system` (the assembled model and its
DOF map), :func:`static_equilibrium`, :func:`coupled_modes` / :func:`shaft_modes` / :func:`campbell`,
:class:`Simulation` / :func:`simulate` (time integration), :class:`SimulationResult`, and the analyses in
:mod:`rotor_core.analysis` (:func:`~rotor_core.analysis.steady_state` summarises any run).
"""

from .api import OperatingPoint, Rotor, load_rotor, sine, tones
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
    "OperatingPoint",
    "Rotor",
    "RotorParams",
    "Simulation",
    "SimulationResult",
    "build_system",
    "campbell",
    "coupled_modes",
    "linearise",
    "load_rotor",
    "shaft_modes",
    "simulate",
    "sine",
    "single_blas_thread",
    "static_equilibrium",
    "tones",
]
