"""Timoshenko beam finite elements for a spinning hollow shaft.

Node DOFs are ``[x, y, phi, psi]``: translations along X and Y, and rotations about X (phi) and Y (psi), the
paper's ``X_e = [x1 y1 phi1 psi1 x2 y2 phi2 psi2]``. With Z along the shaft and right-handed axes, a positive
psi tilts the section normal towards +X (dx/dz = psi for a slender beam) and a positive phi tilts it towards -Y
(dy/dz = -phi). The element matrices are integrated (Gauss, exact for these polynomials) from the Timoshenko
"interdependent interpolation" shape functions, which reproduce the exact static deflection of a uniform
element; they equal the closed-form matrices of Friswell et al., Dynamics of Rotating Machines, ch. 5.

The gyroscopic matrix follows from the angular momentum of a spinning section with small tilts,
``H = (I_d phi' + I_p Omega psi, I_d psi' - I_p Omega phi, I_p Omega)``, so in ``M q'' + (C + Omega G) q' + K q``
the row of phi carries ``+rho I_p psi'`` and the row of psi ``-rho I_p phi'``: G is skew-symmetric and, for
spin about +Z (X towards Y), forward whirl stiffens with speed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..params import RotorParams

from dataclasses import dataclass

import numpy as np

from .node_dofs import DOFS_PER_NODE, SHAFT_COMPONENTS

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


@dataclass(frozen=True)
class Section:
    """Hollow circular section properties (SI)."""

    area_m2: float
    second_moment_m4: float  # diametral I = pi (r2^4 - r1^4) / 4
    shear_coefficient: float

    @property
    def polar_moment_m4(self) -> float:
        return 2.0 * self.second_moment_m4


def cowper_shear_coefficient(inner_radius_m: float, outer_radius_m: float, poisson: float) -> float:
    """Cowper (1966) shear coefficient of a hollow circular section."""
    m2 = (inner_radius_m / outer_radius_m) ** 2
    return 6.0 * (1 + poisson) * (1 + m2) ** 2 / ((7 + 6 * poisson) * (1 + m2) ** 2 + (20 + 12 * poisson) * m2)


def hollow_section(
    inner_radius_m: float, outer_radius_m: float, poisson: float, shear_coefficient: float | None = None
) -> Section:
    area = np.pi * (outer_radius_m**2 - inner_radius_m**2)
    inertia = np.pi * (outer_radius_m**4 - inner_radius_m**4) / 4.0
    kappa = (
        shear_coefficient
        if shear_coefficient is not None
        else cowper_shear_coefficient(inner_radius_m, outer_radius_m, poisson)
    )
    return Section(area, inertia, kappa)


def _shape_functions(xi: float, length: float, phi_s: float):
    """Planar Timoshenko shape functions at xi in [0, 1] for DOFs (w1, beta1, w2, beta2).

    Returns (N, dN/dz, B, dB/dz): displacement w = N q and section rotation beta = B q, with beta = dw/dz
    when shear is negligible (phi_s -> 0).
    """
    L, p, d = length, phi_s, 1.0 + phi_s
    N = (
        np.array(
            [
                1 - 3 * xi**2 + 2 * xi**3 + p * (1 - xi),
                L * (xi - 2 * xi**2 + xi**3 + p / 2 * (xi - xi**2)),
                3 * xi**2 - 2 * xi**3 + p * xi,
                L * (-(xi**2) + xi**3 - p / 2 * (xi - xi**2)),
            ]
        )
        / d
    )
    dN = np.array(
        [
            -6 * xi + 6 * xi**2 - p,
            L * (1 - 4 * xi + 3 * xi**2 + p / 2 * (1 - 2 * xi)),
            6 * xi - 6 * xi**2 + p,
            L * (-2 * xi + 3 * xi**2 - p / 2 * (1 - 2 * xi)),
        ]
    ) / (d * L)
    B = (
        np.array(
            [
                6 * (xi**2 - xi) / L,
                1 - 4 * xi + 3 * xi**2 + p * (1 - xi),
                6 * (xi - xi**2) / L,
                -2 * xi + 3 * xi**2 + p * xi,
            ]
        )
        / d
    )
    dB = np.array([6 * (2 * xi - 1) / L, -4 + 6 * xi - p, 6 * (1 - 2 * xi) / L, -2 + 6 * xi + p]) / (d * L)
    return N, dN, B, dB


# Element DOFs [x1 y1 phi1 psi1 x2 y2 phi2 psi2]; XZ plane uses (x, psi), YZ plane uses (y, -phi).
_XZ = np.array([0, 3, 4, 7])
_YZ = np.array([1, 2, 5, 6])
_YZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


def _embed(vec4: np.ndarray, plane: str) -> np.ndarray:
    out = np.zeros(8)
    if plane == "xz":
        out[_XZ] = vec4
    else:
        out[_YZ] = vec4 * _YZ_SIGN
    return out


@dataclass(frozen=True)
class ElementMatrices:
    mass: np.ndarray  # translational + rotary inertia, 8x8 [kg, kg m^2]
    stiffness: np.ndarray  # bending + shear, 8x8 [N/m ...]
    gyroscopic: np.ndarray  # skew, 8x8; multiplied by the spin speed Omega [rad/s]
    gravity: np.ndarray  # consistent load per unit g along -Y, 8 [N per (m/s^2)]


def element_matrices(
    length: float, section: Section, youngs_modulus: float, poisson: float, density: float
) -> ElementMatrices:
    shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson))
    EI = youngs_modulus * section.second_moment_m4
    kGA = section.shear_coefficient * shear_modulus * section.area_m2
    phi_s = 12.0 * EI / (kGA * length**2)
    props = (density * section.area_m2, density * section.second_moment_m4, density * section.polar_moment_m4, EI, kGA)
    return _integrated(length, phi_s, lambda xi: props)


def _integrated(length: float, phi_s: float, properties) -> ElementMatrices:
    """The element's matrices by Gauss quadrature of the shape functions, with the section's properties
    ``properties(xi) = (rho A, rho I_d, rho I_p, E I, kappa G A)`` at each point xi in [0, 1]."""
    M = np.zeros((8, 8))
    K = np.zeros((8, 8))
    G = np.zeros((8, 8))
    q = np.zeros(8)
    for gx, gw in zip(_GAUSS_X, _GAUSS_W):
        xi = 0.5 * (gx + 1.0)
        w = 0.5 * gw * length
        rhoA, rhoId, rhoIp, EI, kGA = properties(xi)
        N, dN, B, dB = _shape_functions(xi, length, phi_s)
        ax, ay = _embed(N, "xz"), _embed(N, "yz")  # x(z), y(z)
        dax, day = _embed(dN, "xz"), _embed(dN, "yz")
        a_psi = _embed(B, "xz")  # psi(z) = beta_xz
        a_phi = -_embed(B, "yz")  # phi(z) = -beta_yz
        da_psi, da_phi = _embed(dB, "xz"), -_embed(dB, "yz")
        M += w * (
            rhoA * (np.outer(ax, ax) + np.outer(ay, ay)) + rhoId * (np.outer(a_phi, a_phi) + np.outer(a_psi, a_psi))
        )
        shear_x = dax - a_psi  # gamma_xz = x' - psi
        shear_y = day + a_phi  # gamma_yz = y' - beta_yz = y' + phi
        K += w * (
            EI * (np.outer(da_psi, da_psi) + np.outer(da_phi, da_phi))
            + kGA * (np.outer(shear_x, shear_x) + np.outer(shear_y, shear_y))
        )
        G += w * rhoIp * (np.outer(a_phi, a_psi) - np.outer(a_psi, a_phi))
        q += w * (-rhoA) * ay
    return ElementMatrices(M, K, G, q)


@dataclass(frozen=True)
class ShaftMatrices:
    """Assembled shaft matrices on the shaft's own DOFs, node j at 4 j + [x, y, phi, psi]."""

    mass: np.ndarray
    stiffness: np.ndarray
    gyroscopic: np.ndarray
    gravity: np.ndarray  # load per unit g [N/(m/s^2)]; multiply by g
    node_z_m: np.ndarray
    section: Section
    mass_kg: float
    rotating_damping: np.ndarray | None = None  # C_r of sections with rotating_beta_s (rotating.py), else None

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]


def assemble_shaft(
    length_m: float,
    n_elements: int,
    inner_radius_m: float,
    outer_radius_m: float,
    youngs_modulus_pa: float,
    poisson: float,
    density_kg_m3: float,
    shear_coefficient: float | None = None,
) -> ShaftMatrices:
    """Uniform hollow shaft of n_elements equal Timoshenko elements."""
    section = hollow_section(inner_radius_m, outer_radius_m, poisson, shear_coefficient)
    le = length_m / n_elements
    e = element_matrices(le, section, youngs_modulus_pa, poisson, density_kg_m3)
    n = DOFS_PER_NODE * (n_elements + 1)
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    G = np.zeros((n, n))
    q = np.zeros(n)
    for k in range(n_elements):
        s = slice(4 * k, 4 * k + 8)
        M[s, s] += e.mass
        K[s, s] += e.stiffness
        G[s, s] += e.gyroscopic
        q[s] += e.gravity
    return ShaftMatrices(
        M, K, G, q, np.linspace(0.0, length_m, n_elements + 1), section, density_kg_m3 * section.area_m2 * length_m
    )


def tapered_element_matrices(
    length: float,
    left: tuple[float, float],
    right: tuple[float, float],
    youngs_modulus: float,
    poisson: float,
    density: float,
    shear_coefficient: float | None = None,
) -> ElementMatrices:
    """A Timoshenko element whose outer and inner diameters ``(outer, inner)`` [m] vary linearly from ``left``
    to ``right``: area and second moment (in the inertia, bending and shear terms) are integrated along it
    (Gauss, six points, exact for these polynomials); the shape functions' shear parameter and the shear
    coefficient are the mid-length section's. This is ROSS's tapered element (its closed form, measured equal to
    round-off); a uniform element gives :func:`element_matrices` to round-off."""
    shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson))
    (ol, il), (orr, ir) = left, right
    mid = hollow_section(0.25 * (il + ir), 0.25 * (ol + orr), poisson, shear_coefficient)
    kappa_G = mid.shear_coefficient * shear_modulus
    phi_s = 12.0 * youngs_modulus * mid.second_moment_m4 / (kappa_G * mid.area_m2 * length**2)

    def properties(xi):
        ro, ri = 0.5 * (ol + xi * (orr - ol)), 0.5 * (il + xi * (ir - il))
        area, inertia = np.pi * (ro**2 - ri**2), np.pi * (ro**4 - ri**4) / 4.0
        return density * area, density * inertia, 2 * density * inertia, youngs_modulus * inertia, kappa_G * area

    return _integrated(length, phi_s, properties)


def section_element_matrices(sec, length: float, z0: float) -> ElementMatrices:
    """The matrices of one element of a model's :class:`~rotor_core.model.schema.ShaftSection` starting ``z0``
    [m] into it, every layer summed (ROSS's layers: concentric tubes on the same nodes)."""
    o_r, i_r = sec.diameters_right
    frac0, frac1 = z0 / sec.length_m, (z0 + length) / sec.length_m
    left = (
        sec.outer_diameter_m + frac0 * (o_r - sec.outer_diameter_m),
        sec.inner_diameter_m + frac0 * (i_r - sec.inner_diameter_m),
    )
    right = (
        sec.outer_diameter_m + frac1 * (o_r - sec.outer_diameter_m),
        sec.inner_diameter_m + frac1 * (i_r - sec.inner_diameter_m),
    )
    layers = [(left, right, sec.material, sec.shear_coefficient)]
    layers += [((o, i), (o, i), mat, None) for o, i, mat in sec.layers]
    parts = []
    for lft, rgt, mat, kappa in layers:
        if lft == rgt:
            section = hollow_section(lft[1] / 2, lft[0] / 2, mat.poisson, kappa)
            parts.append(element_matrices(length, section, mat.youngs_modulus_pa, mat.poisson, mat.density_kg_m3))
        else:
            parts.append(
                tapered_element_matrices(length, lft, rgt, mat.youngs_modulus_pa, mat.poisson, mat.density_kg_m3, kappa)
            )
    if len(parts) == 1:
        return parts[0]
    return ElementMatrices(*(sum(getattr(e, f) for e in parts) for f in ("mass", "stiffness", "gyroscopic", "gravity")))


def assemble_line(model) -> ShaftMatrices:
    """The shafts of a :class:`~rotor_core.model.schema.RotorModel`, nodes numbered along the whole rotor (the
    next shaft's first node follows the last; nothing joins them here: couplings are their own element)."""
    n = DOFS_PER_NODE * model.n_nodes
    M, K, G, q = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    rotating = any(sec.rotating_beta_s > 0.0 for shaft in model.shafts for sec in shaft.sections)
    C_r = np.zeros((n, n)) if rotating else None
    z, node, mass = [0.0], 0, 0.0
    for i_shaft, shaft in enumerate(model.shafts):
        if i_shaft > 0:
            z.append(z[-1])  # the next shaft starts where the last ended (a coupling has no length here)
            node += 1
        for sec in shaft.sections:
            le = sec.length_m / sec.n_elements
            same = None if sec.tapered else section_element_matrices(sec, le, 0.0)  # a uniform run: one element
            for k in range(sec.n_elements):
                e = same or section_element_matrices(sec, le, k * le)
                s = slice(4 * node, 4 * node + 8)
                M[s, s] += e.mass
                K[s, s] += e.stiffness
                G[s, s] += e.gyroscopic
                q[s] += e.gravity
                if C_r is not None and sec.rotating_beta_s > 0.0:
                    C_r[s, s] += sec.rotating_beta_s * e.stiffness
                mass -= float(e.gravity[1] + e.gravity[5])  # the element's weight per unit g is its mass
                node += 1
                z.append(z[-1] + le)
    first = model.shafts[0].sections[0]
    section = hollow_section(first.inner_diameter_m / 2, first.outer_diameter_m / 2, first.material.poisson)
    return ShaftMatrices(M, K, G, q, np.array(z), section, mass, C_r)


def shaft_from_params(p: RotorParams) -> ShaftMatrices:
    return assemble_shaft(
        p.length_m,
        p.n_elements,
        p.inner_radius_m,
        p.outer_radius_m,
        p.youngs_modulus_pa,
        p.poisson,
        p.density_kg_m3,
        p.shear_coefficient,
    )


def node_name(node: int) -> str:
    """The body name of shaft node ``node`` (its DOFs are ``shaft[j].x``, ``.y``, ``.phi``, ``.psi``)."""
    return f"shaft[{node}]"


def params_rayleigh(p) -> dict:
    """The paper's machine's Rayleigh coefficients: xi1, xi2 at the tube's first two pinned-pinned bending
    frequencies (alpha [1/s], beta [s], f1_hz, f2_hz), from the section alone (no matrices assembled)."""
    section = hollow_section(p.inner_radius_m, p.outer_radius_m, p.poisson, p.shear_coefficient)
    props = (p.length_m, section, p.youngs_modulus_pa, p.poisson, p.density_kg_m3)
    w1 = 2 * np.pi * simply_supported_timoshenko_hz(1, *props)
    w2 = 2 * np.pi * simply_supported_timoshenko_hz(2, *props)
    a, b = rayleigh_coefficients(p.rayleigh_xi1, p.rayleigh_xi2, w1, w2)
    return dict(alpha=a, beta=b, f1_hz=w1 / 2 / np.pi, f2_hz=w2 / 2 / np.pi)


def rayleigh_coefficients(xi1: float, xi2: float, w1: float, w2: float) -> tuple[float, float]:
    """Mass and stiffness coefficients (a, b) of C = a M + b K (paper, after eq. 8) from damping ratios xi1,
    xi2 at circular frequencies w1, w2 [rad/s]."""
    a = 2 * w1 * w2 * (xi1 * w2 - xi2 * w1) / (w2**2 - w1**2)
    b = 2 * (xi2 * w2 - xi1 * w1) / (w2**2 - w1**2)
    return a, b


@dataclass
class Shaft:
    """The rotor as an element: the Timoshenko shafts, the bearings' inner rings on their nodes, disks,
    couplings and the rotor's Rayleigh damping ``C = a M_r + b K_r`` (M_r and K_r of all of these).

    For the paper's machine (:meth:`from_params`) Rayleigh takes xi1, xi2 at the shaft's first two
    pinned-pinned bending frequencies: a property of the rotor alone, defined whatever the nonlinear bearings do
    (the paper does not say which frequencies it used). A model file states its own (:meth:`from_model`).
    """

    matrices: ShaftMatrices
    point_masses_kg: dict  # node -> mass on its x and y [kg] (the inner rings)
    rayleigh_xi: tuple[float, float] | None
    rayleigh: dict  # alpha [1/s], beta [s], and f1_hz, f2_hz where ratios were given
    disks: tuple = ()
    couplings: tuple = ()
    damping_frame: str = "inertial"  # what alpha M damps: "foundation" (relative velocity) or "inertial"

    @classmethod
    def from_params(cls, p) -> Shaft:
        masses = {0: p.inner_ring_mass_kg, p.n_elements: p.inner_ring_mass_kg}
        return cls(shaft_from_params(p), masses, (p.rayleigh_xi1, p.rayleigh_xi2), params_rayleigh(p))

    @classmethod
    def from_model(cls, model) -> Shaft:
        """The rotor of a :class:`~rotor_core.model.schema.RotorModel` (checked before)."""
        from .coupling import Coupling
        from .disk import Disk

        sh = assemble_line(model)
        masses: dict = {}
        for b in model.bearings:
            if b.inner_ring_mass_kg:
                masses[b.node] = masses.get(b.node, 0.0) + b.inner_ring_mass_kg
        d = model.damping
        xi = None
        if d.kind == "rayleigh_ratios":
            w1, w2 = (2 * np.pi * f for f in d.at_hz)
            a, b = rayleigh_coefficients(d.xi[0], d.xi[1], w1, w2)
            ray = dict(alpha=a, beta=b, f1_hz=d.at_hz[0], f2_hz=d.at_hz[1])
            xi = tuple(d.xi)
        else:
            ray = dict(
                alpha=d.alpha_1_s if d.kind == "rayleigh" else 0.0, beta=d.beta_s if d.kind == "rayleigh" else 0.0
            )
        disks = tuple(
            Disk(k.node, k.mass_kg, k.diametral_inertia_kgm2, k.polar_inertia_kgm2, k.name) for k in model.disks
        )
        last_node = {s.name: last for s, (_, last) in zip(model.shafts, model.shaft_node_ranges())}
        couplings = tuple(
            Coupling(
                last_node[c.upstream],
                c.lateral_stiffness_n_m,
                c.angular_stiffness_nm_rad,
                c.lateral_damping_ns_m,
                c.angular_damping_nms_rad,
                c.name,
                c.rotating_lateral_damping_ns_m,
                c.rotating_angular_damping_nms_rad,
            )
            for c in model.couplings
        )
        return cls(sh, masses, xi, ray, disks, couplings, d.frame)

    @property
    def n_nodes(self) -> int:
        return len(self.matrices.node_z_m)

    @property
    def mass_kg(self) -> float:
        """The rotor's mass [kg]: shafts, inner rings and disks."""
        return self.matrices.mass_kg + sum(self.point_masses_kg.values()) + sum(d.mass_kg for d in self.disks)

    def bodies(self) -> list:
        from .protocol import Body

        return [Body(node_name(j), SHAFT_COMPONENTS) for j in range(self.n_nodes)]

    def rotor_mass_matrix(self) -> np.ndarray:
        M = self.matrices.mass.copy()
        for node, m in self.point_masses_kg.items():
            for comp in (0, 1):
                M[4 * node + comp, 4 * node + comp] += m
        return M

    def base_gains(self) -> list[tuple[str, int, float, float]]:
        """(DOF, axis 0/1, k [N/m], c [N s/m]) of the load a foundation velocity u_b' puts on the rotor when its
        Rayleigh damping acts in the foundation's frame: ``-alpha M_r (v - u_b' e_axis)`` leaves
        ``alpha M_r e_axis u_b'`` on the right-hand side (e_axis: a unit rigid translation). None in the inertial
        frame; the stiffness part needs none in either (``K_r e_axis = 0``: a rigid translation strains nothing)."""
        alpha = self.rayleigh["alpha"]
        if self.damping_frame != "foundation" or alpha == 0.0:
            return []
        M = self.mass_matrix()
        names = [d for b in self.bodies() for d in b.dof_names]
        out = []
        for axis in (0, 1):
            gain = alpha * M[:, axis::4].sum(axis=1)  # M e_axis: the columns of every node's x (or y)
            out += [(names[i], axis, 0.0, float(gain[i])) for i in np.flatnonzero(gain)]
        return out

    def mass_matrix(self) -> np.ndarray:
        """M_r: shafts, inner rings and disks."""
        M = self.rotor_mass_matrix()
        q = np.zeros(M.shape[0])
        for disk in self.disks:
            disk.add_to(M, np.zeros_like(M), q)
        return M

    def blocks(self) -> list:
        from .protocol import Block

        sh = self.matrices
        M = self.rotor_mass_matrix()
        q = sh.gravity.copy()
        for node, m in self.point_masses_kg.items():
            q[4 * node + 1] -= m
        G, K = sh.gyroscopic, sh.stiffness
        if self.disks or self.couplings:
            G, K = G.copy(), K.copy()
        for disk in self.disks:
            disk.add_to(M, G, q)
        C_own = np.zeros_like(M) if self.couplings else None
        for c in self.couplings:
            c.add_to(K, C_own)
        names = [d for b in self.bodies() for d in b.dof_names]
        C = self.rayleigh["alpha"] * M + self.rayleigh["beta"] * K
        if C_own is not None:
            C = C + C_own
        C_r, N = self.rotating_damping_matrix(), None
        if C_r is not None:  # rotating damping: its damping here, its circulatory part per unit spin in N
            from .rotating import circulatory, rotation_generator

            C = C + C_r
            N = circulatory(C_r, rotation_generator(names))
        return [Block(names, mass=M, damping=C, stiffness=K, gyroscopic=G, gravity=q, circulatory=N)]

    def rotating_damping_matrix(self) -> np.ndarray | None:
        """C_r of the damping that spins with the rotor (its sections' ``rotating_beta_s K_e``, its couplings'
        rotating dampers), on the rotor's DOFs; None when it has none (:mod:`rotor_core.elements.rotating`)."""
        rotating = [c for c in self.couplings if c.has_rotating_damping]
        if self.matrices.rotating_damping is None and not rotating:
            return None
        own = self.matrices.rotating_damping
        C_r = np.zeros_like(self.matrices.mass) if own is None else own.copy()
        for c in rotating:
            c.add_rotating_to(C_r)
        return C_r


def simply_supported_timoshenko_hz(
    mode: int, length_m: float, section: Section, youngs_modulus: float, poisson: float, density: float
) -> float:
    """Analytic natural frequency [Hz] of mode n of a non-rotating simply supported Timoshenko beam.

    From w = W sin(k z), beta = B cos(k z), k = n pi / L in the two Timoshenko equations; the lower root of
    the resulting quadratic in omega^2 is the bending branch.
    """
    G = youngs_modulus / (2 * (1 + poisson))
    A, I, kap = section.area_m2, section.second_moment_m4, section.shear_coefficient  # noqa: E741 (beam notation)
    k = mode * np.pi / length_m
    kGA, rA, rI, EI = kap * G * A, density * A, density * I, youngs_modulus * I
    # (rA w2 - kGA k^2)(rI w2 - EI k^2 - kGA) - (kGA k)^2 = 0
    a = rA * rI
    b = -(rA * (EI * k**2 + kGA) + rI * kGA * k**2)
    c = kGA * k**2 * (EI * k**2 + kGA) - (kGA * k) ** 2
    w2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return float(np.sqrt(w2) / (2 * np.pi))
