"""A hardening cubic (Duffing) spring between two DOFs, or between one DOF and the fixed frame.

Force on the plus side for a link coordinate u (plus minus minus): ``g = -(k1 u + k3 u^3)`` per coordinate,
uncoupled. It is the smallest complete example of a nonlinear link (see ``docs/elements.md``): a numpy
reference and its compiled twin side by side, no cage, no internal state. It also gives the solvers a
nonlinearity with a closed-form check (the free-vibration period of a Duffing oscillator, tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .compiled import law_function
from .protocol import Block, Body, CompiledLaw


@dataclass(frozen=True)
class CubicSpring:
    plus: list[str]  # DOF names of the plus side, one per coordinate
    minus: list  # DOF names of the minus side (None: the fixed frame)
    linear_n_m: float  # k1 [N/m]
    cubic_n_m3: float  # k3 [N/m^3]

    @property
    def length_scale_m(self) -> float:
        """Where the cubic term equals the linear one, sqrt(k1 / k3) [m] (0 for a linear spring: no scale)."""
        return float(np.sqrt(self.linear_n_m / self.cubic_n_m3)) if self.cubic_n_m3 > 0 else 0.0

    # LinearElement: no DOFs, no linear matrices of its own (k1 is part of the law, so its tangent is exact)
    def bodies(self) -> list[Body]:
        return []

    def blocks(self) -> list[Block]:
        return []

    # NonlinearLink
    def coordinates(self) -> list[tuple[str, str | None]]:
        return list(zip(self.plus, self.minus))

    def force(self, r: np.ndarray, t: float, shaft_angle: float) -> np.ndarray:
        r = np.asarray(r, dtype=float)
        return -(self.linear_n_m * r + self.cubic_n_m3 * r**3)

    def tangent(self, r: np.ndarray, t: float, shaft_angle: float, averaged: bool = False) -> np.ndarray:
        return np.diag(self.linear_n_m + 3.0 * self.cubic_n_m3 * np.asarray(r, dtype=float) ** 2)

    def compiled(self) -> CompiledLaw:
        params = np.array([[self.linear_n_m, self.cubic_n_m3, len(self.plus)]])
        return CompiledLaw(_prepare, _force, params, 1, len(self.plus))


# Compiled twin. params row: [k1, k3, coordinates]; no per-step work.


@law_function
def _prepare(t, shaft_angle, params, work) -> None:
    pass


@law_function
def _force(r, params, work, g, dg) -> None:
    q = 0
    for b in range(params.shape[0]):
        k1 = params[b, 0]
        k3 = params[b, 1]
        for _ in range(int(params[b, 2])):
            u = r[q]
            g[q] = -(k1 * u + k3 * u * u * u)
            dg[q, q] = -(k1 + 3.0 * k3 * u * u)
            q += 1
