"""What the rotor does in a foundation environment (issue 20): spectra, RMS and peaks, the base-to-rotor
transfer estimate, and the bearings' contact, from recorded samples (arrays, not models).

Spectral estimates are Welch's (scipy.signal.welch, Hann window, 50 % overlap); the segment length is stated
with the results as ``resolution_hz`` and ``averages``. H1 = S_ub,y / S_ub,ub with the magnitude-squared
coherence (scipy.signal.csd, scipy.signal.coherence, the same segments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal


@dataclass(frozen=True)
class WelchPlan:
    """How the spectra were estimated: ``nperseg`` samples a segment at ``fs_hz``."""

    fs_hz: float
    nperseg: int
    n_samples: int

    @property
    def resolution_hz(self) -> float:
        return self.fs_hz / self.nperseg

    @property
    def averages(self) -> int:
        """Segments averaged (50 % overlap)."""
        step = self.nperseg // 2
        return max(1, (self.n_samples - self.nperseg) // step + 1)

    def to_dict(self) -> dict:
        return {
            "method": "Welch, Hann window, 50 % overlap",
            "resolution_hz": self.resolution_hz,
            "averages": self.averages,
            "segment_s": self.nperseg / self.fs_hz,
        }


def welch_plan(n_samples: int, dt_s: float, segments: int = 8) -> WelchPlan:
    """Segments of about 1/``segments`` of the record (a power of two samples), so about 2 x segments - 1
    averages: the resolution and the estimate's scatter (about 1/sqrt(averages)) stated together."""
    nperseg = 2 ** int(np.floor(np.log2(max(n_samples // segments, 16))))
    return WelchPlan(1.0 / dt_s, min(nperseg, n_samples), n_samples)


def psd(x: np.ndarray, plan: WelchPlan) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD of x [unit^2/Hz] at the plan's frequencies."""
    return signal.welch(x, fs=plan.fs_hz, window="hann", nperseg=plan.nperseg, detrend="constant")


def h1(u: np.ndarray, y: np.ndarray, plan: WelchPlan) -> dict:
    """H1 estimate of the transfer from u to y with coherence, at the plan's frequencies."""
    kw = dict(fs=plan.fs_hz, window="hann", nperseg=plan.nperseg, detrend="constant")
    f, suu = signal.welch(u, **kw)
    _, suy = signal.csd(u, y, **kw)
    _, coh = signal.coherence(u, y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        H = np.where(suu > 0, suy / suu, np.nan)
    return {"frequency_hz": f, "magnitude": np.abs(H), "phase_deg": np.degrees(np.angle(H)), "coherence": coh}


def rms(x: np.ndarray) -> float:
    """RMS about the mean."""
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean((x - x.mean()) ** 2)))


def band_ratio(f: np.ndarray, estimate: np.ndarray, target, f_lo: float, f_hi: float) -> dict:
    """How an estimated PSD matches a target function over [f_lo, f_hi]: the mean and the spread of
    estimate / target on the lines inside, and the ratio of their integrals."""
    inside = (f >= f_lo) & (f <= f_hi)
    t = target(f[inside])
    keep = t > 0
    ratio = estimate[inside][keep] / t[keep]
    return {
        "band_hz": [f_lo, f_hi],
        "lines": int(keep.sum()),
        "mean_ratio": float(np.mean(ratio)) if ratio.size else None,
        "ratio_std": float(np.std(ratio)) if ratio.size else None,
        "integral_ratio": float(
            np.trapezoid(estimate[inside][keep], f[inside][keep]) / np.trapezoid(t[keep], f[inside][keep])
        )
        if ratio.size > 1
        else None,
    }


def contact(ball_loads_n: np.ndarray) -> dict:
    """A ball bearing's contact over the record from its ball loads (samples x balls) [N]: the fraction of
    samples with no ball loaded (the clearance open all round), the peak ball load, and whether contact was
    ever lost."""
    loaded = np.any(ball_loads_n > 0.0, axis=1)
    return {
        "clearance_open_fraction": float(1.0 - loaded.mean()) if loaded.size else None,
        "peak_ball_load_n": float(ball_loads_n.max()) if ball_loads_n.size else None,
        "lost_contact": bool(loaded.size and not loaded.all()),
    }
