"""A rigid bearing: the shaft node held to the next body of its station (its outer ring, else its support, else
the foundation) in both lateral directions.

Held by a stiff isotropic spring (a penalty, ``stiffness_n_m``, 1e12 N/m unless the file says), not by removing
the node's DOFs: every analysis then treats it as any other bearing. 1e12 N/m is 10^3-10^5 times the lateral
stiffness of shafts this tool is for (a 50 mm steel tube over 1 m: 48 EI / L^3 ~ 1e7 N/m), so a rigid bearing's
flexibility moves a shaft mode by less than 1e-4 of its frequency, while the effective stiffness stays well
conditioned at the time step (the penalty's own mode, above 100 kHz, is integrated stably by average
acceleration and left out of no analysis; it is simply far above the modes shown). ``tests/test_models.py``
holds a tube on two rigid bearings to the pinned-pinned closed form.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .bearing_laws import BearingLaw, register_bearing_law
from .linear_bearing import LinearBearing

PENALTY_N_M = 1e12


@dataclass(frozen=True)
class RigidBearingLaw:
    """``rigid = {}`` (or ``rigid = { stiffness_n_m = ... }``) in a model file's bearing."""

    stiffness_n_m: float = PENALTY_N_M
    kind: str = field(default="rigid", init=False)

    def check(self, where: str, station) -> None:
        from ..model.schema import ModelFileError

        k = self.stiffness_n_m
        if isinstance(k, bool) or not isinstance(k, int | float) or not np.isfinite(k) or k <= 0:
            raise ModelFileError(f"{where}.stiffness_n_m: must be a finite number > 0 [N/m], got {k!r}")


def read_law(where: str, t: dict) -> RigidBearingLaw:
    from ..model.fields import keys, num

    keys(where, t, {"stiffness_n_m"}, set())
    return RigidBearingLaw(num(where, t, "stiffness_n_m", PENALTY_N_M))


def make_bearing(law, station, key: str, coefficient_speed_rad_s: float, below: str | None) -> LinearBearing:
    return LinearBearing(
        station.node, np.eye(2) * law.stiffness_n_m, np.zeros((2, 2)), key, station.outer_ring_mass_kg, below
    )


register_bearing_law(BearingLaw("rigid", read_law, make_bearing))
