"""A rigid disk on a shaft node: mass, diametral and polar moments of inertia.

Its kinetic energy ``m (x'^2 + y'^2) / 2 + I_d (phi'^2 + psi'^2) / 2`` and the spin's angular momentum
``I_p Omega`` give, on the node's ``[x, y, phi, psi]``, ``M = diag(m, m, I_d, I_d)`` and the gyroscopic pair
``G[phi, psi] = +I_p``, ``G[psi, phi] = -I_p`` (the shaft element's convention, :mod:`.shaft`: forward whirl
stiffens with speed). Its weight acts on y.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .node_dofs import DOFS_PER_NODE


@dataclass(frozen=True)
class Disk:
    node: int
    mass_kg: float
    diametral_inertia_kgm2: float
    polar_inertia_kgm2: float
    name: str = ""

    def add_to(self, M: np.ndarray, G: np.ndarray, q: np.ndarray) -> None:
        """Add the disk to the rotor's mass, gyroscopic matrices and gravity load (node j at 4 j + [x y phi psi])."""
        i = DOFS_PER_NODE * self.node
        M[i : i + 4, i : i + 4] += np.diag(
            [self.mass_kg, self.mass_kg, self.diametral_inertia_kgm2, self.diametral_inertia_kgm2]
        )
        G[i + 2, i + 3] += self.polar_inertia_kgm2
        G[i + 3, i + 2] -= self.polar_inertia_kgm2
        q[i + 1] -= self.mass_kg
