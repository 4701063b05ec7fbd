"""Combination-resonance identification: label spectral peaks with |m f_base + n f_vc + k f_rot|.

The paper's rule (Table 1): tones sit at |+-m f_base +- n f_vc| for small integers. Each peak gets the simplest
relation (lowest order |m| + |n| + |k|, then fewest terms, then closest) that lands within the tolerance
(by default the spectrum's frequency resolution, at least 0.5 Hz), or none: "unexplained". ``k`` (the rotation
frequency f_rot) is only tried when the unbalance is on, since without it nothing excites 1X.
"""

from __future__ import annotations

import itertools


def _term(coef: int, name: str) -> str:
    return name if abs(coef) == 1 else f"{abs(coef)} {name}"


def relation_text(m: int, n: int, k: int, extra: tuple | list = ()) -> str:
    """E.g. (m, n, k) = (-2, 1, 0) -> 'f_vc - 2 f_base'; positive terms first, in the order f_vc, f_base, f_rot,
    then ``extra`` (coefficient, name) pairs (a harmonic balance's foundation tones f_t1, ...)."""
    terms = [(n, "f_vc"), (m, "f_base"), (k, "f_rot"), *extra]
    pos = [_term(c, nm) for c, nm in terms if c > 0]
    neg = [_term(c, nm) for c, nm in terms if c < 0]
    text = " + ".join(pos)
    for t in neg:
        text += f" - {t}"
    return text


def explain(
    freq_hz: float,
    f_base: float,
    f_vc: float,
    f_rot: float | None,
    tol_hz: float,
    max_m: int = 6,
    max_n: int = 4,
    max_k: int = 2,
    max_order: int = 7,
):
    """The simplest (m, n, k) with |m f_base + n f_vc + k f_rot| within tol_hz of freq_hz, or None.

    Simplest: lowest order |m| + |n| + |k| (at most max_order), then fewest terms, then smallest error, then
    fewest base-excitation multiples (so at f_base = f_vc a tone reads as the bearing's own f_vc harmonic).
    """
    ms = range(-max_m, max_m + 1) if f_base > 0 else [0]
    ns = range(-max_n, max_n + 1) if f_vc > 0 else [0]
    ks = range(-max_k, max_k + 1) if f_rot else [0]
    best = None
    for m, n, k in itertools.product(ms, ns, ks):
        if m == n == k == 0 or abs(m) + abs(n) + abs(k) > max_order:
            continue
        value = m * f_base + n * f_vc + k * (f_rot or 0.0)
        if value <= 0:  # each |relation| once: keep the sign that makes it positive
            continue
        err = abs(value - freq_hz)
        if err > tol_hz:
            continue
        key = (abs(m) + abs(n) + abs(k), (m != 0) + (n != 0) + (k != 0), err, abs(m))
        if best is None or key < best[0]:
            best = (key, (m, n, k))
    return None if best is None else best[1]


def combination_table(
    peaks_by_direction: dict, f_base: float, f_vc: float, f_rot: float | None, tol_hz: float
) -> list[dict]:
    """Rows ``{freq_hz, amplitude_m, direction, relation, m, n, k, order}``, by direction then frequency.

    ``peaks_by_direction``: {"x": [{freq_hz, amplitude}...], "y": [...]}.
    """
    rows = []
    for direction, peaks in peaks_by_direction.items():
        for pk in peaks:
            hit = explain(pk["freq_hz"], f_base, f_vc, f_rot, tol_hz)
            m, n, k = hit if hit else (None, None, None)
            rows.append(
                dict(
                    freq_hz=float(pk["freq_hz"]),
                    amplitude_m=float(pk["amplitude"]),
                    direction=direction,
                    relation=relation_text(*hit) if hit else None,
                    m=m,
                    n=n,
                    k=k,
                    order=(abs(m) + abs(n) + abs(k)) if hit else None,
                )
            )
    return rows
