"""Reading one table of a model file: typed values, known keys, errors that name the entry and the field.

Shared by the model file reader (:mod:`.files`) and the laws that read their own tables (a bearing law's
``read``, :mod:`rotor_core.elements.bearing_laws`).
"""

from __future__ import annotations

import difflib
import math

from .schema import ModelFileError


def keys(where: str, table, allowed: set[str], required: set[str] = frozenset()) -> dict:
    if not isinstance(table, dict):
        raise ModelFileError(f"{where}: expected a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            near = difflib.get_close_matches(key, sorted(allowed), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else f" (known: {', '.join(sorted(allowed))})"
            raise ModelFileError(f"{where}.{key}: unknown key{hint}")
    for key in sorted(required):
        if key not in table:
            raise ModelFileError(f"{where}.{key}: missing")
    return table


def num(where: str, table: dict, key: str, default=None) -> float:
    v = table.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ModelFileError(f"{where}.{key}: expected a finite number, got {v!r}")
    return float(v)


def integer(where: str, table: dict, key: str, default=None) -> int:
    v = table.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int):
        raise ModelFileError(f"{where}.{key}: expected an integer, got {v!r}")
    return v


def pair(where: str, table: dict, key: str) -> tuple[float, float]:
    v = table.get(key)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = [v, v]
    if not isinstance(v, list) or len(v) != 2:
        raise ModelFileError(f"{where}.{key}: expected [x, y] (or one number for both), got {v!r}")
    return (num(where, {key: v[0]}, key), num(where, {key: v[1]}, key))
