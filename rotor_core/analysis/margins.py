"""Critical speeds judged as API 617 / API RP 684 practice judges them: amplification factor and separation
margin from the operating band (issue 38 item 1).

Rules implemented, as stated in API Standard 617 (7th ed., 2002; kept in the 8th ed., 2014) and explained in
API RP 684 (2nd ed., 2005); this module is not a certification, and each figure says what it rests on:

* **Amplification factor** ``AF = N_c / (N_2 - N_1)`` by the half-power method: ``N_c`` the peak of the
  unbalance response, ``N_1 < N_c < N_2`` where the response is ``peak / sqrt(2)`` (0.707 of it). For a single
  lightly damped mode it is ``1 / (2 zeta)``.
* **Separation margin** from the operating band ``[N_min, N_max]``: ``100 (N_min - N_c) / N_min`` for a critical
  below it, ``100 (N_c - N_max) / N_max`` above it; a critical inside the band has a negative margin (the
  distance to the nearer edge, counted against it).
* **Required margin**: none where ``AF < 2.5`` (critically damped); otherwise below the band
  ``min(16, 17 (1 - 1 / (AF - 1.5)))`` % and above it ``min(26, 10 + 17 (1 - 1 / (AF - 1.5)))`` %.
* **Balance quality grade** (``--grade G``, ISO 21940-11:2016): the permissible residual unbalance
  ``U = 9549 G m / n`` g mm for a grade G [mm/s], m the rotor's mass [kg] and n the maximum service speed
  (the band's top) [rpm]; placed whole at the mode's antinode (the grade's total, not split over planes).
* **Clearance check** (API 617 practice): at each ball bearing the shaft's peak-to-peak displacement relative
  to its outer ring, from the unbalance response round each critical, must stay within 75 % of the
  bearing's diametral clearance (2 x the radial clearance the model states).
* **Standard unbalance** (where none is given): ``U = 6350 W / N`` g mm, W the journal static load in kg (here
  the rotor's mass over its bearings' count, stated) and N the maximum continuous speed (the band's top), placed
  at the antinode of the mode it is to excite. AF and the margins do not depend on its amount (the response is
  linear in it); the response's size does.
"""

from __future__ import annotations

import math

import numpy as np

AF_CRITICALLY_DAMPED = 2.5
STANDARD = "API 617 (7th ed. 2002, 8th ed. 2014) / API RP 684 (2nd ed. 2005)"


def standard_unbalance_kgm(rotor_mass_kg: float, n_bearings: int, max_speed_rpm: float) -> float:
    """``U = 6350 W / N`` [g mm] as kg m, W the mean journal load [kg] (rotor mass over bearings)."""
    w = rotor_mass_kg / max(n_bearings, 1)
    return 6350.0 * w / max_speed_rpm * 1e-6


#: the clearance check's fraction of the diametral clearance (API 617)
CLEARANCE_FRACTION = 0.75


def grade_unbalance_kgm(grade_mm_s: float, rotor_mass_kg: float, max_speed_rpm: float) -> float:
    """ISO 21940-11's permissible residual unbalance ``U = 9549 G m / n`` [g mm], as kg m."""
    return 9549.0 * grade_mm_s * rotor_mass_kg / max_speed_rpm * 1e-6


def clearance_check(peak_pp_m: float, radial_clearance_m: float) -> dict:
    """A bearing's peak-to-peak relative displacement against :data:`CLEARANCE_FRACTION` of its diametral
    clearance: ``{peak_pp_m, limit_m, used_pct, passes}``."""
    limit = CLEARANCE_FRACTION * 2.0 * radial_clearance_m
    used = 100.0 * peak_pp_m / (2.0 * radial_clearance_m) if radial_clearance_m > 0 else math.inf
    return dict(peak_pp_m=float(peak_pp_m), limit_m=float(limit), used_pct=float(used), passes=bool(peak_pp_m <= limit))


def half_power(speeds_rpm: np.ndarray, amplitude: np.ndarray, near_rpm: float | None = None) -> dict:
    """A response peak and its half-power points (linear interpolation between samples): ``{peak_rpm, peak_m,
    n1_rpm, n2_rpm, amplification_factor}``. The peak is the local maximum nearest ``near_rpm`` (default the
    largest); its half-power points are looked for only down to the valleys either side of it, so a neighbouring
    mode's peak is not taken for this one's skirt: where the response does not fall to 0.707 of the peak before
    a valley (two modes whose peaks merge) or the speeds end, that point and AF are None."""
    from scipy.signal import find_peaks

    s, a = np.asarray(speeds_rpm, float), np.asarray(amplitude, float)
    peaks, _ = find_peaks(a)
    if near_rpm is None or not len(peaks):
        k = int(np.argmax(a))
    else:
        k = int(peaks[np.argmin(np.abs(s[peaks] - near_rpm))])
    peak = float(a[k])
    if 0 < k < len(a) - 1:  # a parabola through the three samples round the peak
        y0, y1, y2 = a[k - 1], a[k], a[k + 1]
        den = y0 - 2 * y1 + y2
        shift = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        peak_rpm = float(s[k] + shift * (s[k + 1] - s[k - 1]) / 2)
        peak = float(y1 - 0.25 * (y0 - y2) * shift)
    else:
        peak_rpm = float(s[k])
    level = peak / math.sqrt(2.0)
    valleys, _ = find_peaks(-a)
    left = int(valleys[valleys < k].max()) if np.any(valleys < k) else 0
    right = int(valleys[valleys > k].min()) if np.any(valleys > k) else len(a) - 1
    n1 = n2 = None
    below = np.flatnonzero(a[left:k] < level)
    if below.size:
        i = left + int(below[-1])
        n1 = float(np.interp(level, [a[i], a[i + 1]], [s[i], s[i + 1]]))
    above = np.flatnonzero(a[k : right + 1] < level)
    if above.size:
        i = k + int(above[0])
        n2 = float(np.interp(level, [a[i], a[i - 1]], [s[i], s[i - 1]]))
    af = peak_rpm / (n2 - n1) if n1 is not None and n2 is not None and n2 > n1 else None
    interior = bool(0 < k < len(a) - 1)  # a peak, not the speeds' edge the response rises towards
    return dict(peak_rpm=peak_rpm, peak_m=peak, n1_rpm=n1, n2_rpm=n2, amplification_factor=af, interior=interior)


def separation_margin_pct(critical_rpm: float, band_rpm: tuple[float, float]) -> float:
    """The margin [%] from the band: positive outside it, negative inside (distance to the nearer edge)."""
    lo, hi = band_rpm
    if critical_rpm < lo:
        return 100.0 * (lo - critical_rpm) / lo
    if critical_rpm > hi:
        return 100.0 * (critical_rpm - hi) / hi
    if critical_rpm - lo < hi - critical_rpm:
        return -100.0 * (critical_rpm - lo) / lo
    return -100.0 * (hi - critical_rpm) / hi


def required_margin_pct(af: float | None, critical_rpm: float, band_rpm: tuple[float, float]) -> float:
    """The margin [%] the rules require for this AF (0 where AF < 2.5 or none was found: no peak to speak of)."""
    if af is None or af < AF_CRITICALLY_DAMPED:
        return 0.0
    term = 17.0 * (1.0 - 1.0 / (af - 1.5))
    if critical_rpm <= 0.5 * (band_rpm[0] + band_rpm[1]):  # below (or inside, nearer the bottom)
        return min(16.0, term)
    return min(26.0, 10.0 + term)


def judge(critical: dict, band_rpm: tuple[float, float]) -> dict:
    """A critical's row: its half-power figures with ``separation_margin_pct``, ``required_margin_pct`` and
    ``passes`` (margin at least the required one)."""
    n = critical["speed_rpm"]
    sm = separation_margin_pct(n, band_rpm)
    req = required_margin_pct(critical.get("amplification_factor"), n, band_rpm)
    passes = sm >= req if req > 0 else True
    return dict(critical, separation_margin_pct=sm, required_margin_pct=req, passes=bool(passes))
