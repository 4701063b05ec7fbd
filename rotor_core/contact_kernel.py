"""Compiled Hertzian ball-bearing force for the integrator (the same law as :mod:`rotor_core.bearing`).

``local_force(r, cos_phase, sin_phase, params, g, dg)`` fills ``g`` (force on the shaft at each bearing, pairs
(x, y)) and its Jacobian ``dg = dg/dr`` for relative displacements ``r`` (pairs, shaft minus outer ring) with the
cage at angle ``phase`` (its cosine and sine are passed: the caller computes them once per step). ``params = [N, gamma0, kp, cos(2 pi i / N)..., sin(2 pi i / N)...]`` (see :func:`pack`).
"""
from __future__ import annotations

import numpy as np
from numba import njit


def pack(n_balls: int, clearance_m: float, contact_stiffness: float) -> np.ndarray:
    offsets = 2 * np.pi * np.arange(n_balls) / n_balls
    return np.concatenate([[n_balls, clearance_m, contact_stiffness], np.cos(offsets), np.sin(offsets)])


@njit(cache=True)
def local_force(r, c0, s0, params, g, dg):
    nb = int(params[0])
    gap = params[1]
    kp = params[2]
    for p in range(r.shape[0] // 2):
        dx = r[2 * p]
        dy = r[2 * p + 1]
        fx = 0.0; fy = 0.0; kxx = 0.0; kxy = 0.0; kyy = 0.0
        for i in range(nb):
            ci = params[3 + i]
            si = params[3 + nb + i]
            c = c0 * ci - s0 * si       # cos(phase + 2 pi i / N)
            s = s0 * ci + c0 * si
            d = dx * c + dy * s - gap
            if d > 0.0:
                sq = np.sqrt(d)
                f = kp * d * sq
                k = 1.5 * kp * sq
                fx += f * c; fy += f * s
                kxx += k * c * c; kxy += k * c * s; kyy += k * s * s
        g[2 * p] = -fx
        g[2 * p + 1] = -fy
        dg[2 * p, 2 * p] = -kxx; dg[2 * p, 2 * p + 1] = -kxy
        dg[2 * p + 1, 2 * p] = -kxy; dg[2 * p + 1, 2 * p + 1] = -kyy
