"""One vocabulary for what a run measured at a shaft node, whatever moved the foundation (issue 34).

A run under the knobs' sine, under tones, a record, random motion or a shock is summarised here with the same
keys, so two runs of the same motion given two ways can be compared from their outputs. Each key names its
reference; ``c`` is ``x`` or ``y``:

``pp_c_m``
    peak-to-peak of the absolute displacement (fixed, inertial frame) over the analysed window [m]
``pp_c_relative_to_base_m``
    peak-to-peak of the displacement relative to the foundation (node minus the foundation's displacement) [m]
``rms_c_m``, ``rms_c_relative_to_base_m``
    RMS about the window's mean (the static sag removed), absolute and relative to the foundation [m]
``peak_c_relative_to_base_m``
    the largest excursion relative to the foundation from the static position (where every run starts, the
    foundation at rest): what a clearance or a rub check reads [m]
"""

from __future__ import annotations

import numpy as np

from .environment import rms

AXES = "xy"

#: every key :func:`node_measures` gives, with what it measures (the docs and the report's table read these)
NODE_MEASURES = {
    "pp_{c}_m": "peak-to-peak, absolute",
    "pp_{c}_relative_to_base_m": "peak-to-peak, relative to the foundation",
    "rms_{c}_m": "RMS about the mean, absolute",
    "rms_{c}_relative_to_base_m": "RMS about the mean, relative to the foundation",
    "peak_{c}_relative_to_base_m": "largest excursion from the static position, relative to the foundation",
}


def measure_keys() -> list[str]:
    return [k.format(c=c) for k in NODE_MEASURES for c in AXES]


def node_measures(xy_m: np.ndarray, base_xy_m: np.ndarray | None, static_xy_m) -> dict:
    """The :data:`NODE_MEASURES` of a node's record: ``xy_m`` (n, 2) absolute displacement [m], ``base_xy_m``
    (n, 2) the foundation's displacement at the same instants (None: not known, as in a run saved before it was
    kept; the relative measures are then None), ``static_xy_m`` the node's static (x, y) [m]. An empty or
    non-finite record gives None for every key."""
    xy = np.asarray(xy_m, float)
    out = dict.fromkeys(measure_keys())
    if xy.ndim != 2 or len(xy) < 2 or not np.all(np.isfinite(xy)):
        return out
    static = np.asarray(static_xy_m, float)
    for k, c in enumerate(AXES):
        out[f"pp_{c}_m"] = float(np.ptp(xy[:, k]))
        out[f"rms_{c}_m"] = rms(xy[:, k])
        if base_xy_m is not None:
            rel = xy[:, k] - np.asarray(base_xy_m, float)[:, k]
            out[f"pp_{c}_relative_to_base_m"] = float(np.ptp(rel))
            out[f"rms_{c}_relative_to_base_m"] = rms(rel)
            out[f"peak_{c}_relative_to_base_m"] = float(np.max(np.abs(rel - static[k])))
    return out
