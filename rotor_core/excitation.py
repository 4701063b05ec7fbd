"""Base (foundation) motion, shaft speed and unbalance as functions of time."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BaseExcitation:
    """Foundation displacement ``A sin(2 pi f t)`` along X and/or Y [m]."""

    amplitude_m: float
    frequency_hz: float
    direction: str   # "y" | "x" | "xy"

    @property
    def axes(self) -> np.ndarray:
        """Unit weights on (X, Y)."""
        return np.array([1.0 if "x" in self.direction else 0.0, 1.0 if "y" in self.direction else 0.0])

    def displacement(self, t):
        return self.amplitude_m * np.sin(2 * np.pi * self.frequency_hz * np.asarray(t))

    def velocity(self, t):
        w = 2 * np.pi * self.frequency_hz
        return self.amplitude_m * w * np.cos(w * np.asarray(t))


@dataclass(frozen=True)
class SpeedProfile:
    """Constant speed, or a ramp at ``alpha`` from ``omega0`` until ``omega_max`` (run-up) [rad/s]."""

    omega0: float
    alpha: float = 0.0
    omega_max: float = 0.0

    def omega(self, t):
        t = np.asarray(t, dtype=float)
        if self.alpha <= 0:
            return np.full_like(t, self.omega0)
        return np.minimum(self.omega0 + self.alpha * t, max(self.omega_max, self.omega0))

    def angle(self, t):
        """Shaft rotation angle [rad]."""
        t = np.asarray(t, dtype=float)
        if self.alpha <= 0:
            return self.omega0 * t
        top = max(self.omega_max, self.omega0)
        t_top = (top - self.omega0) / self.alpha
        ramp = self.omega0 * t + 0.5 * self.alpha * t**2
        after = self.omega0 * t_top + 0.5 * self.alpha * t_top**2 + top * (t - t_top)
        return np.where(t < t_top, ramp, after)

    def accel(self, t):
        t = np.asarray(t, dtype=float)
        if self.alpha <= 0:
            return np.zeros_like(t)
        return np.where(self.omega0 + self.alpha * t < self.omega_max, self.alpha, 0.0)


def unbalance_force(u_kgm: float, omega, alpha, angle):
    """Unbalance force (F_x, F_y) [N] of mass-eccentricity U [kg m], with the angular-acceleration term."""
    c, s = np.cos(angle), np.sin(angle)
    return u_kgm * (omega**2 * c + alpha * s), u_kgm * (omega**2 * s - alpha * c)
