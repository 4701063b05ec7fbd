"""Poincare sections and what kind of motion they show.

A steady response sampled once per period of a forcing (the base excitation) is one point if it is periodic at
that period, p points if its period is p forcing periods, a closed curve if it is quasi-periodic (the ball-pass
frequency f_vc incommensurate with f_base) and a cloud if it is chaotic. :func:`classify` states its test:

1. **periodic, period p**: the smallest p <= ``max_period`` (64) with every sample of the later half of the
   record within ``tol`` (1e-4) of the section's own spread of the one p samples before, or within ``floor``
   (1e-7) of the orbit's peak-to-peak (a period-1 section's spread is round-off). A settled numerical solution
   repeats to round-off (1e-12 measured), a start-up transient still decaying does not, and neither does a
   quasi-periodic section near a commensurate ratio (f_base = 100.002 Hz drifts by about 1 % of its spread every
   25 samples, which a tolerance against the orbit's size called "period 25");
2. otherwise the **0-1 test for chaos** (Gottwald and Melbourne, 2004; the correlation form, 2009) on the x
   samples: K near 0 for regular (quasi-periodic) motion, near 1 for chaotic motion; K above ``k_chaos`` is
   called chaotic.

The 0-1 test needs long series: it is applied only to at least ``min_samples_01`` (1000) samples, fewer give
"too short". Measured on this model (passive ring, 4200 rpm, A = 0.2 mm, f_base = 85, 95, 125, 135 Hz, where
f_vc / f_base has no small denominator): with 85-135 samples (1 s) K was 0.50-0.92, "chaotic"; with 340-540
(4 s) 0.00-0.26; with 850-1350 (10 s) below 0.02, quasi-periodic. The short-record K values were artefacts.
:func:`rotor_core.bifurcation.run_poincare_case` records that many base periods when a run is not periodic.
"""

from __future__ import annotations

import numpy as np

#: the fewest Poincare samples the 0-1 test is applied to (see the module's note)
MIN_SAMPLES_01 = 1000


def poincare_samples(t: np.ndarray, x: np.ndarray, y: np.ndarray, freq_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) interpolated at t = k / freq_hz within the record."""
    if freq_hz <= 0 or len(t) < 2:
        return np.zeros(0), np.zeros(0)
    k = np.arange(np.ceil(t[0] * freq_hz), np.floor(t[-1] * freq_hz) + 1)
    ts = k / freq_hz
    return np.interp(ts, t, x), np.interp(ts, t, y)


def zero_one_test(phi: np.ndarray, n_c: int = 100, seed: int = 0) -> float:
    """Gottwald-Melbourne K (median over n_c random frequencies c in (pi/5, 4pi/5)) of the series phi."""
    phi = np.asarray(phi, float)
    n = len(phi)
    if n < 50:
        return float("nan")
    rng = np.random.default_rng(seed)
    j = np.arange(1, n + 1)
    n_cut = n // 10
    lags = np.arange(1, n_cut + 1)
    mean2 = phi.mean() ** 2
    ks = []
    for c in rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c):
        p = np.cumsum(phi * np.cos(j * c))
        q = np.cumsum(phi * np.sin(j * c))
        m = np.array([np.mean((p[k:] - p[:-k]) ** 2 + (q[k:] - q[:-k]) ** 2) for k in lags])
        d = m - mean2 * (1 - np.cos(lags * c)) / (1 - np.cos(c))  # the oscillating term removed
        if np.std(d) == 0:
            ks.append(0.0)
            continue
        ks.append(float(np.corrcoef(lags, d)[0, 1]))
    return float(np.median(ks))


def classify(
    px: np.ndarray,
    py: np.ndarray,
    scale: float | None = None,
    tol: float = 1e-4,
    max_period: int = 64,
    floor: float = 1e-7,
    k_chaos: float = 0.5,
    min_samples_01: int = MIN_SAMPLES_01,
) -> dict:
    """{kind: 'periodic' | 'quasi-periodic' | 'chaotic' | 'too short', period, k_01, n_samples, test}.

    ``scale``: the orbit's peak-to-peak, for the round-off ``floor`` (default: the section's own size).
    ``tolerance_m`` (periodic): the distance the repeat was held to."""
    px, py = np.asarray(px, float), np.asarray(py, float)
    n = len(px)
    out = dict(kind="too short", period=None, k_01=None, n_samples=n)
    out["test"] = (
        f"periodic: smallest p <= {max_period} with every Poincare sample of the later half within {tol:g} of "
        f"the section's spread (or {floor:g} of the orbit's size) of the one p before; else, on at least "
        f"{min_samples_01} samples, the 0-1 test (K > {k_chaos:g}: chaotic, else quasi-periodic, which includes "
        f"periodic motion of more than {max_period} base periods)"
    )
    if n < 8:
        return out
    hx, hy = px[n // 2 :], py[n // 2 :]  # the later half: the furthest from the start-up
    spread = max(np.ptp(hx), np.ptp(hy))  # the section's own size: a quasi-periodic curve's, or p points'
    scale = spread if scale is None else scale
    # within tol of the section's spread (a near-commensurate quasi-periodic section drifts by a small fraction
    # of the orbit every p samples, but not of its own spread: 100.002 Hz was "period 25" against the orbit),
    # or within the round-off floor of the orbit (a period-1 section's spread is itself round-off)
    limit = max(tol * spread, floor * scale, 1e-300)
    for p in range(1, min(max_period, len(hx) // 2) + 1):
        if np.max(np.hypot(hx[p:] - hx[:-p], hy[p:] - hy[:-p])) <= limit:
            return dict(out, kind="periodic", period=p, tolerance_m=float(limit))
    if n < min_samples_01:
        return dict(out, needed=min_samples_01)
    k = zero_one_test(px)
    out["k_01"] = k
    if not np.isfinite(k):
        return out
    return dict(out, kind="chaotic" if k > k_chaos else "quasi-periodic")
