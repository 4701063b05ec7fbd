"""Support masses on springs and dampers to the shaken foundation (paper eq. 13).

The foundation moves by ``y_s(t)`` (:class:`~rotor_core.excitation.BaseExcitation`); it acts on the support
only through the support's spring and damper, so the forcing on the support DOFs is ``k y_s + c y_s'``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .protocol import Block, Body


@dataclass(frozen=True)
class Support:
    mass_kg: float
    stiffness: np.ndarray  # (k_x1, k_y1) [N/m], to the foundation
    damping: np.ndarray  # (c_x1, c_y1) [N s/m]
    side: str = "left"

    @property
    def body(self) -> str:
        return f"support_{self.side}"

    def bodies(self) -> list[Body]:
        return [Body(self.body)]

    def blocks(self) -> list[Block]:
        m = self.mass_kg
        return [
            Block(
                Body(self.body).dof_names,
                mass=np.eye(2) * m,
                stiffness=np.diag(self.stiffness),
                damping=np.diag(self.damping),
                gravity=np.array([0.0, -m]),
            )
        ]

    def base_gains(self) -> list[tuple[str, int, float, float]]:
        """(DOF, axis 0/1, k [N/m], c [N s/m]) of the foundation forcing ``k u_b + c u_b'`` along X and Y."""
        return [
            (f"{self.body}.{comp}", axis, float(self.stiffness[axis]), float(self.damping[axis]))
            for axis, comp in enumerate("xy")
        ]
