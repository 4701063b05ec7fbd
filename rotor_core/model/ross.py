"""ROSS rotors, read from the TOML file ``Rotor.save()`` writes, without ROSS installed.

What is read (ROSS 3.x's format: one table per element, ``"<Class>_<tag>"``, a shaft element's material in
``"<Class>_<tag>".material``):

* ``ShaftElement``: length, left and right inner and outer diameters (tapered), material (E, rho, and G_s or
  Poisson), the node ``n``; elements sharing a node are concentric layers; Cowper's or Hutchinson's shear
  coefficient as ``shear_method_calc`` says (of the mid-length section, as ROSS computes it);
* ``DiskElement``: mass, diametral and polar inertia at a node;
* ``BearingElement`` and ``SealElement``: kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy, constant or tabulated against
  ``speed`` [rad/s], with their ``interpolation`` ("pchip" or "linear"; beyond the table, along its end
  slopes, as ROSS);
* ``[parameters]``: ROSS's global proportional damping ``alpha``, ``beta`` (on the shafts and disks, as ROSS).

ROSS's elements have six DOFs a node; this model has the four lateral ones (x, y and the two bending
rotations), so the axial and torsional coefficients (kzz, czz) are not read: compare the lateral modes.
Anything this reader would have to guess at is refused, naming the entry: bearings linked to another node
(``n_link``), bearing mass coefficients, coefficient tables against whirl ``frequency``, shaft elements with
axial force or torque, without shear or rotary inertia, per-element damping, modal damping ratios, and element
classes other than those above.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

from .schema import (
    BearingStation,
    Disk,
    LinearBearingLaw,
    Material,
    ModelFileError,
    RotorDamping,
    RotorModel,
    Shaft,
    ShaftSection,
)

_BEARING_CLASSES = ("BearingElement", "SealElement")
_COEFFS = LinearBearingLaw.COEFFICIENTS


def is_ross_file(data: dict) -> bool:
    return "ross_version" in data or any(k.startswith("ShaftElement_") for k in data)


def read_ross(path: str | Path) -> RotorModel:
    path = Path(path)
    with open(path, "rb") as f:
        try:
            data = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ModelFileError(f"{path.name}: not valid TOML ({e})") from None
    return ross_model(data, name=path.stem, source=str(path))


def _num(where: str, data: dict, key: str, default=None) -> float:
    v = data.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ModelFileError(f"{where}.{key}: expected a finite number, got {v!r}")
    return float(v)


def _material(where: str, data: dict) -> Material:
    m = data.get("material")
    if not isinstance(m, dict):
        raise ModelFileError(f"{where}.material: missing (ROSS writes it as the table [{where!r}.material])")
    mw = f"{where}.material"
    E, rho = _num(mw, m, "E"), _num(mw, m, "rho")
    if "Poisson" in m:
        nu = _num(mw, m, "Poisson")
    elif "G_s" in m:
        G = _num(mw, m, "G_s")
        if G <= 0:
            raise ModelFileError(f"{mw}.G_s: must be positive, got {G!r}")
        nu = E / (2.0 * G) - 1.0
    else:
        raise ModelFileError(f"{mw}: needs G_s or Poisson")
    return Material(str(m.get("name", "")), E, rho, nu)


def _hutchinson(inner_d: float, outer_d: float, nu: float) -> float:
    """Hutchinson's (2001) shear coefficient of a hollow circular section, as ROSS writes it."""
    r2 = (inner_d / outer_d) ** 2
    r12 = (1 + r2) ** 2
    return 6 * r12 * (1 + nu) / (r12 * (7 + 12 * nu + 4 * nu**2) + 4 * r2 * (5 + 6 * nu + 2 * nu**2))


def _shaft_element(where: str, d: dict) -> tuple[int, tuple]:
    for key in ("axial_force", "torque"):
        if d.get(key, 0) not in (0, 0.0):
            raise ModelFileError(f"{where}.{key}: {d[key]!r}; axial force and torque are not in this model")
    for key in ("shear_effects", "rotary_inertia", "gyroscopic"):
        if d.get(key, True) is not True:
            raise ModelFileError(f"{where}.{key}: false is not supported (this model's element has all three)")
    if _num(where, d, "alpha", 0.0) or _num(where, d, "beta", 0.0):
        raise ModelFileError(f"{where}: per-element damping (alpha, beta) is not read; give it in [parameters]")
    n = d.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ModelFileError(f"{where}.n: expected the element's left node (an integer >= 0), got {n!r}")
    L = _num(where, d, "L")
    idl, odl = _num(where, d, "idl"), _num(where, d, "odl")
    idr, odr = _num(where, d, "idr", idl), _num(where, d, "odr", odl)
    mat = _material(where, d)
    method = d.get("shear_method_calc", "cowper")
    if method == "cowper":
        kappa = None
    elif method == "hutchinson":
        kappa = _hutchinson((idl + idr) / 2, (odl + odr) / 2, mat.poisson) if odl + odr > 0 else None
    else:
        raise ModelFileError(f"{where}.shear_method_calc: 'cowper' or 'hutchinson', got {method!r}")
    return n, (L, odl, idl, odr, idr, mat, kappa)


def _table(where: str, d: dict, key: str, default) -> tuple:
    v = d.get(key, default)
    values = v if isinstance(v, list) else [v]
    for x in values:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ModelFileError(f"{where}.{key}: expected numbers, got {v!r}")
    return tuple(float(x) for x in values)


def _bearing(where: str, tag: str, d: dict) -> BearingStation:
    if d.get("n_link") is not None:
        raise ModelFileError(f"{where}.n_link: bearings linked to another node are not read yet")
    if d.get("frequency") is not None:
        raise ModelFileError(
            f"{where}.frequency: coefficients tabulated against whirl frequency are not read (only against "
            "speed): a time simulation has no single whirl frequency"
        )
    for key in ("mxx", "mxy", "myx", "myy"):
        if any(_table(where, d, key, 0.0)):
            raise ModelFileError(f"{where}.{key}: bearing mass coefficients are not read yet")
    n = d.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ModelFileError(f"{where}.n: expected the bearing's node (an integer >= 0), got {n!r}")
    kxx, cxx = _table(where, d, "kxx", None), _table(where, d, "cxx", 0.0)
    values = dict(
        kxx=kxx, cxx=cxx, kyy=_table(where, d, "kyy", d.get("kxx")), cyy=_table(where, d, "cyy", d.get("cxx", 0.0))
    )
    for key in ("kxy", "kyx", "cxy", "cyx"):
        values[key] = _table(where, d, key, 0.0)
    speeds = _table(where, d, "speed", None) if d.get("speed") is not None else None
    size = len(speeds) if speeds is not None else 1
    for key in _COEFFS:
        if len(values[key]) == 1 and size > 1:
            values[key] = values[key] * size
    law = LinearBearingLaw(
        **{k: values[k] for k in _COEFFS},
        speeds_rad_s=speeds,
        interpolation=str(d.get("interpolation", "pchip")),
    )
    return BearingStation(tag, n, law)


def ross_model(data: dict, name: str = "ross", source: str = "") -> RotorModel:
    """A :class:`RotorModel` from the parsed TOML of a ROSS ``Rotor.save()`` file (checked)."""
    params = data.get("parameters", {})
    for key in ("default_damping_ratio", "modal_damping_ratio"):
        if params.get(key) not in (None, 0, 0.0):
            raise ModelFileError(f"parameters.{key}: modal damping ratios are not read; state alpha and beta")
    alpha, beta = _num("parameters", params, "alpha", 0.0), _num("parameters", params, "beta", 0.0)
    elements: dict[int, list] = {}
    disks, bearings = [], []
    for key, d in data.items():
        if key in ("parameters", "ross_version") or key.startswith("_"):
            continue
        where = repr(key)
        if not isinstance(d, dict) or "_" not in key:
            raise ModelFileError(f"{where}: not a ROSS element table")
        cls, tag = key.split("_", 1)
        if cls == "ShaftElement":
            n, sec = _shaft_element(where, d)
            elements.setdefault(n, []).append(sec)
        elif cls == "DiskElement":
            n = d.get("n")
            if isinstance(n, bool) or not isinstance(n, int) or n < 0:
                raise ModelFileError(f"{where}.n: expected the disk's node (an integer >= 0), got {n!r}")
            disks.append(Disk(tag, n, _num(where, d, "m"), _num(where, d, "Ip"), _num(where, d, "Id")))
        elif cls in _BEARING_CLASSES:
            bearings.append(_bearing(where, tag, d))
        else:
            raise ModelFileError(
                f"{where}: ROSS element class {cls!r} is not read (read: ShaftElement, DiskElement, "
                f"{', '.join(_BEARING_CLASSES)})"
            )
    if not elements:
        raise ModelFileError(f"{name}: no ShaftElement in the file")
    nodes = sorted(elements)
    if nodes != list(range(len(nodes))):
        missing = sorted(set(range(nodes[-1] + 1)) - set(nodes))
        raise ModelFileError(f"ShaftElement n: the shaft's elements leave nodes {missing} without an element")
    sections = []
    for n in nodes:
        (L, odl, idl, odr, idr, mat, kappa), *layers = elements[n]
        extra = []
        for L2, o2l, i2l, o2r, i2r, mat2, _ in layers:
            if L2 != L:
                raise ModelFileError(f"ShaftElement n = {n}: layers of different lengths ({L} and {L2} m)")
            if (o2l, i2l) != (o2r, i2r):
                raise ModelFileError(f"ShaftElement n = {n}: a tapered layer on a shared node is not read yet")
            extra.append((o2l, i2l, mat2))
        sections.append(ShaftSection(L, odl, idl, mat, 1, odr, idr, shear_coefficient=kappa, layers=tuple(extra)))
    damping = RotorDamping("rayleigh", alpha_1_s=alpha, beta_s=beta) if (alpha or beta) else RotorDamping("none")
    model = RotorModel(
        name=name,
        shafts=(Shaft("shaft", tuple(sections)),),
        bearings=tuple(bearings),
        disks=tuple(disks),
        damping=damping,
        gravity_m_s2=9.81,
        source=source,
        notes=f"read from a ROSS {data.get('ross_version', '?')} file; lateral DOFs only",
    )
    return model.check()
