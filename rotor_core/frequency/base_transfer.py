"""The linearised model's transfer from foundation motion to the rotor, and the random response it predicts.

Linearised about static equilibrium (:func:`rotor_core.modal.linearise`: bearing tangents averaged over a
ball pass), at the system's speed: ``(K + Omega N - w^2 M + i w (C + Omega G)) X = sum over supports (k + i w c) U_b``
for a unit foundation displacement U_b along one axis. A stationary random foundation acceleration of
one-sided PSD G_a(f) then gives a response PSD ``|H(f)|^2 G_a(f) / (2 pi f)^4``; its integral is the
predicted variance. Its statistical bandwidth ``B_e = (int S)^2 / int S^2`` sets how well a record of length
T can estimate it: the variance's relative standard deviation is about 1 / sqrt(B_e T) (Bendat & Piersol,
Random Data, 4th ed., sec. 8.2), the RMS's half that.
"""

from __future__ import annotations

import numpy as np

from ..modal import linearise


def base_transfer(system, freqs_hz: np.ndarray, dofs: np.ndarray, axis: int, lin=None) -> np.ndarray:
    """Complex response [m/m] of DOFs ``dofs`` per unit foundation displacement along ``axis`` (0: X, 1: Y),
    one row per frequency."""
    lin = lin or linearise(system)
    omega = system.speed.omega0
    C = lin.damping + omega * lin.gyroscopic
    K = lin.stiffness_at(omega)
    k = np.zeros(system.n_dof)
    c = np.zeros(system.n_dof)
    for dof, ax, ks, cs in system.foundation_gains():
        if ax == axis:
            i = system.dofs.index(dof)
            k[i] += ks
            c[i] += cs
    out = np.empty((len(freqs_hz), len(dofs)), dtype=complex)
    for j, f in enumerate(np.asarray(freqs_hz, float)):
        w = 2 * np.pi * f
        out[j] = np.linalg.solve(K - w * w * lin.mass + 1j * w * C, k + 1j * w * c)[dofs]
    return out


def predicted_random_response(
    system,
    accel_psd,
    band_hz: tuple[float, float],
    dofs: np.ndarray,
    axis: int,
    relative: bool = False,
    points: int = 4000,
    line_spacing_hz: float | None = None,
) -> dict:
    """Predicted RMS [m] of each DOF under a foundation acceleration PSD ``accel_psd(f)`` [(m/s^2)^2/Hz]
    along ``axis`` over ``band_hz`` (``relative``: the DOF's motion relative to the foundation), with each
    response's statistical bandwidth [Hz]; on ``points`` log-spaced frequencies (trapezoid rule), or, with
    ``line_spacing_hz`` df, summed over the lines k df in the band (a synthesised record's own lines: the
    variance its periodic steady state has exactly)."""
    if line_spacing_hz:
        k = np.arange(np.ceil(band_hz[0] / line_spacing_hz), np.floor(band_hz[1] / line_spacing_hz) + 1)
        f = k * line_spacing_hz
    else:
        f = np.geomspace(band_hz[0], band_hz[1], points)
    H = base_transfer(system, f, dofs, axis)
    if relative:
        H = H - 1.0
    S = np.abs(H) ** 2 * (np.asarray(accel_psd(f))[:, None] / (2 * np.pi * f[:, None]) ** 4)
    if line_spacing_hz:
        var, var2 = S.sum(axis=0) * line_spacing_hz, (S**2).sum(axis=0) * line_spacing_hz
    else:
        var = np.trapezoid(S, f, axis=0)
        var2 = np.trapezoid(S**2, f, axis=0)
    return {
        "rms_m": np.sqrt(var),
        "bandwidth_hz": var**2 / np.where(var2 > 0, var2, np.inf),
        "frequency_hz": f,
        "psd_m2_hz": S,
    }
