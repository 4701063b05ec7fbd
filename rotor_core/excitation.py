"""Base (foundation) motion, shaft speed and unbalance as functions of time: each written once.

The speed profile and the unbalance force are compiled scalar functions, called by the time-step kernel at
every step and (through the array wrappers here) by everything else, so the two can never disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class BaseExcitation:
    """Foundation displacement ``A sin(2 pi f t)`` along X and/or Y [m]."""

    amplitude_m: float
    frequency_hz: float
    direction: str  # "y" | "x" | "xy"

    @property
    def axes(self) -> np.ndarray:
        """Unit weights on (X, Y)."""
        return np.array([1.0 if "x" in self.direction else 0.0, 1.0 if "y" in self.direction else 0.0])

    def displacement(self, t: float | np.ndarray) -> np.ndarray:
        return self.amplitude_m * np.sin(2 * np.pi * self.frequency_hz * np.asarray(t))

    def velocity(self, t: float | np.ndarray) -> np.ndarray:
        w = 2 * np.pi * self.frequency_hz
        return self.amplitude_m * w * np.cos(w * np.asarray(t))


@njit(cache=True)
def speed_state(t: float, omega0: float, alpha: float, omega_max: float) -> tuple[float, float, float]:
    """(Omega [rad/s], dOmega/dt [rad/s^2], shaft angle [rad]) at time t [s]: constant speed omega0, or a ramp
    at alpha from omega0 that stops accelerating at omega_max."""
    if alpha <= 0.0:
        return omega0, 0.0, omega0 * t
    t_top = (omega_max - omega0) / alpha
    if t < t_top:
        return omega0 + alpha * t, alpha, omega0 * t + 0.5 * alpha * t * t
    return omega_max, 0.0, omega0 * t_top + 0.5 * alpha * t_top * t_top + omega_max * (t - t_top)


@njit(cache=True)
def _speed_states(t, omega0, alpha, omega_max, out) -> None:
    for i in range(t.shape[0]):
        out[0, i], out[1, i], out[2, i] = speed_state(t[i], omega0, alpha, omega_max)


@njit(cache=True)
def unbalance_force(u_kgm: float, omega: float, alpha: float, angle: float) -> tuple[float, float]:
    """Unbalance force (F_x, F_y) [N] of mass-eccentricity U [kg m], with the angular-acceleration term."""
    c = np.cos(angle)
    s = np.sin(angle)
    return u_kgm * (omega * omega * c + alpha * s), u_kgm * (omega * omega * s - alpha * c)


@dataclass(frozen=True)
class SpeedProfile:
    """Constant speed, or a ramp at ``alpha`` from ``omega0`` until ``omega_max`` (run-up) [rad/s]."""

    omega0: float
    alpha: float = 0.0
    omega_max: float = 0.0

    @property
    def top(self) -> float:
        return max(self.omega_max, self.omega0)

    def _states(self, t: float | np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((3, t.shape[0]))
        _speed_states(t, self.omega0, self.alpha, self.top, out)
        return out

    def omega(self, t: float | np.ndarray) -> np.ndarray:
        return self._states(t)[0].reshape(np.shape(t))

    def accel(self, t: float | np.ndarray) -> np.ndarray:
        return self._states(t)[1].reshape(np.shape(t))

    def angle(self, t: float | np.ndarray) -> np.ndarray:
        """Shaft rotation angle [rad]."""
        return self._states(t)[2].reshape(np.shape(t))

    def rpm(self, t: float | np.ndarray) -> np.ndarray:
        return self.omega(t) * 60.0 / (2.0 * np.pi)
