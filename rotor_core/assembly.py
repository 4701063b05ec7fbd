"""The DOF map and the global linear system of the coupled model (paper eq. 14).

DOF order (chosen so every matrix is banded, half-bandwidth 7, which makes each time step cheap):

    support_left.x, support_left.y, outer_ring_left.x, outer_ring_left.y,
    shaft[0].x, shaft[0].y, shaft[0].phi, shaft[0].psi, ..., shaft[NE].psi,
    outer_ring_right.x, outer_ring_right.y, support_right.x, support_right.y

The system is ``M X'' + (C + Omega G) X' + K X = F(t) + S^T g(S X, t)`` where everything linear sits in M, C, G,
K and F, and the only nonlinearity, the two Hertzian bearings, acts through ``S``: four rows picking the shaft
end node's displacement relative to its outer ring, ``(x_shaft - x_ring, y_shaft - y_ring)`` at each end.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .bearing import BallBearing, bearing_from_params
from .damping_ring import DampingRing, ring_from_params
from .excitation import BaseExcitation, SpeedProfile
from .shaft import ShaftMatrices, shaft_from_params, simply_supported_timoshenko_hz
from .support import Support, support_from_params

SHAFT_COMPONENTS = ("x", "y", "phi", "psi")


class DofMap:
    """Names and indices of every DOF of the coupled system."""

    def __init__(self, n_elements: int):
        self.n_elements = n_elements
        names = ["support_left.x", "support_left.y", "outer_ring_left.x", "outer_ring_left.y"]
        for j in range(n_elements + 1):
            names += [f"shaft[{j}].{c}" for c in SHAFT_COMPONENTS]
        names += ["outer_ring_right.x", "outer_ring_right.y", "support_right.x", "support_right.y"]
        self.names = names
        self._index = {n: i for i, n in enumerate(names)}

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no DOF named {name!r}") from None

    def shaft(self, node: int, component: str = "x") -> int:
        if not 0 <= node <= self.n_elements:
            raise ValueError(f"shaft node must be in 0..{self.n_elements}, got {node}")
        return 4 + 4 * node + SHAFT_COMPONENTS.index(component)

    @property
    def shaft_slice(self) -> slice:
        return slice(4, 4 + 4 * (self.n_elements + 1))

    def body(self, side: str, kind: str, component: str) -> int:
        """E.g. body('left', 'outer_ring', 'y')."""
        return self.index(f"{kind}_{side}.{component}")


@dataclass
class CoupledSystem:
    """Everything the solvers need, in SI units; built once from a :class:`RotorParams`."""

    dofs: DofMap
    mass: np.ndarray
    damping: np.ndarray          # rotor Rayleigh + bearing + ring (viscous form) + support damping
    gyroscopic: np.ndarray       # multiplied by the spin speed Omega [rad/s]
    stiffness: np.ndarray        # shaft + ring + support springs (not the bearings)
    gravity_load: np.ndarray     # [N]
    selection: np.ndarray        # S, 4 x n: relative (dx, dy) at the left then the right bearing
    bearing: BallBearing
    ring: DampingRing
    support: Support
    base: BaseExcitation
    speed: SpeedProfile
    unbalance_kgm: float
    unbalance_node: int
    cage_angle0_rad: float
    shaft: ShaftMatrices
    rayleigh: dict = field(default_factory=dict)

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    def base_load_coefficients(self):
        """(dof indices, sin coefficient, cos coefficient) [N] of the foundation forcing k y_s + c y_s'."""
        dofs, s_coef, c_coef = [], [], []
        w = 2 * np.pi * self.base.frequency_hz
        for side in ("left", "right"):
            for axis, comp in enumerate("xy"):
                weight = self.base.axes[axis] * self.base.amplitude_m
                if weight == 0.0:
                    continue
                dofs.append(self.dofs.body(side, "support", comp))
                s_coef.append(self.support.stiffness[axis] * weight)
                c_coef.append(self.support.damping[axis] * weight * w)
        return np.array(dofs, dtype=np.int64), np.array(s_coef), np.array(c_coef)


def rayleigh_coefficients(xi1: float, xi2: float, w1: float, w2: float) -> tuple[float, float]:
    """Mass and stiffness coefficients (a, b) of C = a M + b K (paper, after eq. 8)."""
    a = 2 * w1 * w2 * (xi1 * w2 - xi2 * w1) / (w2**2 - w1**2)
    b = 2 * (xi2 * w2 - xi1 * w1) / (w2**2 - w1**2)
    return a, b


def build_system(p) -> CoupledSystem:
    """Assemble the coupled rotor-bearing-ring-support system for parameters ``p``."""
    p.check()
    shaft = shaft_from_params(p)
    dofs = DofMap(p.n_elements)
    n = len(dofs)
    ss = dofs.shaft_slice
    g = p.gravity_m_s2

    M = np.zeros((n, n)); C = np.zeros((n, n)); G = np.zeros((n, n)); K = np.zeros((n, n)); F = np.zeros(n)

    # Shaft with inner rings on its end nodes.
    Ms = shaft.mass.copy()
    for node in (0, p.n_elements):
        for comp in (0, 1):
            Ms[4 * node + comp, 4 * node + comp] += p.inner_ring_mass_kg
    M[ss, ss] = Ms
    K[ss, ss] = shaft.stiffness
    G[ss, ss] = shaft.gyroscopic
    F[ss] = shaft.gravity * g
    for node in (0, p.n_elements):
        F[dofs.shaft(node, "y")] -= p.inner_ring_mass_kg * g

    # Rotor Rayleigh damping from xi1, xi2 at the shaft's first two pinned-pinned bending frequencies: a
    # property of the rotor alone, well defined whatever the nonlinear bearings do (the paper does not say
    # which frequencies it used).
    w1 = 2 * np.pi * simply_supported_timoshenko_hz(1, p.length_m, shaft.section, p.youngs_modulus_pa,
                                                    p.poisson, p.density_kg_m3)
    w2 = 2 * np.pi * simply_supported_timoshenko_hz(2, p.length_m, shaft.section, p.youngs_modulus_pa,
                                                    p.poisson, p.density_kg_m3)
    a, b = rayleigh_coefficients(p.rayleigh_xi1, p.rayleigh_xi2, w1, w2)
    C[ss, ss] = a * Ms + b * shaft.stiffness

    bearing = bearing_from_params(p)
    ring = ring_from_params(p)
    support = support_from_params(p)
    S = np.zeros((4, n))
    for k, (side, node) in enumerate((("left", 0), ("right", p.n_elements))):
        for comp_i, comp in enumerate("xy"):
            i_shaft = dofs.shaft(node, comp)
            i_ring = dofs.body(side, "outer_ring", comp)
            S[2 * k + comp_i, i_shaft] = 1.0
            S[2 * k + comp_i, i_ring] = -1.0
            # Bearing viscous damping on the relative velocity (eqs. 5-6).
            C[np.ix_([i_shaft, i_ring], [i_shaft, i_ring])] += bearing.damping * np.array([[1, -1], [-1, 1]])
        ring_i = [dofs.body(side, "outer_ring", c) for c in "xy"]
        sup_i = [dofs.body(side, "support", c) for c in "xy"]
        idx = ring_i + sup_i
        Kr, Cr = ring.stiffness_matrix(), ring.damping_matrix()
        K[np.ix_(idx, idx)] += np.block([[Kr, -Kr], [-Kr, Kr]])
        C[np.ix_(idx, idx)] += np.block([[Cr, -Cr], [-Cr, Cr]])
        for c_i, c in enumerate("xy"):
            M[ring_i[c_i], ring_i[c_i]] += p.outer_ring_mass_kg
            M[sup_i[c_i], sup_i[c_i]] += p.support_mass_kg
            K[sup_i[c_i], sup_i[c_i]] += support.stiffness[c_i]
            C[sup_i[c_i], sup_i[c_i]] += support.damping[c_i]
        F[ring_i[1]] -= p.outer_ring_mass_kg * g
        F[sup_i[1]] -= p.support_mass_kg * g

    base = BaseExcitation(p.base_amplitude_m, p.base_frequency_hz, p.base_direction)
    speed = SpeedProfile(p.omega_rad_s, p.angular_accel_rad_s2, p.final_speed_rpm * 2 * np.pi / 60)
    return CoupledSystem(dofs, M, C, G, K, F, S, bearing, ring, support, base, speed, p.unbalance_kgm,
                         p.unbalance_node_used, np.deg2rad(p.cage_angle0_deg), shaft,
                         rayleigh=dict(alpha=a, beta=b, f1_hz=w1 / 2 / np.pi, f2_hz=w2 / 2 / np.pi))
