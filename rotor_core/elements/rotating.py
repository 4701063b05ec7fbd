"""Rotating (internal) damping seen from the fixed frame: a damping matrix and a circulatory matrix.

A damper that spins with the shaft (the shaft material's hysteresis taken as viscous, a bolted or disc
coupling's joint friction) resists the rate of deformation an observer turning with the shaft sees, not the rate
seen from the bearings. Let ``T(theta)`` turn each node's (x, y) and (phi, psi) pairs by the shaft angle theta
about Z (phi and psi are rotations about X and Y: a vector, turned as (x, y) is), so fixed-frame coordinates are
``q = T q_rot`` and ``T' = Omega R T`` with ``R`` the generator, ``[[0, -1], [1, 0]]`` on each pair. For an
isotropic ``C_r`` (it commutes with T) the damper's force ``T (-C_r q_rot')`` is, in the fixed frame,

    f = -C_r (q' - Omega R q),   so   M q'' + (C + C_r) q' + (K + Omega N) q = ...,   N = -C_r R.

``N`` is skew-symmetric (circulatory): on forward whirl at w it does the work of a damping ``C_r (1 - Omega / w)``,
negative once the spin passes the whirl, the classic source of supercritical instability; a Jeffcott rotor
with rotating damping c_r and stationary c_s loses stability at ``Omega = w_n (1 + c_s / c_r)`` (e.g. Genta,
*Dynamics of Rotating Systems*, 2005, ch. 4, the Jeffcott rotor with rotating and non-rotating damping).
On synchronous forward whirl (the shaft frozen in the rotating frame) the damper does no work at all.

The rotor's Rayleigh damping (``alpha M_r + beta K_r``) stays stationary: it is the paper's eq. (14). Rotating
damping is stated on its own, per shaft section (``rotating_beta_s``: ``C_r = rotating_beta_s K_e`` of each of
its elements) and per coupling (``rotating_lateral_damping_ns_m``, ``rotating_angular_damping_nms_rad``).
Neither acts on a rigid translation (``K_e`` and a coupling's relative motion see none), so the foundation's
motion loads nothing through them.
"""

from __future__ import annotations

import numpy as np

# the pairs turned by a rotation about the spin axis, (first, second) of each: R maps first -> second
_PAIRS = (("x", "y"), ("phi", "psi"))


def rotation_generator(dofs: list[str]) -> np.ndarray:
    """R on the named DOFs (``body.component``): ``R[second, first] = 1``, ``R[first, second] = -1`` for each
    body's (x, y) and (phi, psi) (the time derivative of a frame turning at unit speed about +Z)."""
    index = {name: i for i, name in enumerate(dofs)}
    R = np.zeros((len(dofs), len(dofs)))
    for name, i in index.items():
        body, _, comp = name.rpartition(".")
        for first, second in _PAIRS:
            if comp == first and f"{body}.{second}" in index:
                j = index[f"{body}.{second}"]
                R[j, i] = 1.0
                R[i, j] = -1.0
    return R


def circulatory(rotating_damping: np.ndarray, generator: np.ndarray) -> np.ndarray:
    """N = -C_r R: the stiffness per unit spin speed [N/m per rad/s] that damping ``C_r`` acting in the rotating
    frame adds in the fixed one."""
    return -rotating_damping @ generator
