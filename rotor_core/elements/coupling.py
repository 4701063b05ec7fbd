"""A flexible coupling between the last node of one shaft and the first node of the next.

Linear springs and dampers on the two nodes' relative lateral translation (x, y) and relative rotation
(phi, psi): ``k_t`` [N/m] and ``k_r`` [N m/rad] isotropic, as a flexible-disc or diaphragm coupling's lateral
and angular (bending) stiffness; the axial and torsional DOFs are not in this model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .node_dofs import DOFS_PER_NODE


@dataclass(frozen=True)
class Coupling:
    node: int  # the upstream shaft's last node; the downstream shaft's first is node + 1
    lateral_stiffness_n_m: float
    angular_stiffness_nm_rad: float
    lateral_damping_ns_m: float = 0.0
    angular_damping_nms_rad: float = 0.0
    name: str = ""
    rotating_lateral_damping_ns_m: float = 0.0  # dampers spinning with the shafts (rotating.py)
    rotating_angular_damping_nms_rad: float = 0.0

    def _pair(self, translation: float, rotation: float) -> np.ndarray:
        d = np.diag([translation, translation, rotation, rotation])
        return np.block([[d, -d], [-d, d]])

    def add_to(self, K: np.ndarray, C: np.ndarray) -> None:
        """Add the coupling to the rotor's stiffness and damping (node j at 4 j + [x y phi psi])."""
        s = slice(DOFS_PER_NODE * self.node, DOFS_PER_NODE * (self.node + 2))
        K[s, s] += self._pair(self.lateral_stiffness_n_m, self.angular_stiffness_nm_rad)
        C[s, s] += self._pair(self.lateral_damping_ns_m, self.angular_damping_nms_rad)

    @property
    def has_rotating_damping(self) -> bool:
        return self.rotating_lateral_damping_ns_m > 0.0 or self.rotating_angular_damping_nms_rad > 0.0

    def add_rotating_to(self, C_r: np.ndarray) -> None:
        """Add its rotating dampers to the rotor's rotating-damping matrix ``C_r``."""
        s = slice(DOFS_PER_NODE * self.node, DOFS_PER_NODE * (self.node + 2))
        C_r[s, s] += self._pair(self.rotating_lateral_damping_ns_m, self.rotating_angular_damping_nms_rad)
