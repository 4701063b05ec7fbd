"""A finished study (its result dict) as CSV or NPZ: the kind's own table (``StudyKind.table``)."""

from __future__ import annotations

import csv
import io
import json

import numpy as np

from ..atomic import atomic_path
from .engine import kind_of


def study_table(result: dict) -> tuple[list[str], list[list]]:
    """The study's rows flattened to a table (header, rows), as its kind lays them out."""
    return kind_of(result["kind"]).table(result)


def study_csv(result: dict) -> str:
    """The study as CSV: a comment line with its assumptions and spec, then :func:`study_table`."""
    buf = io.StringIO()
    buf.write(f"# rotor_core {result['kind']} study: {result['assumption_text']}; spec {json.dumps(result['spec'])}")
    buf.write(" (stopped early)\n" if result["stopped"] else "\n")
    cols, rows = study_table(result)
    w = csv.writer(buf)
    w.writerow(cols)
    w.writerows([("" if v is None else f"{v:.9g}" if isinstance(v, float) else v) for v in row] for row in rows)
    return buf.getvalue()


def study_npz(result: dict, path: str) -> None:
    """The study as NPZ: each table column as an array, plus the whole study as JSON (``study_json``)."""
    from ..report import jsonable

    cols, rows = study_table(result)
    arrays = {}
    for j, c in enumerate(cols):
        col = [r[j] for r in rows]
        arrays[c] = (
            np.array(["" if v is None else v for v in col])
            if any(isinstance(v, str) for v in col)
            else (np.array([np.nan if v is None else v for v in col], dtype=float))
        )
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, study_json=np.array(json.dumps(jsonable(result))), **arrays)
