"""Support masses on springs and dampers to the shaken foundation (paper eq. 13)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Support:
    mass_kg: float
    stiffness: np.ndarray   # (k_x1, k_y1) [N/m], to the foundation
    damping: np.ndarray     # (c_x1, c_y1) [N s/m]


def support_from_params(p) -> Support:
    return Support(p.support_mass_kg, np.array([p.support_stiffness_x, p.support_stiffness_y]),
                   np.array([p.support_damping_x, p.support_damping_y]))
