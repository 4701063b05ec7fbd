"""Growth rate of an unbounded response: the physical result of an unstable run, rather than the time it took
to cross some bound.

The envelope (the largest deviation from the record's early mean in each of 100 consecutive windows) is fitted,
in log, by a straight line over the second half of the record: ``envelope ~ exp(sigma t)``, sigma in 1/s. A linear
instability grows like exp(Re(lambda) t), lambda the unstable eigenvalue, so sigma compares with the growth rate
of the linearised mode at the growth's own frequency (:func:`dominant_frequency`;
:meth:`rotor_core.modal.ModalSummary.predicted_growth`).
"""

from __future__ import annotations

import numpy as np

from .spectrum import amplitude_spectrum


def _envelope(t: np.ndarray, x: np.ndarray, windows: int = 100) -> tuple[np.ndarray, np.ndarray]:
    """(window centre times, largest |x - early mean| in each window)."""
    dev = np.abs(x - np.mean(x[: max(len(x) // 10, 8)]))
    n = len(x) // windows * windows
    return t[:n].reshape(windows, -1).mean(axis=1), dev[:n].reshape(windows, -1).max(axis=1)


def growth_rate(t: np.ndarray, signal: np.ndarray, min_ratio: float = 3.0) -> float | None:
    """sigma [1/s] fitted to the envelope's growth over the record's second half, or None when the envelope
    grew less than ``min_ratio`` over it (a bounded or barely growing run) or the record is too short."""
    t = np.asarray(t, float)
    x = np.asarray(signal, float)
    ok = np.isfinite(x)
    t, x = t[ok], x[ok]
    if len(t) < 128:
        return None
    tt, env = _envelope(t, x)
    half = len(env) // 2
    slope, _ = np.polyfit(tt[half:], np.log(np.maximum(env[half:], 1e-300)), 1)
    if slope * (tt[-1] - tt[half]) < np.log(min_ratio):
        return None
    return float(slope)


def dominant_frequency(t: np.ndarray, signal: np.ndarray) -> float | None:
    """Frequency [Hz] of the largest spectral line of the record's last quarter (where the growth dominates)."""
    t = np.asarray(t, float)
    x = np.asarray(signal, float)
    q = len(t) // 4
    if q < 16 or not np.all(np.isfinite(x[-q:])):
        return None
    f, a = amplitude_spectrum(t[-q:], x[-q:])
    return float(f[1 + int(np.argmax(a[1:]))])
