"""Growth rate of an unbounded response: the physical result of an unstable run, rather than the time it took
to cross some bound.

The envelope (the largest deviation from the record's early mean in each of up to 100 consecutive windows of
two periods of the growing tone or more) is looked at in log. A linear instability grows like
exp(Re(lambda) t), lambda the unstable eigenvalue: a straight rising stretch of the log envelope, the
**exponential phase**. Before it the envelope sits on the forced response (a floor the growth has not yet
passed); after it the growth may level off (**saturation**, a bounded orbit the nonlinearity reached) or keep
going to the divergence bound. :func:`growth_fit` fits the exponential phase's slope sigma [1/s] and reports
the saturation level apart from it (a fit over a fixed part of the record mixes either into the rate:
CHANGELOG 0.6.0). sigma compares with the growth rate of the linearised mode at the growth's own frequency
(:func:`dominant_frequency`; :meth:`rotor_core.modal.ModalSummary.predicted_growth`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .spectrum import amplitude_spectrum

WINDOWS = 100
#: the exponential phase's local slope (over SPAN windows) stays within this fraction of the phase's fit
SLOPE_TOLERANCE = 0.25
SPAN = 5
#: a tail within this factor of the envelope's largest value is the saturated level (when it is flat)
SATURATION_BAND = 2.0


@dataclass(frozen=True)
class GrowthFit:
    """The exponential phase of a growing record: ``rate_1_s`` fitted to the log envelope over
    ``from_s``–``to_s`` (the envelope grew ``factor`` times there); ``saturation`` the envelope's level [the
    signal's unit] when the growth levelled off after the phase, else None (it grew to the record's end)."""

    rate_1_s: float
    from_s: float
    to_s: float
    factor: float
    saturation: float | None

    def to_dict(self) -> dict:
        return asdict(self)


def _envelope(t: np.ndarray, x: np.ndarray, windows: int = WINDOWS) -> tuple[np.ndarray, np.ndarray]:
    """(window centre times, largest |x - early mean| in each window)."""
    dev = np.abs(x - np.mean(x[: max(len(x) // 10, 8)]))
    n = len(x) // windows * windows
    return t[:n].reshape(windows, -1).mean(axis=1), dev[:n].reshape(windows, -1).max(axis=1)


def _slope(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.polyfit(t, y, 1)[0])


def growth_fit(t: np.ndarray, signal: np.ndarray, min_ratio: float = 3.0) -> GrowthFit | None:
    """The exponential phase of ``signal`` (see the module), or None when no straight rising stretch of the
    log envelope grew ``min_ratio`` times or more (a bounded or barely growing run), or the record is too short.

    The rise ends at the record's end, or where a flat tail within a factor 2 of the envelope's largest value
    starts (then that tail's median is the saturation level). The phase starts from the rise's last 5
    windows (moved back over the knee into saturation) and reaches out on both sides while the log envelope's
    local slope (over 5 windows) stays positive and within 25 % of the phase's fit, so the floor of the forced
    response before it and the knee into saturation after it are left out."""
    t = np.asarray(t, float)
    x = np.asarray(signal, float)
    ok = np.isfinite(x)
    t, x = t[ok], x[ok]
    if len(t) < 128:
        return None
    f = dominant_frequency(t, x)
    # windows of two periods of the growing tone or more: a window's largest value of a shorter stretch is noise
    windows = int(np.clip((t[-1] - t[0]) * (f or 0.0) / 2.0, 4 * SPAN, WINDOWS))
    tt, env = _envelope(t, x, windows)
    log_env = np.log(np.maximum(env, 1e-300))
    n = len(log_env)
    top = int(np.argmax(log_env))
    tail = top
    while tail > 0 and log_env[tail - 1] >= log_env[top] - np.log(SATURATION_BAND):
        tail -= 1
    end = n
    saturation = None
    if n - tail >= 2 * SPAN:
        # a long stretch near the largest value: saturated if it is flat against the rise before it
        rise_before = log_env[tail] - log_env[max(tail - 2 * SPAN, 0)]
        level_change = abs(log_env[-1] - log_env[tail])
        if rise_before > 2 * level_change:
            end, saturation = tail + 1, float(np.median(env[tail:]))
    if end < SPAN:
        return None
    # the seed: the rise's last SPAN windows, moved back over a knee (a slope that grows going back: the bend
    # into saturation); then outwards while the local slope stays near the fit. Not the steepest stretch: a
    # start-up transient or the beat of the growing tone with a forcing line near it is steeper than the growth
    slopes = [_slope(tt[i : i + SPAN], log_env[i : i + SPAN]) for i in range(end - SPAN + 1)]
    start = end - SPAN
    while start > 0 and slopes[start - 1] > slopes[start]:
        start -= 1
    stop = start + SPAN
    rate = slopes[start]
    if rate <= 0:
        return None

    def near(i: int) -> bool:
        return slopes[i] > 0 and abs(slopes[i] - rate) <= SLOPE_TOLERANCE * rate

    while True:
        if start > 0 and near(start - 1):
            start -= 1
        elif stop < end and near(stop - SPAN + 1):
            stop += 1
        else:
            break
        rate = _slope(tt[start:stop], log_env[start:stop])
    end = stop
    factor = float(np.exp(rate * (tt[end - 1] - tt[start])))
    if factor < min_ratio:
        return None
    return GrowthFit(float(rate), float(tt[start]), float(tt[end - 1]), factor, saturation)


def growth_rate(t: np.ndarray, signal: np.ndarray, min_ratio: float = 3.0) -> float | None:
    """sigma [1/s] of the record's exponential phase (:func:`growth_fit`), or None when there is none."""
    fit = growth_fit(t, signal, min_ratio)
    return None if fit is None else fit.rate_1_s


def dominant_frequency(t: np.ndarray, signal: np.ndarray) -> float | None:
    """Frequency [Hz] of the largest spectral line of the record's last quarter (where the growth dominates)."""
    t = np.asarray(t, float)
    x = np.asarray(signal, float)
    q = len(t) // 4
    if q < 16 or not np.all(np.isfinite(x[-q:])):
        return None
    f, a = amplitude_spectrum(t[-q:], x[-q:])
    return float(f[1 + int(np.argmax(a[1:]))])
