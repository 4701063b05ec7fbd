"""Which bearing law a model file's bearing uses, as data: the key of its law table names an entry of
:data:`BEARING_LAWS` (``ball = {...}``, ``linear = {...}``, ``rigid = {}``).

An entry says how to read the law's table into its description (``read(where, table)``: the law's spec, an
object with ``kind``, ``needs_outer_ring`` and ``check(where)``, errors naming ``where``) and how to build the
station's bearing element from it (``make(spec, station, key, coefficient_speed_rad_s, below)``: ``key`` is the
station's name in DOF names, ``below`` the body under the bearing when the station has no outer ring, a
support's or None for the foundation). The built-in laws register themselves when their modules are imported,
which the package does (``rotor_core.elements``: this registry imports none of them);
:func:`register_bearing_law` adds one from outside the package (a test does it from its own file), and model
files take its key at once. Nothing else switches on a bearing law's name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class BearingLaw:
    name: str  # the law table's key in a model file's [[bearings]] entry
    read: Callable  # (where, table) -> spec
    make: Callable  # (spec, station, key, coefficient_speed_rad_s, below) -> the bearing element


BEARING_LAWS: dict[str, BearingLaw] = {}


def register_bearing_law(law: BearingLaw) -> BearingLaw:
    """Make ``law.name`` a bearing law of model files (a name already taken is refused)."""
    if law.name in BEARING_LAWS:
        raise ValueError(f"bearing law {law.name!r} is already registered")
    BEARING_LAWS[law.name] = law
    return law


def bearing_law(name: str) -> BearingLaw:
    try:
        return BEARING_LAWS[name]
    except KeyError:
        raise ValueError(f"bearing law {name!r} is not registered (known: {', '.join(BEARING_LAWS)})") from None
