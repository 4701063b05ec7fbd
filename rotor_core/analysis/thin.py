"""Thinning data for plots and messages: the one place that decides which samples a view keeps."""

from __future__ import annotations

import numpy as np


def every_kth(max_points: int, *arrays: np.ndarray) -> np.ndarray | tuple[np.ndarray, ...]:
    """Every k-th sample of each array, k the smallest stride leaving at most max_points."""
    n = len(arrays[0]) if arrays else 0
    k = max(1, int(np.ceil(n / max(max_points, 1))))
    out = tuple(np.asarray(a)[::k] for a in arrays)
    return out if len(out) != 1 else out[0]


def peak_preserving(f: np.ndarray, a: np.ndarray, f_max: float, points: int) -> tuple[np.ndarray, np.ndarray]:
    """(f, a) up to f_max, thinned to about ``points`` by keeping each block's largest value (peaks survive)."""
    keep = f <= f_max
    f, a = f[keep], a[keep]
    if len(f) <= points:
        return f, a
    k = int(np.ceil(len(f) / points))
    n = len(f) // k * k
    idx = np.argmax(a[:n].reshape(-1, k), axis=1) + np.arange(0, n, k)
    return f[idx], a[idx]
