"""Hertzian deep-groove ball bearing with radial clearance and varying compliance (paper eqs. 1-7).

Ball i sits at ``theta_i = cage_angle + 2 pi i / N``. With (dx, dy) the shaft end node's displacement relative
to its outer ring, its contact deformation is ``d_i = dx cos theta_i + dy sin theta_i - gamma0``, and it pushes
the shaft back with ``kp d_i^1.5`` along ``-(cos theta_i, sin theta_i)`` while ``d_i > 0``. The outer ring gets
the opposite force. As the cage turns, the set of loaded balls changes N times a cage revolution: the
varying-compliance (VC) excitation at ``f_vc = B_N f_rot``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BallBearing:
    n_balls: int
    clearance_m: float
    contact_stiffness: float    # kp [N/m^1.5]
    damping: float              # c [N s/m], on the shaft-outer ring relative velocity
    b_n: float                  # f_vc / f_rot [-]

    @property
    def cage_ratio(self) -> float:
        """Cage angle per shaft angle, so that N * cage speed = B_N * shaft speed."""
        return self.b_n / self.n_balls

    def ball_angles(self, cage_angle_rad: float) -> np.ndarray:
        return cage_angle_rad + 2.0 * np.pi * np.arange(self.n_balls) / self.n_balls

    def force(self, dx: float, dy: float, cage_angle_rad: float) -> np.ndarray:
        """Restoring force on the shaft [N] for a relative displacement (dx, dy) [m]."""
        th = self.ball_angles(cage_angle_rad)
        d = dx * np.cos(th) + dy * np.sin(th) - self.clearance_m
        p = self.contact_stiffness * np.where(d > 0, d, 0.0) ** 1.5
        return -np.array([np.sum(p * np.cos(th)), np.sum(p * np.sin(th))])

    def tangent(self, dx: float, dy: float, cage_angle_rad: float) -> np.ndarray:
        """Tangent stiffness d(restoring force)/d(dx, dy) negated: the 2x2 stiffness the shaft feels [N/m]."""
        th = self.ball_angles(cage_angle_rad)
        c, s = np.cos(th), np.sin(th)
        d = dx * c + dy * s - self.clearance_m
        k = 1.5 * self.contact_stiffness * np.sqrt(np.where(d > 0, d, 0.0))
        return np.array([[np.sum(k * c * c), np.sum(k * c * s)], [np.sum(k * c * s), np.sum(k * s * s)]])

    def mean_tangent(self, dx: float, dy: float, cage_angle_rad: float = 0.0, samples: int = 64) -> np.ndarray:
        """Tangent stiffness averaged over one ball pass (cage angle over 2 pi / N): what a linear model sees."""
        angles = cage_angle_rad + np.linspace(0.0, 2.0 * np.pi / self.n_balls, samples, endpoint=False)
        return np.mean([self.tangent(dx, dy, a) for a in angles], axis=0)


def bearing_from_params(p) -> BallBearing:
    return BallBearing(p.n_balls, p.clearance_m, p.contact_stiffness, p.bearing_damping, p.b_n_used)
