"""Model files: a rotor described in TOML, read into a :class:`~rotor_core.model.schema.RotorModel`.

The format, every key with its unit (``docs/models.md`` has the whole reference and an example)::

    name = "my rotor"
    notes = "assumptions, stated"          # optional; shown with every result
    gravity_m_s2 = 9.81                   # optional
    extends = "other.toml"                # optional: a ROSS file or a model file this one extends (its shafts),
                                          # relative to this file, or a built-in model's name

    [materials.steel]                     # any name; poisson or shear_modulus_pa
    youngs_modulus_pa = 211e9
    density_kg_m3 = 7810
    poisson = 0.3

    [[shafts]]                            # shafts in order; each after the first follows a coupling
    name = "forward"
    [[shafts.sections]]
    length_m = 1.0
    outer_diameter_m = 0.05               # outer_diameter_right_m, inner_diameter_right_m: tapered
    inner_diameter_m = 0.04
    material = "steel"
    n_elements = 4
    # rotating_beta_s = 1e-5              # optional: rotating (internal) damping C_r = beta_r K_e [s]

    [[couplings]]
    upstream = "forward"                  # joins that shaft's last node to the next shaft's first
    lateral_stiffness_n_m = 1e7
    angular_stiffness_nm_rad = 2e3
    # lateral_damping_ns_m, angular_damping_nms_rad: stationary dampers on the same motion;
    # rotating_lateral_damping_ns_m, rotating_angular_damping_nms_rad: dampers spinning with the shafts

    [[disks]]                             # mass_kg and inertias, or outer_diameter_m, inner_diameter_m,
    shaft = "forward"                     # width_m and material; at a node: node = 4, or shaft + position_m
    position_m = 0.5
    mass_kg = 2.0
    polar_inertia_kgm2 = 0.01
    diametral_inertia_kgm2 = 0.005

    [[bearings]]
    name = "hanger 1"                     # a bearing named as one in the extended file replaces it
    node = 0
    inner_ring_mass_kg = 0.1
    outer_ring_mass_kg = 0.2
    ball = { n_balls = 8, clearance_m = 20e-6, contact_stiffness_n_m15 = 7e9, damping_ns_m = 300, b_n = 3.1 }
    # or linear = { kxx = 1e7, kyy = 1e7, cxx = 100, cyy = 100 }  (lists with speeds_rad_s for a table)
    # (b_n, or inner_race_radius_m + outer_race_radius_m, or ball_diameter_m + pitch_diameter_m)
    # or rigid = {}                       (a 1e12 N/m penalty spring, or rigid = { stiffness_n_m = ... })
    ring = { law = "hysteretic", stiffness_n_m = 2e6, loss_factor = 0.3, reference_hz = 100 }
    support = { mass_kg = 1.0, stiffness_n_m = [1e7, 1e7], damping_ns_m = [200, 200] }

    [damping]                             # the rotor's damping, stated: kind = "none" | "rayleigh" |
    kind = "rayleigh_ratios"              # "rayleigh_ratios" (xi at at_hz)
    xi = [0.01, 0.01]
    at_hz = [50.0, 200.0]
    # frame = "foundation" (default: alpha M damps velocity relative to the foundation) | "inertial" (the paper's)

    [[unbalance]]
    node = 2
    amount_kgm = 1e-5

    [operating]                           # optional: where it runs (the commands' and the page's start)
    speed_rpm = 3000
    band_rpm = [2800, 3200]               # the operating band (criticals' separation margins)
    base_frequency_hz = 60                # the foundation's sine; base_direction = "y" | "x" | "xy"
    base_amplitude_m = 5e-5

Every table is checked for unknown keys (a misspelt key is refused with the closest known one), and the
whole description by :meth:`RotorModel.check`; errors name the entry and the field.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from ..elements.bearing_laws import BEARING_LAWS, bearing_law
from .fields import integer, keys, num, pair
from .schema import (
    BearingStation,
    Coupling,
    Disk,
    Material,
    ModelFileError,
    Operating,
    RingSpec,
    RotorDamping,
    RotorModel,
    Shaft,
    ShaftSection,
    SupportSpec,
    Unbalance,
    check_section,
)

MAX_FILE_BYTES = 2_000_000
MAX_EXTENDS_DEPTH = 4


def read_toml(path: Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"{path}: no such model file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise ModelFileError(f"{path}: larger than {MAX_FILE_BYTES // 1_000_000} MB; not a model file")
    with open(path, "rb") as f:
        return toml_text(f.read(), path.name)


def toml_text(data: bytes, name: str) -> dict:
    """Parsed TOML of a file's bytes; every way a hostile file fails is one :class:`ModelFileError` line."""
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise ModelFileError(f"{name}: not UTF-8 text (byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise ModelFileError(f"{name}: not valid TOML ({str(e)[:120]})") from None
    except RecursionError:
        raise ModelFileError(f"{name}: tables or arrays nested too deep to be a model file") from None
    except ValueError as e:  # e.g. an integer of more than 4300 digits
        raise ModelFileError(f"{name}: a value cannot be read ({str(e)[:80]})") from None


def _materials(data: dict) -> dict[str, Material]:
    out = {}
    table = data.get("materials", {})
    if not isinstance(table, dict):
        raise ModelFileError("materials: expected tables [materials.<name>], got a list or a value")
    for name, t in table.items():
        where = f"materials.{name}"
        keys(
            where,
            t,
            {"youngs_modulus_pa", "density_kg_m3", "poisson", "shear_modulus_pa"},
            {"youngs_modulus_pa", "density_kg_m3"},
        )
        E = num(where, t, "youngs_modulus_pa")
        if ("poisson" in t) == ("shear_modulus_pa" in t):
            raise ModelFileError(f"{where}: give poisson or shear_modulus_pa (one of them)")
        nu = num(where, t, "poisson") if "poisson" in t else E / (2 * num(where, t, "shear_modulus_pa")) - 1
        out[name] = Material(name, E, num(where, t, "density_kg_m3"), nu)
    return out


_SECTION_KEYS = {
    "length_m",
    "outer_diameter_m",
    "inner_diameter_m",
    "outer_diameter_right_m",
    "inner_diameter_right_m",
    "material",
    "n_elements",
    "shear_coefficient",
    "rotating_beta_s",
}


def _shafts(data: dict, materials: dict) -> tuple[Shaft, ...]:
    shafts = data.get("shafts", [])
    if not isinstance(shafts, list):
        raise ModelFileError("shafts: expected [[shafts]] entries")
    out = []
    for i, t in enumerate(shafts):
        where = _entry("shafts", i, t)
        keys(where, t, {"name", "sections"}, {"sections"})
        name = str(t.get("name", f"shaft {i}"))
        sections = []
        if not isinstance(t["sections"], list):
            raise ModelFileError(f"{where}.sections: expected [[shafts.sections]] entries, got {t['sections']!r}")
        for j, st in enumerate(t["sections"]):
            sw = f"{where}.sections[{j}]"
            keys(sw, st, _SECTION_KEYS, {"length_m", "outer_diameter_m", "material"})
            mat = st["material"]
            if mat not in materials:
                raise ModelFileError(
                    f"{sw}.material: {mat!r} is not in [materials] (known: {', '.join(materials) or 'none'})"
                )
            sections.append(
                ShaftSection(
                    num(sw, st, "length_m"),
                    num(sw, st, "outer_diameter_m"),
                    num(sw, st, "inner_diameter_m", 0.0),
                    materials[mat],
                    integer(sw, st, "n_elements", 1),
                    num(sw, st, "outer_diameter_right_m") if "outer_diameter_right_m" in st else None,
                    num(sw, st, "inner_diameter_right_m") if "inner_diameter_right_m" in st else None,
                    num(sw, st, "shear_coefficient") if "shear_coefficient" in st else None,
                    rotating_beta_s=num(sw, st, "rotating_beta_s", 0.0),
                )
            )
            check_section(sw, sections[-1])  # now: the nodes' positions below need sound lengths
        out.append(Shaft(name, tuple(sections)))
    return tuple(out)


def _locate(where: str, t: dict, shafts: tuple[Shaft, ...]) -> int:
    """A node given as ``node`` (numbered along the whole rotor) or as ``shaft`` + ``position_m`` along it."""
    if "node" in t:
        if "shaft" in t or "position_m" in t:
            raise ModelFileError(f"{where}: give node, or shaft and position_m, not both")
        return integer(where, t, "node")
    if "shaft" not in t or "position_m" not in t:
        raise ModelFileError(f"{where}: give node, or shaft and position_m")
    first = 0
    for s in shafts:
        if s.name == t["shaft"]:
            z, node = 0.0, first
            positions = [(0.0, first)]
            for sec in s.sections:
                le = sec.length_m / sec.n_elements
                for k in range(1, sec.n_elements + 1):
                    positions.append((z + k * le, node + k))
                z += sec.length_m
                node += sec.n_elements
            pos = num(where, t, "position_m")
            best = min(positions, key=lambda p: abs(p[0] - pos))
            if abs(best[0] - pos) > 1e-6 * max(s.length_m, 1.0):
                near = ", ".join(f"{p:.6g}" for p, _ in sorted(positions, key=lambda p: abs(p[0] - pos))[:3])
                raise ModelFileError(
                    f"{where}.position_m: {pos:g} m is not a node of shaft {s.name!r} (nearest nodes at {near} m)"
                )
            return best[1]
        first += s.n_elements + 1
    raise ModelFileError(f"{where}.shaft: {t['shaft']!r} is not a shaft (known: {', '.join(s.name for s in shafts)})")


def _entry(kind: str, i: int, t) -> str:
    """How an error names an entry: its index and, where it has one, its name."""
    name = t.get("name") if isinstance(t, dict) else None
    return f"{kind}[{i}]" + (f" ({name!r})" if isinstance(name, str) else "")


def _bearing(i: int, t: dict, shafts) -> BearingStation:
    bearing_law("ball")  # the package's own laws registered
    where = _entry("bearings", i, t)
    keys(
        where,
        t,
        {"name", "node", "shaft", "position_m", "inner_ring_mass_kg", "outer_ring_mass_kg", "ring", "support"}
        | set(BEARING_LAWS),
        {"name"},
    )
    given = [k for k in t if k in BEARING_LAWS]
    if len(given) != 1:
        laws = " or ".join(f"{k} = {{...}}" for k in BEARING_LAWS)
        raise ModelFileError(f"{where}: give its law, one table named after it ({laws})")
    law = BEARING_LAWS[given[0]].read(f"{where}.{given[0]}", t[given[0]])
    ring = None
    if "ring" in t:
        rw = f"{where}.ring"
        r = keys(rw, t["ring"], {"law", "stiffness_n_m", "loss_factor", "reference_hz", "rigid_stiffness_n_m"}, {"law"})
        ring = RingSpec(
            str(r["law"]),
            num(rw, r, "stiffness_n_m", 1.0),
            num(rw, r, "loss_factor", 0.0),
            num(rw, r, "reference_hz", 100.0),
            num(rw, r, "rigid_stiffness_n_m", 1e9),
        )
        if ring.law != "none" and "stiffness_n_m" not in r:
            raise ModelFileError(f"{rw}.stiffness_n_m: missing")
    support = None
    if "support" in t:
        sw = f"{where}.support"
        s = keys(sw, t["support"], {"mass_kg", "stiffness_n_m", "damping_ns_m"}, {"mass_kg", "stiffness_n_m"})
        support = SupportSpec(
            num(sw, s, "mass_kg"),
            pair(sw, s, "stiffness_n_m"),
            pair(sw, s, "damping_ns_m") if "damping_ns_m" in s else (0.0, 0.0),
        )
    return BearingStation(
        str(t["name"]),
        _locate(where, t, shafts),
        law,
        num(where, t, "inner_ring_mass_kg", 0.0),
        num(where, t, "outer_ring_mass_kg") if "outer_ring_mass_kg" in t else None,
        ring,
        support,
    )


_DISK_INERTIA = {"mass_kg", "polar_inertia_kgm2", "diametral_inertia_kgm2"}
_DISK_GEOMETRY = {"outer_diameter_m", "inner_diameter_m", "width_m", "material"}


def _disk_inertia(where: str, t: dict, materials: dict) -> tuple[float, float, float]:
    """(mass [kg], polar and diametral inertia [kg m^2]) of a disk given by them, or by its geometry: a hollow
    cylinder of outer and inner diameter D, d and width w of a listed material, m = rho pi (D^2 - d^2) w / 4,
    I_p = m (D^2 + d^2) / 8, I_d = I_p / 2 + m w^2 / 12 (about its own centre, as ROSS's from_geometry)."""
    by_geometry = [k for k in t if k in _DISK_GEOMETRY]
    by_inertia = [k for k in t if k in _DISK_INERTIA]
    if by_geometry and by_inertia:
        raise ModelFileError(f"{where}: give mass_kg and inertias, or the geometry, not both")
    if not by_geometry:
        if "mass_kg" not in t:
            raise ModelFileError(f"{where}.mass_kg: missing (or give outer_diameter_m, width_m and material)")
        return (
            num(where, t, "mass_kg"),
            num(where, t, "polar_inertia_kgm2", 0.0),
            num(where, t, "diametral_inertia_kgm2", 0.0),
        )
    for k in ("outer_diameter_m", "width_m", "material"):
        if k not in t:
            raise ModelFileError(f"{where}.{k}: missing (a disk by geometry gives outer_diameter_m, width_m, material)")
    mat = str(t["material"])
    if mat not in materials:
        known = ", ".join(materials) or "none"
        raise ModelFileError(f"{where}.material: {mat!r} is not in [materials] (known: {known})")
    D, d, w = num(where, t, "outer_diameter_m"), num(where, t, "inner_diameter_m", 0.0), num(where, t, "width_m")
    if not (D > 0 and w > 0 and 0 <= d < D):
        raise ModelFileError(f"{where}: needs outer_diameter_m > inner_diameter_m >= 0 and width_m > 0")
    mass = materials[mat].density_kg_m3 * np.pi * (D**2 - d**2) * w / 4
    polar = mass * (D**2 + d**2) / 8
    return mass, polar, polar / 2 + mass * w**2 / 12


def _list(data: dict, key: str) -> list:
    v = data.get(key, [])
    if not isinstance(v, list):
        raise ModelFileError(f"{key}: expected [[{key}]] entries")
    return v


_TOP_KEYS = {
    "name",
    "notes",
    "gravity_m_s2",
    "extends",
    "materials",
    "shafts",
    "couplings",
    "disks",
    "bearings",
    "damping",
    "unbalance",
    "operating",
}

#: the bounds an [operating] table's numbers are held to: the operating-point knobs' (params.RotorParams)
MAX_SPEED_RPM, MAX_BASE_HZ, MAX_BASE_M = 60_000.0, 1e4, 0.05


def _operating(data: dict, base: RotorModel | None) -> Operating:
    """The file's [operating] table (a file that extends another keeps the base's unless it gives one)."""
    if "operating" not in data:
        return base.operating if base else Operating()
    t = keys(
        "operating",
        data["operating"],
        {"speed_rpm", "band_rpm", "base_frequency_hz", "base_amplitude_m", "base_direction"},
    )
    speed = num("operating", t, "speed_rpm") if "speed_rpm" in t else None
    if speed is not None and not 0 <= speed <= MAX_SPEED_RPM:
        raise ModelFileError(f"operating.speed_rpm: {speed:g} is outside [0, {MAX_SPEED_RPM:g}] rpm")
    band = tuple(pair("operating", t, "band_rpm")) if "band_rpm" in t else None
    if band is not None and not 0 < band[0] < band[1] <= MAX_SPEED_RPM:
        raise ModelFileError(
            f"operating.band_rpm: [{band[0]:g}, {band[1]:g}] must satisfy 0 < MIN < MAX <= {MAX_SPEED_RPM:g} rpm"
        )
    f_base = num("operating", t, "base_frequency_hz") if "base_frequency_hz" in t else None
    amp = num("operating", t, "base_amplitude_m") if "base_amplitude_m" in t else None
    for key, v, top in (("base_frequency_hz", f_base, MAX_BASE_HZ), ("base_amplitude_m", amp, MAX_BASE_M)):
        if v is not None and not 0 <= v <= top:
            raise ModelFileError(f"operating.{key}: {v:g} is outside [0, {top:g}]")
    direction = t.get("base_direction")
    if direction is not None and direction not in ("x", "y", "xy"):
        raise ModelFileError(f"operating.base_direction: one of 'x', 'y', 'xy', got {str(direction)[:20]!r}")
    return Operating(speed, band, f_base, amp, direction)


def model_from_dict(data: dict, name: str = "model", source: str = "", base: RotorModel | None = None) -> RotorModel:
    """A model from a parsed model file; ``base`` is the model it extends (its shafts, disks and couplings are
    kept and added to; its bearings are replaced by name or added to; the file's damping and unbalance, if
    given, replace the base's)."""
    keys("model file", data, _TOP_KEYS)
    if base is not None and "shafts" in data:
        raise ModelFileError(
            "shafts: a file that extends another keeps its shafts (its bearings, disks and couplings sit on their "
            "nodes); to change the shafts, write the whole model"
        )
    materials = _materials(data)
    shafts = _shafts(data, materials) if "shafts" in data else (base.shafts if base else ())
    couplings = []
    for i, t in enumerate(_list(data, "couplings")):
        where = f"couplings[{i}]"
        keys(
            where,
            t,
            {
                "name",
                "upstream",
                "lateral_stiffness_n_m",
                "angular_stiffness_nm_rad",
                "lateral_damping_ns_m",
                "angular_damping_nms_rad",
                "rotating_lateral_damping_ns_m",
                "rotating_angular_damping_nms_rad",
            },
            {"upstream", "lateral_stiffness_n_m", "angular_stiffness_nm_rad"},
        )
        couplings.append(
            Coupling(
                str(t.get("name", f"coupling {i}")),
                str(t["upstream"]),
                num(where, t, "lateral_stiffness_n_m"),
                num(where, t, "angular_stiffness_nm_rad"),
                num(where, t, "lateral_damping_ns_m", 0.0),
                num(where, t, "angular_damping_nms_rad", 0.0),
                num(where, t, "rotating_lateral_damping_ns_m", 0.0),
                num(where, t, "rotating_angular_damping_nms_rad", 0.0),
            )
        )
    disks = []
    for i, t in enumerate(_list(data, "disks")):
        where = f"disks[{i}]"
        keys(where, t, {"name", "node", "shaft", "position_m"} | _DISK_INERTIA | _DISK_GEOMETRY)
        mass, polar, diametral = _disk_inertia(where, t, materials)
        disks.append(Disk(str(t.get("name", f"disk {i}")), _locate(where, t, shafts), mass, polar, diametral))
    bearings = list(base.bearings) if base else []
    for i, t in enumerate(_list(data, "bearings")):
        station = _bearing(i, t, shafts)
        names = [b.name for b in bearings]
        if base and station.name in [b.name for b in base.bearings]:
            bearings[names.index(station.name)] = station
        else:
            bearings.append(station)
    unbalances = []
    for i, t in enumerate(_list(data, "unbalance")):
        where = f"unbalance[{i}]"
        keys(where, t, {"node", "shaft", "position_m", "amount_kgm", "phase_deg"}, {"amount_kgm"})
        unbalances.append(
            Unbalance(_locate(where, t, shafts), num(where, t, "amount_kgm"), num(where, t, "phase_deg", 0.0))
        )
    if "damping" in data:
        d = keys("damping", data["damping"], {"kind", "alpha_1_s", "beta_s", "xi", "at_hz", "frame"}, {"kind"})
        damping = RotorDamping(
            str(d["kind"]),
            num("damping", d, "alpha_1_s", 0.0),
            num("damping", d, "beta_s", 0.0),
            tuple(pair("damping", d, "xi")) if "xi" in d else None,
            tuple(pair("damping", d, "at_hz")) if "at_hz" in d else None,
            str(d.get("frame", "foundation")),
        )
    else:
        damping = base.damping if base else RotorDamping("none")
    model = RotorModel(
        name=str(data.get("name", name)),
        shafts=shafts,
        bearings=tuple(bearings),
        disks=tuple(base.disks if base else ()) + tuple(disks),
        couplings=tuple(base.couplings if base else ()) + tuple(couplings),
        unbalances=tuple(unbalances) if unbalances or not base else base.unbalances,
        damping=damping,
        gravity_m_s2=num("model file", data, "gravity_m_s2", base.gravity_m_s2 if base else 9.81),
        operating=_operating(data, base),
        source=source,
        notes=" ".join(
            filter(None, [str(data.get("notes", "")), f"Extends {base.name} ({base.notes})." if base else ""])
        ),
    )
    return model.check()


def extended_path(path: Path, extends) -> Path:
    """The file an ``extends`` value in the file ``path`` names: a path relative to that file's folder, or a
    built-in model's name (``extends = "tail-rotor-driveline"``) where no such file is there."""
    from .builtin import FILES

    if not isinstance(extends, str) or not extends:
        raise ModelFileError(f"{path.name}.extends: a file name or a built-in model's name, got {extends!r}")
    target = path.parent / extends
    if extends in FILES and not target.exists():
        return FILES[extends]
    return target.resolve()


def load_model(path: str | Path, _depth: int = 0) -> RotorModel:
    """A model from a file: a model file, or a ROSS ``Rotor.save()`` file (told apart by its keys). Its
    ``source`` is the file's name (a result shared with others names no folder of this machine)."""
    from .ross import is_ross_file, ross_model

    path = Path(path)
    data = read_toml(path)
    if is_ross_file(data):
        return ross_model(data, name=path.stem, source=path.name)
    base = None
    if "extends" in data:
        if _depth >= MAX_EXTENDS_DEPTH:
            raise ModelFileError(f"{path.name}.extends: more than {MAX_EXTENDS_DEPTH} files deep")
        base = load_model(extended_path(path, data["extends"]), _depth + 1)
    return model_from_dict(data, name=path.stem, source=path.name, base=base)


def model_from_bytes(data: bytes, filename: str) -> RotorModel:
    """A model from a file's bytes, checked whole before anything is written (a server's upload): a ROSS file,
    or a model file that extends nothing or a built-in model only (never a file on this machine)."""
    from .builtin import FILES
    from .ross import is_ross_file, ross_model

    name = Path(filename).name or "model.toml"
    parsed = toml_text(data, name)
    if is_ross_file(parsed):
        return ross_model(parsed, name=Path(name).stem, source=name)
    extends = parsed.get("extends")
    if extends is not None and extends not in FILES:
        raise ModelFileError(
            f"{name}: extends = {str(extends)[:80]!r} names a file on this server; an uploaded model may extend "
            f"a built-in model only ({', '.join(FILES)}): upload the whole model"
        )
    base = load_model(FILES[extends]) if extends is not None else None
    return model_from_dict(parsed, name=Path(name).stem, source=name, base=base)
