"""How each parameter is shown and typed: one declaration (:class:`Field`) for the dashboard's widgets and the
CLI's flags, by parameter name (:data:`FIELDS`), and the dashboard's live controls. Presentation only: no
parameter's value or check lives here (those are :class:`rotor_core.params.RotorParams`')."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .params import RotorParams


@dataclass(frozen=True)
class Field:
    """How a parameter is shown and typed: one declaration for the dashboard's widgets and the CLI's flags.

    ``scale``: display units per SI unit (1e6 shows metres as um); ``step`` is in display units.
    """

    label: str
    unit: str  # display unit
    group: str
    scale: float = 1.0
    step: float | None = None
    flag: str | None = None  # CLI flag, for the parameters the commands take directly
    live: bool = False  # a dashboard slider/selector that starts a run when changed

    def help(self, p: RotorParams, name: str) -> str:
        """One line: the parameter's doc up to its first full stop (it names the SI unit)."""
        return (p.param[name].doc or self.label).split(". ")[0].rstrip(".")


GROUPS = ("shaft", "bearings", "rings", "supports", "excitation", "solver")

FIELDS: dict[str, Field] = {
    "length_m": Field("Shaft length", "m", "shaft", step=0.01),
    "youngs_modulus_pa": Field("Young's modulus", "GPa", "shaft", scale=1e-9, step=1.0),
    "poisson": Field("Poisson's ratio", "-", "shaft", step=0.01),
    "density_kg_m3": Field("Shaft density", "kg/m^3", "shaft", step=10.0),
    "inner_radius_m": Field("Tube inner radius", "mm", "shaft", scale=1e3, step=0.1),
    "outer_radius_m": Field("Tube outer radius", "mm", "shaft", scale=1e3, step=0.1),
    "n_elements": Field("Shaft elements", "-", "shaft", step=1, flag="--elements"),
    "shear_coefficient": Field("Shear coefficient (empty: Cowper)", "-", "shaft", step=0.01),
    "rayleigh_xi1": Field("Rotor damping ratio, mode 1", "%", "shaft", scale=100.0, step=0.1),
    "rayleigh_xi2": Field("Rotor damping ratio, mode 2", "%", "shaft", scale=100.0, step=0.1),
    "n_balls": Field("Number of balls", "-", "bearings", step=1),
    "clearance_m": Field("Radial clearance", "um", "bearings", scale=1e6, step=1.0),
    "contact_stiffness": Field("Hertz contact stiffness", "N/m^1.5", "bearings", step=1e8),
    "inner_race_radius_m": Field("Inner race radius", "mm", "bearings", scale=1e3, step=0.1),
    "outer_race_radius_m": Field("Outer race radius", "mm", "bearings", scale=1e3, step=0.1),
    "bearing_damping": Field("Bearing damping", "N s/m", "bearings", step=10.0),
    "b_n": Field("VC ratio B_N (empty: from geometry)", "-", "bearings", step=0.01),
    "cage_angle0_deg": Field("Cage angle at t = 0", "deg", "bearings", step=1.0),
    "inner_ring_mass_kg": Field("Inner ring mass", "kg", "bearings", step=0.01),
    "outer_ring_mass_kg": Field("Outer ring mass", "kg", "bearings", step=0.01),
    "ring_model": Field("Damping ring model", "-", "rings", flag="--ring", live=True),
    "rigid_mount_stiffness": Field("Rigid fit stiffness (no ring)", "N/m", "rings", step=1e8),
    "ring_stiffness": Field("Ring stiffness k1", "N/m", "rings", step=1e5),
    "loss_factor": Field("Ring loss factor eta", "-", "rings", step=0.01, flag="--eta", live=True),
    "ring_reference_hz": Field("Ring reference frequency f_ref", "Hz", "rings", step=1.0),
    "support_mass_kg": Field("Support mass", "kg", "supports", step=0.1),
    "support_stiffness_x": Field("Support stiffness X", "N/m", "supports", step=1e7),
    "support_stiffness_y": Field("Support stiffness Y", "N/m", "supports", step=1e7),
    "support_damping_x": Field("Support damping X", "N s/m", "supports", step=10.0),
    "support_damping_y": Field("Support damping Y", "N s/m", "supports", step=10.0),
    "speed_rpm": Field("Shaft speed", "rpm", "excitation", step=50.0, flag="--speed-rpm", live=True),
    "angular_accel_rad_s2": Field("Run-up acceleration", "rad/s^2", "excitation", step=1.0),
    "final_speed_rpm": Field("Run-up final speed", "rpm", "excitation", step=100.0),
    # motion in um and the unbalance in g mm on the page (issue 38 item 7); the command line's flags stay SI
    "base_amplitude_m": Field(
        "Base excitation amplitude A", "um", "excitation", scale=1e6, step=10.0, flag="--amplitude", live=True
    ),
    "base_frequency_hz": Field(
        "Base excitation frequency f_base", "Hz", "excitation", step=1.0, flag="--f-base", live=True
    ),
    "base_direction": Field("Base excitation direction", "-", "excitation", flag="--direction", live=True),
    "unbalance_kgm": Field("Unbalance U", "g mm", "excitation", scale=1e6, step=1.0, flag="--unbalance", live=True),
    "unbalance_node": Field("Unbalance node (empty: middle)", "-", "excitation", step=1),
    "gravity_m_s2": Field("Gravity", "m/s^2", "excitation", step=0.01),
    "steps_per_period": Field("Steps per shortest period", "-", "solver", step=10),
    "dt_s": Field("Time step (empty: paper's rule)", "us", "solver", scale=1e6, step=0.1, flag="--dt"),
    "max_dt_s": Field("Largest time step", "us", "solver", scale=1e6, step=1.0),
    "newmark_beta": Field("Newmark beta", "-", "solver", step=0.01),
    "newmark_gamma": Field("Newmark gamma", "-", "solver", step=0.01),
    "divergence_clearances": Field("Divergence bound (bearing, in clearances)", "-", "solver", step=1.0),
    "divergence_limit_m": Field("Numerical guard on any DOF", "m", "solver", step=0.1),
    "imperfection_m": Field("Initial antisymmetric imperfection", "nm", "solver", scale=1e9, step=1.0),
}


def flag_params() -> dict[str, str]:
    """CLI flag -> parameter name, for the parameters with a flag."""
    return {f.flag: name for name, f in FIELDS.items() if f.flag}


#: the dashboard's sliders and selectors, in the order they stand on the page
LIVE_ORDER = (
    "speed_rpm",
    "loss_factor",
    "base_frequency_hz",
    "base_amplitude_m",
    "base_direction",
    "unbalance_kgm",
    "ring_model",
)


def live_params() -> list[str]:
    """Parameters whose change starts a new dashboard run (its sliders and selectors), in page order."""
    assert set(LIVE_ORDER) == {name for name, f in FIELDS.items() if f.live}
    return list(LIVE_ORDER)
