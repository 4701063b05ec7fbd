"""Model files the tests write: one disk on a uniform shaft, the Jeffcott rotor of the closed forms."""

from __future__ import annotations


def disk_on_shaft(
    *,
    youngs_modulus_pa: float = 2.0e11,
    density_kg_m3: float = 1.0,
    length_m: float = 0.6,
    diameter_m: float = 0.012,
    disk_kg: float = 10.0,
    bearing: str = "rigid = {}",
    section_extra: str = "",
    tail: str = "",
    name: str = "disk on a shaft",
) -> str:
    """A model file: ``disk_kg`` at mid-span (node 3 of 6 elements; no rotary inertia, so a point mass) of a
    uniform solid shaft with ``bearing`` (a bearing law's TOML line) at both ends, no gravity; ``section_extra``
    goes into the shaft section, ``tail`` after everything (damping, unbalance)."""
    return f"""
name = "{name}"
gravity_m_s2 = 0.0
[materials.m]
youngs_modulus_pa = {youngs_modulus_pa!r}
density_kg_m3 = {density_kg_m3!r}
poisson = 0.3
[[shafts]]
name = "s"
[[shafts.sections]]
length_m = {length_m!r}
outer_diameter_m = {diameter_m!r}
material = "m"
n_elements = 6
{section_extra}
[[disks]]
name = "disk"
node = 3
mass_kg = {disk_kg!r}
polar_inertia_kgm2 = 0.0
diametral_inertia_kgm2 = 0.0
[[bearings]]
name = "a"
node = 0
{bearing}
[[bearings]]
name = "b"
node = 6
{bearing}
{tail}
"""
