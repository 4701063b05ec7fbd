"""Modes followed across speeds (issue 38 items 1 and 7): a Campbell diagram's points joined into lines, one per
mode, as ROSS users read them, and one whirl label per line.

At each speed the eigensolver lists modes by frequency, so where two modes cross or veer the k-th mode of one
speed is not the k-th of the next. Consecutive speeds' modes are paired by an assignment (scipy's
``linear_sum_assignment``) that minimises 1 - MAC of their shapes (the modal assurance criterion of the complex
x and y shapes at the nodes) plus their relative frequency change; a pairing worse than :data:`MAX_COST` starts a
new line. Without shapes (a result saved before rows carried them) the frequency change alone pairs them.

A line's whirl is the label most of its speeds give it, "standstill" (0 rpm) not counted: a near-planar mode's
sense can flip from speed to speed with round-off, the line's label does not."""

from __future__ import annotations

from collections import Counter

import numpy as np
from scipy.optimize import linear_sum_assignment

#: a pairing costlier than this (1 - MAC + relative frequency change) starts a new line
MAX_COST = 0.8


def _shape_vector(shape: dict) -> np.ndarray:
    x = np.asarray(shape["x_re"], float) + 1j * np.asarray(shape["x_im"], float)
    y = np.asarray(shape["y_re"], float) + 1j * np.asarray(shape["y_im"], float)
    return np.concatenate([x, y])


def mac(u: np.ndarray, v: np.ndarray) -> float:
    """The modal assurance criterion of two complex shapes: |u^H v|^2 / (|u|^2 |v|^2), 1 for the same shape."""
    den = float(np.vdot(u, u).real * np.vdot(v, v).real)
    return float(abs(np.vdot(u, v)) ** 2 / den) if den > 0 else 0.0


def pairing_cost(row_a: dict, row_b: dict) -> np.ndarray:
    """(modes of ``row_a``, modes of ``row_b``): 1 - MAC of their shapes (0 without shapes) plus the relative
    frequency change."""
    fa, fb = np.asarray(row_a["frequencies_hz"], float), np.asarray(row_b["frequencies_hz"], float)
    scale = np.maximum(np.maximum(np.abs(fa)[:, None], np.abs(fb)[None, :]), 1e-9)
    cost = np.abs(fa[:, None] - fb[None, :]) / scale
    sa, sb = row_a.get("shapes"), row_b.get("shapes")
    if sa and sb and len(sa) == len(fa) and len(sb) == len(fb):
        va, vb = [_shape_vector(s) for s in sa], [_shape_vector(s) for s in sb]
        cost = cost + np.array([[1.0 - mac(u, v) for v in vb] for u in va])
    return cost


def line_whirl(labels: list[str]) -> str:
    """The whirl most of a line's speeds give (standstill not counted; planar where none other is given)."""
    counted = Counter(w for w in labels if w != "standstill")
    if not counted:
        return labels[0] if labels else "planar"
    return max(counted.items(), key=lambda kv: (kv[1], kv[0] == "forward", kv[0] == "backward"))[0]


def track_modes(rows: list[dict]) -> list[dict]:
    """The modes of Campbell rows (each ``frequencies_hz``, ``damping_ratios``, ``whirl`` and optionally
    ``shapes``) joined into lines: each ``{"points": [(row, mode), ...], "whirl": label}``, in the order the
    lines start (the first row's modes by frequency first)."""
    lines: list[dict] = []
    open_lines: dict[int, int] = {}  # mode index in the previous row -> its line
    for i, row in enumerate(rows):
        n = len(row["frequencies_hz"])
        now: dict[int, int] = {}
        if i > 0 and open_lines and n:
            prev = rows[i - 1]
            cost = pairing_cost(prev, row)
            a, b = linear_sum_assignment(cost)
            for ja, jb in zip(a, b):
                if ja in open_lines and cost[ja, jb] <= MAX_COST:
                    now[int(jb)] = open_lines[int(ja)]
        for j in range(n):
            if j not in now:
                lines.append(dict(points=[]))
                now[j] = len(lines) - 1
            lines[now[j]]["points"].append((i, j))
        open_lines = now
    for line in lines:
        line["whirl"] = line_whirl([rows[i]["whirl"][j] for i, j in line["points"]])
    return lines
