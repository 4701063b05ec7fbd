"""Windowed amplitude spectra and their peaks (scipy.signal).

Convention: one-sided *amplitude* spectrum of the mean-removed signal with a Hann window, scaled so that a
sinusoid ``A sin(2 pi f t)`` centred on a bin reads ``A`` (``sqrt(2 P)`` of ``periodogram(scaling="spectrum")``,
which corrects for the window's coherent gain). Between bins the Hann window reads up to 15% low; peaks are
refined by a parabola through the three bins around each maximum (frequency and amplitude).
"""

from __future__ import annotations

import numpy as np
import scipy.signal


def amplitude_spectrum(t: np.ndarray, x: np.ndarray, window: str = "hann") -> tuple[np.ndarray, np.ndarray]:
    """(frequencies [Hz], amplitude [units of x]) of a uniformly sampled signal."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if len(t) < 8:
        raise ValueError(f"need at least 8 samples for a spectrum, got {len(t)}")
    fs = 1.0 / float(np.median(np.diff(t)))
    f, pxx = scipy.signal.periodogram(x, fs=fs, window=window, detrend="constant", scaling="spectrum")
    return f, np.sqrt(2.0 * pxx)


def spectral_peaks(
    f: np.ndarray, amp: np.ndarray, rel_height: float = 0.01, max_peaks: int = 16, abs_floor: float = 0.0
) -> list[dict]:
    """The largest peaks, as ``{freq_hz, amplitude}`` sorted by frequency.

    A peak must stand ``rel_height`` x the largest amplitude above its surroundings (prominence) and above
    ``abs_floor``; at most ``max_peaks`` are kept, the largest first.
    """
    if len(amp) < 3 or not np.any(amp > 0):
        return []
    top = float(np.max(amp[1:]))
    idx, props = scipy.signal.find_peaks(amp, prominence=rel_height * top, height=max(abs_floor, 0.0))
    idx = idx[np.argsort(amp[idx])[::-1]][:max_peaks]
    out = []
    df = f[1] - f[0]
    for i in sorted(idx):
        fi, ai = f[i], amp[i]
        if 0 < i < len(amp) - 1:
            a, b, c = amp[i - 1], amp[i], amp[i + 1]
            den = a - 2 * b + c
            if den < 0:
                d = 0.5 * (a - c) / den
                fi, ai = f[i] + d * df, b - 0.25 * (a - c) * d
        out.append({"freq_hz": float(fi), "amplitude": float(ai)})
    return out
