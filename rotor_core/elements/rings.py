"""Rubber damping ring between a bearing outer ring and its support (paper eqs. 9-11).

The paper writes the Kelvin-Voigt complex stiffness ``k1 (1 + i eta)`` in the time domain as a real 2x2 matrix
acting on ``u = outer ring - support``: ``F = k1 [[1, -eta], [eta, 1]] u`` (force of the ring on the outer ring
is ``-F``). Its skew part is circulatory: over a forward whirl orbit it takes energy out, over a backward one it
puts energy in, and over a straight-line (planar) motion it does no net work at all. So it is not a passive
damper; with enough backward whirl and too little other damping the coupled system can become unstable.

``viscous`` is the passive alternative: the same stiffness k1 and a viscous damper ``c_eq = eta k1 / Omega_ref``
that dissipates, per cycle at ``Omega_ref``, what a hysteretic loss factor eta would. ``hysteretic``
(:mod:`.hysteretic_ring`) is the causal, passive ring whose loss factor is eta over a whole band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .protocol import Block, Body, two_point

SIDES = ("left", "right")


@dataclass(frozen=True)
class DampingRing:
    model: str  # "skew" | "viscous" | "none"
    stiffness: float  # k1 [N/m]
    loss_factor: float  # eta [-]
    reference_hz: float  # Omega_ref / 2 pi for the viscous form [Hz]
    rigid_stiffness: float = 1e9  # the direct fit when model == "none" [N/m]
    side: str = "left"

    # ---- LinearElement: the ring acts between its bearing's outer ring and its support; no DOFs of its own
    def bodies(self) -> list[Body]:
        return []

    def blocks(self) -> list[Block]:
        dofs = [
            f"outer_ring_{self.side}.x",
            f"outer_ring_{self.side}.y",
            f"support_{self.side}.x",
            f"support_{self.side}.y",
        ]
        return [Block(dofs, stiffness=two_point(self.stiffness_matrix()), damping=two_point(self.damping_matrix()))]

    def stiffness_matrix(self) -> np.ndarray:
        """2x2 stiffness on u = outer ring - support [N/m] (the force on the outer ring is -K u)."""
        k, e = self.stiffness, self.loss_factor
        if self.model == "skew":
            return np.array([[k, -k * e], [k * e, k]])
        if self.model == "none":
            return np.eye(2) * self.rigid_stiffness
        return np.array([[k, 0.0], [0.0, k]])

    def damping_matrix(self) -> np.ndarray:
        """2x2 damping on du/dt [N s/m]."""
        if self.model == "viscous":
            return np.eye(2) * self.equivalent_damping
        return np.zeros((2, 2))

    @property
    def equivalent_damping(self) -> float:
        return self.loss_factor * self.stiffness / (2.0 * np.pi * self.reference_hz)

    @property
    def static_stiffness(self) -> float:
        """The ring's stiffness to a steady load [N/m] (from its stiffness matrix's direct term)."""
        return float(self.stiffness_matrix()[0, 0])

    def complex_stiffness(self, freq_hz: float) -> complex:
        """Direct dynamic stiffness F/u at ``freq_hz`` [N/m] from the ring's matrices, ``K + i w C`` (the skew
        form's ``k1 eta`` is a cross term, [[1, -eta], [eta, 1]]: for a circular forward whirl it acts as the
        loss ``i k1 eta``, for a backward one as a gain; it is given here as the forward loss)."""
        K, C = self.stiffness_matrix(), self.damping_matrix()
        w = 2.0 * np.pi * freq_hz
        return complex(K[0, 0] + 1j * (w * C[0, 0] + abs(K[1, 0])))
