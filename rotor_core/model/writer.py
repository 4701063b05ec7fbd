"""Bearing stations written back as model-file TOML, so an edited machine is a file like any other.

The dashboard's bearing panel edits a station's law, ring and support; the edit is saved as a small model file
that ``extends`` the machine's own file and replaces the edited stations by name (``docs/models.md``,
"extends"). The file is what a run, a report and the command line read: the edited machine has its own name
and digest, and ``rotor-core ... --model FILE`` reproduces it. Only stations are written (a file that extends
another keeps its shafts); :func:`station_table` is read back by :func:`rotor_core.model.files.load_model` to
the same :class:`~rotor_core.model.schema.BearingStation` (a test holds that round trip for every law).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, fields
from pathlib import Path

from .schema import BearingStation, ModelFileError


def law_table(law) -> dict:
    """A bearing law's table (``ball = {...}``, ``linear = {...}``): its description's fields under the keys the
    reader takes (its field names), a one-value coefficient list as a number, unset fields left out."""
    out = {}
    for f in fields(law):
        if f.name == "kind" or not f.init:
            continue
        v = getattr(law, f.name)
        if v is None:
            continue
        if isinstance(v, tuple):
            v = v[0] if len(v) == 1 and getattr(law, "speeds_rad_s", None) is None else list(v)
        out[f.name] = v
    return out


def station_table(station: BearingStation) -> dict:
    """One ``[[bearings]]`` entry for ``station``, whole (its law, rings and support)."""
    t = dict(name=station.name, node=station.node, inner_ring_mass_kg=station.inner_ring_mass_kg)
    if station.outer_ring_mass_kg is not None:
        t["outer_ring_mass_kg"] = station.outer_ring_mass_kg
    t[station.law.kind] = law_table(station.law)
    if station.ring is not None:
        t["ring"] = asdict(station.ring)
    if station.support is not None:
        t["support"] = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(station.support).items()}
    return t


def _value(v) -> str:
    """A TOML value: a string, a finite number, a boolean, a list of them or an inline table."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ModelFileError(f"model file: {v!r} is not a value a model file holds")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    raise ModelFileError(f"model file: cannot write {type(v).__name__} {v!r}")


def extension_text(extends: str | Path, name: str, stations: list[BearingStation], notes: str = "") -> str:
    """A model file that extends the file ``extends`` (an absolute path) and replaces ``stations`` by name."""
    lines = [
        f"name = {_value(name)}",
        f"extends = {_value(str(extends))}",
    ]
    if notes:
        lines.append(f"notes = {_value(notes)}")
    for st in stations:
        lines += ["", "[[bearings]]"]
        lines += [f"{k} = {_value(v)}" for k, v in station_table(st).items()]
    return "\n".join(lines) + "\n"
