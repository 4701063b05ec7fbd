"""The paper's machine as a model description, from its knobs (:class:`~rotor_core.params.RotorParams`).

A uniform hollow tube on two Hertzian ball bearings at its end nodes, each bearing's outer ring in a damping
ring on a support mass, the unbalance at one node; the rotor's Rayleigh ratios stated at the tube's first two
pinned-pinned bending frequencies (the choice :class:`~rotor_core.elements.shaft.Shaft` documents).
``build_system(p)`` builds this description, so the paper's numbers come through the same assembly as any
model's.
"""

from __future__ import annotations

from ..elements.shaft import params_rayleigh
from .schema import (
    BallBearingLaw,
    BearingStation,
    Material,
    RingSpec,
    RotorDamping,
    RotorModel,
    Shaft,
    ShaftSection,
    SupportSpec,
    Unbalance,
)


def paper_model(p) -> RotorModel:
    """The description of the machine ``p`` sets (the paper's values for ``RotorParams.preset("paper")``)."""
    material = Material("paper tube", p.youngs_modulus_pa, p.density_kg_m3, p.poisson)
    tube = ShaftSection(
        p.length_m,
        2 * p.outer_radius_m,
        2 * p.inner_radius_m,
        material,
        p.n_elements,
        shear_coefficient=p.shear_coefficient,
    )
    law = BallBearingLaw(
        p.n_balls, p.clearance_m, p.contact_stiffness, p.bearing_damping, p.b_n_used, p.cage_angle0_deg
    )
    ring = RingSpec(p.ring_model, p.ring_stiffness, p.loss_factor, p.ring_reference_hz, p.rigid_mount_stiffness)
    support = SupportSpec(
        p.support_mass_kg,
        (p.support_stiffness_x, p.support_stiffness_y),
        (p.support_damping_x, p.support_damping_y),
    )
    stations = tuple(
        BearingStation(side, node, law, p.inner_ring_mass_kg, p.outer_ring_mass_kg, ring, support)
        for side, node in (("left", 0), ("right", p.n_elements))
    )
    ray = params_rayleigh(p)
    return RotorModel(
        name="paper",
        shafts=(Shaft("tube", (tube,)),),
        bearings=stations,
        unbalances=(Unbalance(p.unbalance_node_used, p.unbalance_kgm),),
        damping=RotorDamping("rayleigh", alpha_1_s=ray["alpha"], beta_s=ray["beta"], frame=p.rotor_damping_frame),
        gravity_m_s2=p.gravity_m_s2,
        source="built-in",
        notes="The paper's machine (MODEL-NOTES section 3); Rayleigh ratios "
        f"{p.rayleigh_xi1:g}, {p.rayleigh_xi2:g} at the tube's pinned-pinned bending frequencies "
        f"{ray['f1_hz']:.4g} and {ray['f2_hz']:.4g} Hz.",
    )
