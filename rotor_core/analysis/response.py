"""Amplitude measures, amplitude ratio, run-up envelopes and Campbell crossings.

Amplitude convention: the *single amplitude* of a direction is half its steady-state peak-to-peak,
``pp / 2`` [m] (the orbit's half-extent along that axis; the static sag is removed with the mean).
The paper's amplitude ratio is the amplitude with base excitation over the amplitude on a fixed foundation
at the same speed; since the fixed-foundation amplitude (VC vibration only, under a micrometre) is tiny, the
transmissibility ``pp / (2 A)`` (rotor single amplitude over base amplitude) is given beside it.
"""

from __future__ import annotations

import numpy as np
import scipy.signal


def single_amplitude(signal: np.ndarray) -> float:
    return 0.5 * float(np.ptp(signal)) if len(signal) else float("nan")


def amplitude_ratio(pp_with_base_m: float, pp_fixed_m: float) -> float:
    """Amplitude with base excitation / amplitude on a fixed foundation (same measure, same speed)."""
    return float(pp_with_base_m / pp_fixed_m) if pp_fixed_m > 0 else float("nan")


def transmissibility(pp_m: float, base_amplitude_m: float) -> float:
    """Rotor single amplitude over the foundation amplitude: pp / (2 A)."""
    return float(pp_m / (2.0 * base_amplitude_m)) if base_amplitude_m > 0 else float("nan")


def runup_envelope(
    t: np.ndarray, signal: np.ndarray, speed_rpm: np.ndarray, window_s: float = 0.05
) -> tuple[np.ndarray, np.ndarray]:
    """Single amplitude of ``signal`` in consecutive windows, against the mean speed in each.

    Returns (speed_rpm, amplitude_m) arrays, one value per window (mean removed per window).
    """
    t = np.asarray(t)
    signal = np.asarray(signal)
    speed_rpm = np.asarray(speed_rpm)
    if len(t) < 2:
        return np.zeros(0), np.zeros(0)
    edges = np.arange(t[0], t[-1] + window_s, window_s)
    idx = np.searchsorted(t, edges)
    spd, amp = [], []
    for a, b in zip(idx[:-1], idx[1:]):
        if b - a >= 2:
            spd.append(float(np.mean(speed_rpm[a:b])))
            amp.append(0.5 * float(np.ptp(signal[a:b])))
    return np.array(spd), np.array(amp)


def response_peaks(speed_rpm: np.ndarray, amplitude: np.ndarray, rel_prominence: float = 0.1) -> list[dict]:
    """Resonance peaks of an amplitude-vs-speed curve: ``{speed_rpm, amplitude_m}``, largest first."""
    if len(amplitude) < 3:
        return []
    idx, _ = scipy.signal.find_peaks(amplitude, prominence=rel_prominence * float(np.max(amplitude)))
    idx = idx[np.argsort(amplitude[idx])[::-1]]
    return [dict(speed_rpm=float(speed_rpm[i]), amplitude_m=float(amplitude[i])) for i in idx]


def campbell_crossings(speeds_rpm: np.ndarray, frequencies_hz: np.ndarray, order: float, labels=None) -> list[dict]:
    """Speeds where a mode's frequency curve meets the excitation line f = order x speed / 60.

    ``frequencies_hz``: (n_speeds, n_modes). Linear interpolation between the bracketing speeds.
    """
    speeds_rpm = np.asarray(speeds_rpm, float)
    out = []
    for j in range(frequencies_hz.shape[1]):
        d = frequencies_hz[:, j] - order * speeds_rpm / 60.0
        for i in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
            s = speeds_rpm[i] - d[i] * (speeds_rpm[i + 1] - speeds_rpm[i]) / (d[i + 1] - d[i])
            f = order * s / 60.0
            out.append(
                dict(
                    mode=j,
                    speed_rpm=float(s),
                    freq_hz=float(f),
                    order=order,
                    # the label at the spinning end where the lower speed is standstill (0 rpm: no whirl sense)
                    whirl=None if labels is None else labels[i + (labels[i][j] == "standstill")][j],
                )
            )
    return sorted(out, key=lambda c: c["speed_rpm"])
