"""A rotor described as data: shafts of sections, couplings, disks, bearings each with its ring and support.

One schema, whatever the source: a model file (:mod:`rotor_core.model.files`), a ROSS ``Rotor.save()`` file
(:mod:`rotor_core.model.ross`), the paper's machine (:func:`rotor_core.model.paper.paper_model`) or Python.
Nodes are numbered along the whole rotor, first shaft first: a shaft of ``n`` elements has ``n + 1`` nodes and
the next shaft's first node follows its last (a coupling joins the two). SI units throughout; every field name
carries its unit.

Nothing physical is added silently: the rotor's damping is what :class:`RotorDamping` states (Rayleigh
coefficients, Rayleigh ratios at stated frequencies, or none), gravity is the stated value, and a bearing's
outer ring, ring and support exist only where the file gives them.

:meth:`RotorModel.check` checks the whole description and raises :class:`ModelFileError` naming the entry and
the field (``bearings[2] ("hanger 3").ring.loss_factor: ...``).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field

from ..errors import ModelError
from ..limits import MAX_SHAFT_ELEMENTS, MAX_SHAFTS


class ModelFileError(ModelError):
    """A model description that cannot be built; the message names the entry and the field."""


@dataclass(frozen=True)
class Material:
    name: str
    youngs_modulus_pa: float
    density_kg_m3: float
    poisson: float  # from the shear modulus where a file gives G: nu = E / (2 G) - 1

    @property
    def shear_modulus_pa(self) -> float:
        return self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson))


@dataclass(frozen=True)
class ShaftSection:
    """A run of ``n_elements`` equal Timoshenko elements; diameters may differ at the two ends (tapered: they
    vary linearly along the section)."""

    length_m: float
    outer_diameter_m: float
    inner_diameter_m: float
    material: Material
    n_elements: int = 1
    outer_diameter_right_m: float | None = None  # None: as the left end
    inner_diameter_right_m: float | None = None
    shear_coefficient: float | None = None  # None: Cowper's formula for the (mean) hollow section
    layers: tuple = ()  # further concentric (outer, inner, material) on the same elements, ROSS's layers
    # rotating (internal) damping of its elements [s]: C_r = rotating_beta_s K_e acting in the frame that spins
    # with the shaft (material hysteresis taken as viscous), see rotor_core/elements/rotating.py
    rotating_beta_s: float = 0.0

    @property
    def diameters_right(self) -> tuple[float, float]:
        o = self.outer_diameter_m if self.outer_diameter_right_m is None else self.outer_diameter_right_m
        i = self.inner_diameter_m if self.inner_diameter_right_m is None else self.inner_diameter_right_m
        return o, i

    @property
    def tapered(self) -> bool:
        return self.diameters_right != (self.outer_diameter_m, self.inner_diameter_m)


@dataclass(frozen=True)
class Shaft:
    name: str
    sections: tuple[ShaftSection, ...]

    @property
    def n_elements(self) -> int:
        return sum(s.n_elements for s in self.sections)

    @property
    def length_m(self) -> float:
        return sum(s.length_m for s in self.sections)


@dataclass(frozen=True)
class Coupling:
    """A flexible coupling from the last node of shaft ``upstream`` to the first node of the shaft after it:
    lateral springs and dampers on the two nodes' relative translation and rotation."""

    name: str
    upstream: str  # the shaft it follows
    lateral_stiffness_n_m: float
    angular_stiffness_nm_rad: float
    lateral_damping_ns_m: float = 0.0
    angular_damping_nms_rad: float = 0.0
    # dampers that spin with the shafts (a bolted or disc coupling's joint friction taken as viscous), on the
    # same relative motion, seen in the rotating frame (rotor_core/elements/rotating.py)
    rotating_lateral_damping_ns_m: float = 0.0
    rotating_angular_damping_nms_rad: float = 0.0


@dataclass(frozen=True)
class Disk:
    name: str
    node: int
    mass_kg: float
    polar_inertia_kgm2: float
    diametral_inertia_kgm2: float


@dataclass(frozen=True)
class BallBearingLaw:
    """Hertzian deep-groove ball bearing with radial clearance and varying compliance (paper eqs. 1-7)."""

    n_balls: int
    clearance_m: float
    contact_stiffness_n_m15: float
    damping_ns_m: float
    b_n: float  # f_vc / f_rot [-]: ball passes per shaft revolution
    cage_angle0_deg: float = 0.0
    kind: str = field(default="ball", init=False)

    def check(self, where: str, station) -> None:
        """Refuse values the law cannot take (``where``: the law's table, e.g. ``bearings[0] ('left').ball``)."""
        if isinstance(self.n_balls, bool) or not isinstance(self.n_balls, int) or not 3 <= self.n_balls <= 40:
            raise ModelFileError(f"{where}.n_balls: must be an integer in 3..40, got {self.n_balls!r}")
        _nonneg(where, "clearance_m", self.clearance_m)
        _positive(where, "contact_stiffness_n_m15", self.contact_stiffness_n_m15)
        _nonneg(where, "damping_ns_m", self.damping_ns_m)
        _positive(where, "b_n", self.b_n)
        _number(where, "cage_angle0_deg", self.cage_angle0_deg)
        if station.outer_ring_mass_kg is None:
            raise ModelFileError(
                f"{where.rsplit('.', 1)[0]}.outer_ring_mass_kg: a ball bearing needs its outer ring as a body (its "
                "contact acts between the shaft node and the outer ring)"
            )


@dataclass(frozen=True)
class LinearBearingLaw:
    """Linear stiffness and damping coefficients [N/m], [N s/m], optionally tabulated against shaft speed
    (``speeds_rad_s``; each coefficient a list of that length, interpolated as ``interpolation`` says)."""

    kxx: tuple
    kxy: tuple
    kyx: tuple
    kyy: tuple
    cxx: tuple
    cxy: tuple
    cyx: tuple
    cyy: tuple
    speeds_rad_s: tuple | None = None
    interpolation: str = "linear"  # "linear" | "pchip"; beyond the table's ends, along its end slopes (as ROSS)
    kind: str = field(default="linear", init=False)

    COEFFICIENTS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")

    @property
    def speed_dependent(self) -> bool:
        return self.speeds_rad_s is not None and len(self.speeds_rad_s) > 1

    def check(self, where: str, station) -> None:
        """Refuse tables the law cannot take (``where``: the law's table)."""
        n = None if self.speeds_rad_s is None else len(self.speeds_rad_s)
        if n is not None:
            if n < 1 or any(_number(where, "speeds_rad_s", w) < 0 for w in self.speeds_rad_s):
                raise ModelFileError(f"{where}.speeds_rad_s: a list of speeds >= 0 rad/s, got {self.speeds_rad_s!r}")
            if any(b2 <= a for a, b2 in zip(self.speeds_rad_s, self.speeds_rad_s[1:])):
                raise ModelFileError(f"{where}.speeds_rad_s: speeds must increase, got {list(self.speeds_rad_s)}")
        for c in self.COEFFICIENTS:
            values = getattr(self, c)
            if len(values) != (n or 1):
                raise ModelFileError(
                    f"{where}.{c}: {len(values)} value(s), but the speed table has {n or 1} (one per speed)"
                )
            for v in values:
                _number(where, c, v)
        if self.interpolation not in ("linear", "pchip"):
            raise ModelFileError(f"{where}.interpolation: 'linear' or 'pchip', got {self.interpolation!r}")


@dataclass(frozen=True)
class RingSpec:
    """A damping ring between a bearing's outer ring and its support: ``law`` names an entry of
    :data:`rotor_core.elements.RING_LAWS`."""

    law: str
    stiffness_n_m: float  # k1, the storage stiffness at reference_hz [N/m]
    loss_factor: float  # eta [-]
    reference_hz: float = 100.0
    rigid_stiffness_n_m: float = 1e9  # the "none" law's direct fit [N/m]

    # the ring factories and checks read RotorParams' names
    @property
    def ring_model(self) -> str:
        return self.law

    @property
    def ring_stiffness(self) -> float:
        return self.stiffness_n_m

    @property
    def ring_reference_hz(self) -> float:
        return self.reference_hz

    @property
    def rigid_mount_stiffness(self) -> float:
        return self.rigid_stiffness_n_m


@dataclass(frozen=True)
class SupportSpec:
    """A support mass on springs and dampers to the (shaken) foundation."""

    mass_kg: float
    stiffness_n_m: tuple[float, float]  # (x, y)
    damping_ns_m: tuple[float, float]


@dataclass(frozen=True)
class BearingStation:
    """A bearing at a shaft node, with its rings and support. The chain runs shaft node -> bearing law ->
    outer ring (if any) -> ring (if any) -> support (if any) -> foundation; a missing link in the chain is a
    rigid joint only where stated: a ring needs an outer ring and a support on its two sides."""

    name: str
    node: int
    law: BallBearingLaw | LinearBearingLaw
    inner_ring_mass_kg: float = 0.0  # on the shaft node
    outer_ring_mass_kg: float | None = None  # None: no outer-ring body (the law acts on the next body down)
    ring: RingSpec | None = None
    support: SupportSpec | None = None

    @property
    def key(self) -> str:
        """Its name as it stands in DOF names (``outer_ring_<key>.x``): letters, digits and '_'."""
        return "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in self.name)


@dataclass(frozen=True)
class Unbalance:
    node: int
    amount_kgm: float
    phase_deg: float = 0.0


@dataclass(frozen=True)
class RotorDamping:
    """The rotor's own damping, as stated: ``C = alpha M_r + beta K_r`` on the rotor (shafts, disks,
    couplings, inner rings). ``kind``: "none", "rayleigh" (alpha, beta given) or "rayleigh_ratios" (ratios
    ``xi`` at the two frequencies ``at_hz``, converted to alpha and beta).

    ``frame``: what the mass-proportional part ``alpha M_r`` damps. "foundation" (the default): velocity
    relative to the foundation, so a moving base drags nothing and a base that moves on after a shock leaves no
    offset (Genta, *Dynamics of Rotating Systems*, 2005, sec. 4.9: non-rotating damping acts on motion
    relative to the stator). "inertial": absolute velocity, the paper's eq. (14) as written, kept to
    reproduce it. The stiffness-proportional part acts on the shaft's deformation in both (``K_r`` gives no
    force on a rigid translation)."""

    kind: str = "none"
    alpha_1_s: float = 0.0
    beta_s: float = 0.0
    xi: tuple[float, float] | None = None
    at_hz: tuple[float, float] | None = None
    frame: str = "foundation"


@dataclass(frozen=True)
class Operating:
    """The machine's own operating point, as its file states it (``[operating]``; every entry optional): the
    speed [rpm], the operating band [rpm] (what critical speeds are held clear of), and the foundation's sine
    (frequency [Hz], amplitude [m], direction). What it leaves out is the command's or page's default."""

    speed_rpm: float | None = None
    band_rpm: tuple[float, float] | None = None
    base_frequency_hz: float | None = None
    base_amplitude_m: float | None = None
    base_direction: str | None = None

    def knobs(self) -> dict:
        """The operating-point knobs (RotorParams names) it sets."""
        names = ("speed_rpm", "base_frequency_hz", "base_amplitude_m", "base_direction")
        return {k: getattr(self, k) for k in names if getattr(self, k) is not None}


@dataclass(frozen=True)
class RotorModel:
    name: str
    shafts: tuple[Shaft, ...]
    bearings: tuple[BearingStation, ...]
    disks: tuple[Disk, ...] = ()
    couplings: tuple[Coupling, ...] = ()
    unbalances: tuple[Unbalance, ...] = ()
    damping: RotorDamping = RotorDamping()
    gravity_m_s2: float = 9.81
    operating: Operating = Operating()  # the file's [operating] table (speed, band, foundation sine)
    source: str = ""  # where the description came from (a file path, "built-in", "python")
    notes: str = ""  # the file's stated assumptions

    @property
    def n_elements(self) -> int:
        return sum(s.n_elements for s in self.shafts)

    @property
    def n_nodes(self) -> int:
        return self.n_elements + len(self.shafts)

    def shaft_node_ranges(self) -> list[tuple[int, int]]:
        """(first node, last node) of each shaft."""
        out, first = [], 0
        for s in self.shafts:
            out.append((first, first + s.n_elements))
            first += s.n_elements + 1
        return out

    def named_nodes(self) -> dict[str, int]:
        """Each named station's shaft node: the bearings by their names, ``disk NAME``, ``coupling NAME`` (the
        last node of the shaft it follows), then ``node K`` for every node (what an orbit can be drawn at)."""
        out = {b.name: b.node for b in self.bearings}
        for d in self.disks:
            out.setdefault(f"disk {d.name}", d.node)
        ends = {sh.name: last for sh, (_, last) in zip(self.shafts, self.shaft_node_ranges())}
        for c in self.couplings:
            out.setdefault(c.name if c.name.startswith("coupling") else f"coupling {c.name}", ends[c.upstream])
        for k in range(self.n_nodes):
            out.setdefault(f"node {k}", k)
        return out

    def digest(self) -> str:
        """A short hash of the description (what results cite beside the name): the same machine gives the same
        digest whichever file or path it came from."""
        described = asdict(self)
        described.pop("source")  # where it was read from is not what it is
        described.pop("operating")  # nor where it runs: the machine at another duty point is the same machine
        text = json.dumps(described, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    # ------------------------------------------------------------------ checks, naming the entry and field
    def check(self) -> RotorModel:
        if not self.shafts:
            raise ModelFileError("shafts: a model needs at least one shaft")
        names = [s.name for s in self.shafts]
        if len(set(names)) != len(names):
            raise ModelFileError(f"shafts: two shafts share a name ({names})")
        if len(self.shafts) > MAX_SHAFTS:
            raise ModelFileError(f"shafts: {len(self.shafts)} shafts, above the {MAX_SHAFTS} the solvers take")
        if self.n_elements > MAX_SHAFT_ELEMENTS:
            raise ModelFileError(
                f"shafts: {self.n_elements} shaft elements in all, above the {MAX_SHAFT_ELEMENTS} the solvers take"
            )
        for i, s in enumerate(self.shafts):
            where = f"shafts[{i}] ({s.name!r})"
            if not s.sections:
                raise ModelFileError(f"{where}.sections: a shaft needs at least one section")
            for j, sec in enumerate(s.sections):
                check_section(f"{where}.sections[{j}]", sec)
        n_nodes = self.n_nodes
        for i, c in enumerate(self.couplings):
            where = f"couplings[{i}] ({c.name!r})"
            if c.upstream not in names[:-1]:
                raise ModelFileError(
                    f"{where}.upstream: {c.upstream!r} is not a shaft followed by another (shafts: {names})"
                )
            for f in (
                "lateral_stiffness_n_m",
                "angular_stiffness_nm_rad",
                "lateral_damping_ns_m",
                "angular_damping_nms_rad",
                "rotating_lateral_damping_ns_m",
                "rotating_angular_damping_nms_rad",
            ):
                _nonneg(where, f, getattr(c, f))
        joined = {c.upstream for c in self.couplings}
        if len(joined) != len(self.couplings):
            raise ModelFileError("couplings: two couplings follow the same shaft")
        for name in names[:-1]:
            if name not in joined:
                raise ModelFileError(
                    f"shafts: {name!r} is followed by another shaft but no coupling joins them (add a coupling "
                    "with upstream = that name)"
                )
        for i, d in enumerate(self.disks):
            where = f"disks[{i}] ({d.name!r})"
            _node(where, d.node, n_nodes)
            _positive(where, "mass_kg", d.mass_kg)
            _nonneg(where, "polar_inertia_kgm2", d.polar_inertia_kgm2)
            _nonneg(where, "diametral_inertia_kgm2", d.diametral_inertia_kgm2)
        if not self.bearings:
            raise ModelFileError("bearings: a model needs at least one bearing (a free rotor is not supported)")
        bnames = [b.name for b in self.bearings]
        if len(set(bnames)) != len(bnames):
            raise ModelFileError(f"bearings: two bearings share a name ({bnames})")
        bkeys = [b.key for b in self.bearings]
        if len(set(bkeys)) != len(bkeys):
            twins = sorted({n for n, k in zip(bnames, bkeys) if bkeys.count(k) > 1})
            raise ModelFileError(
                f"bearings: {twins} differ only in characters other than letters, digits and '_' (their DOFs would "
                "share names); rename one"
            )
        for i, b in enumerate(self.bearings):
            _check_station(f"bearings[{i}] ({b.name!r})", b, n_nodes)
        if len(self.unbalances) > 1:
            raise ModelFileError(
                "unbalance: one unbalance per model for now (the solvers carry one unbalance force); "
                f"got {len(self.unbalances)}"
            )
        for i, u in enumerate(self.unbalances):
            where = f"unbalance[{i}]"
            _node(where, u.node, n_nodes)
            _nonneg(where, "amount_kgm", u.amount_kgm)
            if u.phase_deg != 0.0:
                raise ModelFileError(f"{where}.phase_deg: one unbalance carries no phase (it sets the time origin)")
        _check_damping(self.damping)
        if not (math.isfinite(self.gravity_m_s2) and 0.0 <= self.gravity_m_s2 <= 100.0):
            raise ModelFileError(f"gravity_m_s2: {self.gravity_m_s2!r} is outside [0, 100]")
        return self


#: magnitudes no rotor has, refused by field name (the unit is the name's): a value past one is a typing error
#: (a modulus of 1e308 gave 0 Hz modes; a support of 1e300 kg ran into NaN), not a machine. Generous on purpose:
#: the densest material (osmium) is 22,590 kg/m^3; the stiffest (diamond) 1.2e12 Pa, but a shaft made 1000x
#: steel stands in for a rigid one (tests/test_models.py), so moduli go to 1e16 Pa.
# Values a rotor can have but rarely does in the unit its key names (a unit slip, e.g. mm typed as m): warned
# about, not refused. (low, high) per key, the section's or material's.
PLAUSIBLE = {
    "outer_diameter_m": (1e-3, 2.0),
    "length_m": (1e-3, 20.0),
    "density_kg_m3": (500.0, 2e4),
    "youngs_modulus_pa": (1e8, 1e12),
}


def implausible_values(model: RotorModel) -> list[str]:
    """One sentence per shaft section or material value outside :data:`PLAUSIBLE` (a likely unit slip)."""
    out = []
    seen = set()
    for sh in model.shafts:
        for j, sec in enumerate(sh.sections):
            for key in ("outer_diameter_m", "length_m"):
                lo, hi = PLAUSIBLE[key]
                v = getattr(sec, key)
                if not lo <= v <= hi:
                    out.append(f"shaft {sh.name!r} section {j}: {key} = {v:g} is outside {lo:g}-{hi:g} (a unit slip?)")
            mat = sec.material
            if mat.name in seen:
                continue
            seen.add(mat.name)
            for key in ("density_kg_m3", "youngs_modulus_pa"):
                lo, hi = PLAUSIBLE[key]
                v = getattr(mat, key)
                if not lo <= v <= hi:
                    out.append(f"material {mat.name!r}: {key} = {v:g} is outside {lo:g}-{hi:g} (a unit slip?)")
    return out


MAGNITUDE_LIMITS = {
    "youngs_modulus_pa": 1e16,
    "shear_modulus_pa": 1e16,
    "density_kg_m3": 3e4,
    "mass_kg": 1e6,
    "inner_ring_mass_kg": 1e6,
    "outer_ring_mass_kg": 1e6,
    "polar_inertia_kgm2": 1e6,
    "diametral_inertia_kgm2": 1e6,
    "length_m": 1e3,
    "outer_diameter_m": 1e2,
    "inner_diameter_m": 1e2,
    "outer_diameter_right_m": 1e2,
    "inner_diameter_right_m": 1e2,
    "clearance_m": 0.1,
    "stiffness_n_m": 1e15,
    "rigid_stiffness_n_m": 1e15,
    "lateral_stiffness_n_m": 1e15,
    "angular_stiffness_nm_rad": 1e15,
    "contact_stiffness_n_m15": 1e15,
    "damping_ns_m": 1e12,
    "lateral_damping_ns_m": 1e12,
    "angular_damping_nms_rad": 1e12,
    "rotating_lateral_damping_ns_m": 1e12,
    "rotating_angular_damping_nms_rad": 1e12,
    "rotating_beta_s": 1.0,
    "amount_kgm": 1e3,
    "reference_hz": 1e5,
    "at_hz": 1e5,
}


def _number(where: str, name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}.{name}: expected a finite number, got {str(value)[:40]!r}")
    limit = MAGNITUDE_LIMITS.get(name)
    if limit is not None and abs(value) > limit:
        raise ModelFileError(
            f"{where}.{name}: {value:.4g} is beyond {limit:.0e}, the largest this tool takes (no rotor has it: a "
            "unit or typing error?)"
        )
    return float(value)


def _positive(where: str, name: str, value) -> None:
    if _number(where, name, value) <= 0.0:
        raise ModelFileError(f"{where}.{name}: must be positive, got {value!r}")


def _nonneg(where: str, name: str, value) -> None:
    if _number(where, name, value) < 0.0:
        raise ModelFileError(f"{where}.{name}: must not be negative, got {value!r}")


def _node(where: str, node, n_nodes: int) -> None:
    if isinstance(node, bool) or not isinstance(node, int) or not 0 <= node < n_nodes:
        raise ModelFileError(f"{where}.node: must be a shaft node in 0..{n_nodes - 1}, got {node!r}")


def _check_material(where: str, m: Material) -> None:
    _positive(where, "youngs_modulus_pa", m.youngs_modulus_pa)
    _positive(where, "density_kg_m3", m.density_kg_m3)
    if not -1.0 < _number(where, "poisson", m.poisson) < 0.5:
        raise ModelFileError(f"{where}.poisson: must lie in (-1, 0.5), got {m.poisson!r}")


def check_section(where: str, s: ShaftSection) -> None:
    _positive(where, "length_m", s.length_m)
    if isinstance(s.n_elements, bool) or not isinstance(s.n_elements, int) or not 1 <= s.n_elements <= 500:
        raise ModelFileError(f"{where}.n_elements: must be an integer in 1..500, got {s.n_elements!r}")
    o_r, i_r = s.diameters_right
    for name, o, i in (("", s.outer_diameter_m, s.inner_diameter_m), ("_right", o_r, i_r)):
        _positive(where, f"outer_diameter{name}_m", o)
        _nonneg(where, f"inner_diameter{name}_m", i)
        if i >= o:
            raise ModelFileError(f"{where}.inner_diameter{name}_m: {i!r} must be below the outer diameter ({o!r})")
    _check_material(f"{where}.material", s.material)
    if s.shear_coefficient is not None and not 0.0 < _number(where, "shear_coefficient", s.shear_coefficient) <= 1:
        raise ModelFileError(f"{where}.shear_coefficient: must lie in (0, 1], got {s.shear_coefficient!r}")
    _nonneg(where, "rotating_beta_s", s.rotating_beta_s)
    for k, (o, i, mat) in enumerate(s.layers):
        _positive(f"{where}.layers[{k}]", "outer_diameter_m", o)
        _nonneg(f"{where}.layers[{k}]", "inner_diameter_m", i)
        _check_material(f"{where}.layers[{k}].material", mat)


def _check_station(where: str, b: BearingStation, n_nodes: int) -> None:
    _node(where, b.node, n_nodes)
    _nonneg(where, "inner_ring_mass_kg", b.inner_ring_mass_kg)
    if b.outer_ring_mass_kg is not None:
        _positive(where, "outer_ring_mass_kg", b.outer_ring_mass_kg)
    from ..elements.bearing_laws import BEARING_LAWS, bearing_law

    bearing_law("ball")  # the package's own laws registered
    if b.law.kind not in BEARING_LAWS:
        raise ModelFileError(
            f"{where}: bearing law {b.law.kind!r} is not registered (known: {', '.join(BEARING_LAWS)})"
        )
    b.law.check(f"{where}.{b.law.kind}", b)
    if b.ring is not None:
        rw = f"{where}.ring"
        if b.outer_ring_mass_kg is None or b.support is None:
            raise ModelFileError(f"{rw}: a ring acts between an outer ring and a support; give both")
        from ..elements.ring_laws import RING_LAWS

        if b.ring.law not in RING_LAWS:
            raise ModelFileError(f"{rw}.law: {b.ring.law!r} is not a ring law (known: {', '.join(RING_LAWS)})")
        _positive(rw, "stiffness_n_m", b.ring.stiffness_n_m)
        _nonneg(rw, "loss_factor", b.ring.loss_factor)
        _positive(rw, "reference_hz", b.ring.reference_hz)
        _positive(rw, "rigid_stiffness_n_m", b.ring.rigid_stiffness_n_m)
        check = RING_LAWS[b.ring.law].check
        if check is not None:
            try:
                check(b.ring)
            except ValueError as e:
                raise ModelFileError(f"{rw}: {e}") from None
    elif b.outer_ring_mass_kg is not None:
        raise ModelFileError(
            f"{where}.ring: an outer ring with no ring below it (it would float, or sit on its support with nothing "
            "between); give the ring and the support (ring law 'none' with rigid_stiffness_n_m for a stiff mount)"
        )
    if b.support is not None:
        sw = f"{where}.support"
        _positive(sw, "mass_kg", b.support.mass_kg)
        for name in ("stiffness_n_m", "damping_ns_m"):
            v = getattr(b.support, name)
            if len(v) != 2:
                raise ModelFileError(f"{sw}.{name}: two values (x, y), got {v!r}")
            for x in v:
                _nonneg(sw, name, x)
        if sum(b.support.stiffness_n_m) == 0.0:
            raise ModelFileError(f"{sw}.stiffness_n_m: a support needs a spring to the foundation")


DAMPING_FRAMES = ("foundation", "inertial")


def _check_damping(d: RotorDamping) -> None:
    where = "damping"
    if d.frame not in DAMPING_FRAMES:
        raise ModelFileError(f"{where}.frame: 'foundation' or 'inertial', got {d.frame!r}")
    if d.kind == "none":
        return
    if d.kind == "rayleigh":
        _nonneg(where, "alpha_1_s", d.alpha_1_s)
        _nonneg(where, "beta_s", d.beta_s)
        return
    if d.kind == "rayleigh_ratios":
        if d.xi is None or d.at_hz is None or len(d.xi) != 2 or len(d.at_hz) != 2:
            raise ModelFileError(f"{where}: rayleigh_ratios needs xi = [xi1, xi2] and at_hz = [f1, f2]")
        for x in d.xi:
            _nonneg(where, "xi", x)
        for f in d.at_hz:
            _positive(where, "at_hz", f)
        if not d.at_hz[0] < d.at_hz[1]:
            raise ModelFileError(f"{where}.at_hz: f1 must be below f2, got {list(d.at_hz)}")
        return
    raise ModelFileError(f"{where}.kind: 'none', 'rayleigh' or 'rayleigh_ratios', got {d.kind!r}")
