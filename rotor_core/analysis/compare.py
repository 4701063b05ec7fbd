"""Two results side by side (issue 38 item 3, A/B comparison): what differs between their parameters, their
measures as A, B and B - A, and a study's table at the swept values both have. Pure functions of results (dicts
of values and rows), so the command line, the page and the comparison report list the same differences."""

from __future__ import annotations

import math


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and v is not None


def value_differences(a: dict, b: dict, skip=()) -> list[dict]:
    """Each key of ``a`` or ``b`` whose values differ (``skip``: keys left out), in ``a``'s order then ``b``'s
    new ones: ``{"name", "a", "b"}`` (None where one side has no such key)."""
    names = [k for k in a if k not in skip] + [k for k in b if k not in a and k not in skip]
    out = []
    for name in names:
        va, vb = a.get(name), b.get(name)
        same = va == vb or (_number(va) and _number(vb) and math.isnan(va) and math.isnan(vb))
        if not same:
            out.append(dict(name=name, a=va, b=vb))
    return out


def measure_rows(a: dict, b: dict, keys=None) -> list[dict]:
    """The numeric measures both results have (``keys``: these, in this order; default every shared numeric
    key of ``a``): ``{"name", "a", "b", "difference"}`` with difference = B - A and ``change`` = (B - A) / |A|
    (None where A is 0)."""
    names = keys if keys is not None else [k for k in a if _number(a.get(k)) and _number(b.get(k))]
    out = []
    for name in names:
        va, vb = a.get(name), b.get(name)
        if not (_number(va) and _number(vb)):
            continue
        d = float(vb) - float(va)
        out.append(dict(name=name, a=float(va), b=float(vb), difference=d, change=d / abs(va) if va else None))
    return out


def table_difference(cols: list, rows_a: list, rows_b: list, rel_tol: float = 1e-9) -> tuple[list, list]:
    """Two tables of the same columns (a study's report table: its first column the swept value), at the
    values of the first column both have (equal to ``rel_tol``): the columns (the value, then ``B - A`` of each
    column numeric in both; wall times left out: how long a point took is not a result) and one row per shared
    value. Rows of one side alone are left out."""
    if not cols or not rows_a or not rows_b:
        return [], []
    numeric = [
        j
        for j in range(1, len(cols))
        if not str(cols[j]).endswith("wall_s")
        and any(_number(r[j]) for r in rows_a)
        and any(_number(r[j]) for r in rows_b)
    ]
    out = []
    for ra in rows_a:
        xa = ra[0]
        if not _number(xa):
            continue
        rb = next((r for r in rows_b if _number(r[0]) and math.isclose(r[0], xa, rel_tol=rel_tol, abs_tol=1e-12)), None)
        if rb is None:
            continue
        out.append([xa] + [float(rb[j]) - float(ra[j]) if _number(ra[j]) and _number(rb[j]) else None for j in numeric])
    return [cols[0], *(f"{cols[j]}: B - A" for j in numeric)], out
