"""The DOF map and the coupled system assembled from a list of elements (paper eq. 14).

The model is a chain of stations, left to right: each end has a support, its damping ring and its bearing's
outer ring; the shaft's nodes run between them. The DOF map lists the bodies in that order,

    support_left.{x,y}, [ring internals], outer_ring_left.{x,y}, shaft[0..NE].{x,y,phi,psi},
    outer_ring_right.{x,y}, [ring internals], support_right.{x,y}

so that every matrix is banded (half-bandwidth 7 for the paper's machine), which keeps each time step cheap.
The system is ``M X'' + (C + Omega G) X' + (K + Omega N) X = F(t) + S^T g(S X, t)``: everything linear sits in
M, C, G, K, N and F (N, the circulatory matrix of rotating damping, only where a model states some); the
nonlinear links (the two Hertzian bearings) act through ``S``, whose rows pick each link coordinate
``x[plus] - x[minus]``. :class:`DofMap` does all index arithmetic; elements name DOFs only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .params import RotorParams

from dataclasses import dataclass, field

import numpy as np

from .elements import LinkSet, Shaft
from .elements.node_dofs import SHAFT_COMPONENTS
from .elements.protocol import Body
from .elements.shaft import ShaftMatrices, node_name, params_rayleigh
from .excitation import BaseExcitation, SpeedProfile


class DofMap:
    """Names and indices of every DOF of the coupled system, from an ordered list of bodies."""

    def __init__(self, bodies: list[Body]) -> None:
        self.bodies = list(bodies)
        names = [n for b in self.bodies for n in b.dof_names]
        if len(set(names)) != len(names):
            raise ValueError("two bodies declare the same DOF name")
        self.names = names
        self._index = {n: i for i, n in enumerate(names)}
        body_names = {b.name for b in self.bodies}
        self.shaft_nodes = [j for j in range(len(self.bodies)) if node_name(j) in body_names]
        self.n_elements = len(self.shaft_nodes) - 1

    @classmethod
    def standard(cls, n_elements: int) -> DofMap:
        """The paper's layout without internal coordinates (as in the docstring above)."""
        left = [Body("support_left"), Body("outer_ring_left")]
        right = [Body("outer_ring_right"), Body("support_right")]
        shaft = [Body(node_name(j), SHAFT_COMPONENTS) for j in range(n_elements + 1)]
        return cls(left + shaft + right)

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no DOF named {name!r}") from None

    def indices(self, names: list[str]) -> np.ndarray:
        return np.array([self.index(n) for n in names], dtype=np.int64)

    def check_node(self, node: int) -> int:
        if not 0 <= node <= self.n_elements:
            raise ValueError(f"shaft node must be in 0..{self.n_elements}, got {node}")
        return node

    @staticmethod
    def shaft_name(node: int, component: str = "x") -> str:
        return f"{node_name(node)}.{component}"

    def shaft(self, node: int, component: str = "x") -> int:
        return self.index(self.shaft_name(self.check_node(node), component))

    def shaft_indices(self, component: str) -> np.ndarray:
        """Index of ``component`` at every shaft node, node 0 first."""
        return self.indices([self.shaft_name(j, component) for j in self.shaft_nodes])

    @property
    def shaft_slice(self) -> slice:
        first = self.index(self.shaft_name(0, "x"))
        return slice(first, first + len(SHAFT_COMPONENTS) * len(self.shaft_nodes))

    def body(self, side: str, kind: str, component: str) -> int:
        """E.g. body('left', 'outer_ring', 'y')."""
        return self.index(f"{kind}_{side}.{component}")

    def selection(self, pairs: list[tuple[str, str | None]]) -> np.ndarray:
        """S with one row per (plus, minus) pair: (S x)_k = x[plus_k] - x[minus_k] (minus None: the fixed
        frame)."""
        S = np.zeros((len(pairs), len(self)))
        for k, (plus, minus) in enumerate(pairs):
            S[k, self.index(plus)] = 1.0
            if minus is not None:
                S[k, self.index(minus)] = -1.0
        return S

    def scatter(self, blocks: list, n_dof: int | None = None) -> tuple[np.ndarray, ...]:
        """Assemble element blocks into global (M, C, G, K, gravity load per unit g)."""
        n = n_dof or len(self)
        M, C, G, K = (np.zeros((n, n)) for _ in range(4))
        q = np.zeros(n)
        for b in blocks:
            idx = self.indices(b.dofs)
            ix = np.ix_(idx, idx)
            for target, part in ((M, b.mass), (C, b.damping), (G, b.gyroscopic), (K, b.stiffness)):
                if part is not None:
                    target[ix] += part
            if b.gravity is not None:
                q[idx] += b.gravity
        return M, C, G, K, q

    def scatter_circulatory(self, blocks: list, n_dof: int | None = None) -> np.ndarray | None:
        """The global circulatory matrix N (``K + Omega N`` at spin speed Omega) of the blocks that have one;
        None when none has (no rotating damping: every solver then runs as before, bit for bit)."""
        parts = [b for b in blocks if b.circulatory is not None]
        if not parts:
            return None
        n = n_dof or len(self)
        N = np.zeros((n, n))
        for b in parts:
            idx = self.indices(b.dofs)
            N[np.ix_(idx, idx)] += b.circulatory
        return N


@dataclass
class CoupledSystem:
    """Everything the solvers need, in SI units; built once from a :class:`RotorParams`."""

    dofs: DofMap
    mass: np.ndarray
    damping: np.ndarray  # rotor Rayleigh + bearing + ring (viscous form) + support damping
    gyroscopic: np.ndarray  # multiplied by the spin speed Omega [rad/s]
    stiffness: np.ndarray  # shaft + ring + support springs (not the bearings)
    gravity_load: np.ndarray  # [N]
    selection: np.ndarray  # S, one row per link coordinate (left bearing x, y, then right)
    links: LinkSet
    elements: list
    base: BaseExcitation
    speed: SpeedProfile
    unbalance_kgm: float
    unbalance_node: int
    rayleigh: dict = field(default_factory=dict)
    model: object = None  # the RotorModel it was built from
    stations: list = field(default_factory=list)  # (station key, shaft node) of each bearing, in model order
    # rotating (internal) damping's circulatory matrix, multiplied by Omega [rad/s] and added to the stiffness;
    # None without rotating damping (its damping part is already in ``damping``)
    circulatory: np.ndarray | None = None

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    def stiffness_at(self, omega_rad_s: float) -> np.ndarray:
        """The stiffness at spin speed Omega [rad/s]: ``K + Omega N`` (K itself without rotating damping)."""
        return speed_stiffness(self.stiffness, self.circulatory, omega_rad_s)

    def damping_at(self, omega_rad_s: float) -> np.ndarray:
        """The velocity matrix at spin speed Omega [rad/s]: ``C + Omega G``."""
        return self.damping + omega_rad_s * self.gyroscopic

    def of_type(self, cls: type) -> list:
        return [e for e in self.elements if isinstance(e, cls)]

    @property
    def bearings(self) -> list:
        from .elements import BallBearing

        return self.of_type(BallBearing)

    @property
    def supports(self) -> list:
        from .elements import Support

        return self.of_type(Support)

    @property
    def shaft(self) -> ShaftMatrices:
        return self.of_type(Shaft)[0].matrices

    @property
    def clearance_m(self) -> float:
        """The largest ball-bearing clearance [m] (0 without ball bearings)."""
        return max((b.clearance_m for b in self.bearings), default=0.0)

    @property
    def length_scale_m(self) -> float:
        """The links' natural length scale [m], the largest any link law declares (``length_scale_m``: the ball
        bearing's clearance): Newton's tolerance, the settling test and the harmonic balance's step limits are
        fractions of it, whatever the laws (before, only ball bearings counted: another law got 0). 0 with no
        links."""
        return max((link.length_scale_m for link in self.links.links), default=0.0)

    def foundation_gains(self) -> list[tuple[str, int, float, float]]:
        """(DOF, axis 0/1, k [N/m], c [N s/m]) of every load the foundation's motion u_b (along X or Y) puts on
        the system, ``k u_b + c u_b'``: the supports' springs and dampers, then the rotor's Rayleigh damping
        where it acts in the foundation's frame (:meth:`~rotor_core.elements.shaft.Shaft.base_gains`)."""
        rows = [g for s in self.supports for g in s.base_gains()]
        return rows + [g for e in self.of_type(Shaft) for g in e.base_gains()]

    def base_load(self, base: BaseExcitation) -> list[tuple[str, float, float]]:
        """(DOF, sin coefficient, cos coefficient) [N] of :meth:`foundation_gains`' forcing for the sine
        ``u_b = A sin(w t)`` along ``base``'s axes."""
        w = 2 * np.pi * base.frequency_hz
        out = []
        for dof, axis, k, c in self.foundation_gains():
            weight = base.axes[axis] * base.amplitude_m
            if weight != 0.0:
                out.append((dof, k * weight, c * weight * w))
        return out

    def base_load_coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dof indices, sin coefficient, cos coefficient) [N] of the foundation forcing of the system's sine."""
        rows = self.base_load(self.base)
        return (
            self.dofs.indices([r[0] for r in rows]),
            np.array([r[1] for r in rows], dtype=float),
            np.array([r[2] for r in rows], dtype=float),
        )

    def unbalance_dofs(self) -> np.ndarray:
        return self.dofs.indices([self.dofs.shaft_name(self.unbalance_node, c) for c in "xy"])

    def link_forces(self, X: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Link forces g(S X) at time t (numpy reference laws), stacked as the rows of S."""
        return self.links.force(self.selection @ X, t, float(self.speed.angle(t)))


def speed_stiffness(K: np.ndarray, N: np.ndarray | None, omega_rad_s: float) -> np.ndarray:
    """``K + Omega N``: a stiffness with the circulatory term of rotating damping at spin speed Omega [rad/s]
    (``K`` itself, not a copy, where N is None)."""
    return K if N is None else K + omega_rad_s * N


def chain_order(shaft: Shaft, stations: list[tuple[int, list]]) -> list[Body]:
    """Bodies in chain order, so that the matrices stay banded: each station's bodies next to its shaft node,
    a station at the first node before it (from the foundation in), any other after its node (from the shaft
    out). ``stations``: (node, that station's elements from the foundation to the shaft)."""
    bodies: list[Body] = []
    for j, node_body in enumerate(shaft.bodies()):
        if j == 0:
            for node, elements in stations:
                if node == 0:
                    bodies += [b for e in elements for b in e.bodies()]
        bodies.append(node_body)
        if j > 0:
            for node, elements in stations:
                if node == j:
                    bodies += [b for e in reversed(elements) for b in reversed(e.bodies())]
    return bodies


def build_system(p: RotorParams) -> CoupledSystem:
    """Assemble the coupled system ``p`` sets: the machine ``p.model`` names (the paper's: its description is
    :func:`rotor_core.model.paper.paper_model`; any other: :func:`rotor_core.model.resolve.resolve_model`) at
    ``p``'s operating point (speed profile, base excitation)."""
    from .model.paper import paper_model
    from .model.resolve import PAPER, resolve_model

    p.check()
    base = BaseExcitation(p.base_amplitude_m, p.base_frequency_hz, p.base_direction)
    speed = SpeedProfile(p.omega_rad_s, p.angular_accel_rad_s2, p.final_speed_rpm * 2 * np.pi / 60)
    if p.model != PAPER:
        from .model.schema import Unbalance

        model = resolve_model(p.model)
        return build_model_system(model, base, speed, unbalance=Unbalance(p.unbalance_node_used, p.unbalance_kgm))
    system = build_model_system(paper_model(p), base, speed)
    system.rayleigh = params_rayleigh(p)  # with the pinned-pinned frequencies the ratios were given at
    return system


def station_elements(station, coefficient_speed_rad_s: float = 0.0) -> list:
    """A :class:`~rotor_core.model.schema.BearingStation`'s elements from the foundation to the shaft:
    [support], [ring], bearing."""
    from .elements import Support, ring_law
    from .elements.bearing_laws import bearing_law

    key = station.key
    out = []
    if station.support is not None:
        sp = station.support
        out.append(Support(sp.mass_kg, np.array(sp.stiffness_n_m, float), np.array(sp.damping_ns_m, float), side=key))
    if station.ring is not None:
        out.append(ring_law(station.ring.law).make(station.ring, key))
    below = f"support_{key}" if station.support is not None else None
    out.append(bearing_law(station.law.kind).make(station.law, station, key, coefficient_speed_rad_s, below))
    return out


def build_model_system(
    model,
    base: BaseExcitation | None = None,
    speed: SpeedProfile | None = None,
    coefficient_speed_rad_s: float | None = None,
    unbalance=None,
) -> CoupledSystem:
    """Assemble the coupled system of a :class:`~rotor_core.model.schema.RotorModel` (checked here).

    ``base``: the foundation's motion, applied to every support (default none); ``speed``: the speed profile
    (default at rest). Speed-tabulated linear bearings are evaluated at ``coefficient_speed_rad_s`` (default
    the profile's starting speed). ``unbalance``: an :class:`~rotor_core.model.schema.Unbalance` in place of the
    model's own (the operating point's).
    """
    from .elements.shaft import Shaft as Rotor

    model.check()
    base = base or BaseExcitation(0.0, 0.0, "y")
    if base.amplitude_m > 0 and not any(st.support is not None for st in model.bearings):
        from .params import ModelError

        raise ModelError(
            f"base excitation: model {model.name!r} has no supports, and the foundation moves the rotor only through "
            "its supports (its bearings act on a fixed ground): give its bearings supports in a model file that "
            "extends it, or set the amplitude to 0"
        )
    speed = speed or SpeedProfile(0.0, 0.0, 0.0)
    w_coeff = speed.omega0 if coefficient_speed_rad_s is None else coefficient_speed_rad_s
    rotor = Rotor.from_model(model)
    stations = [(st.node, station_elements(st, w_coeff)) for st in model.bearings]
    dofs = DofMap(chain_order(rotor, stations))
    # rotor, every bearing, every ring, every support: the order the blocks are summed in (kept from v0.5, so
    # the paper's matrices are the same to the last bit)
    parts = [
        (els[-1], els[-2] if st.ring else None, els[0] if st.support else None)
        for st, (_, els) in zip(model.bearings, stations)
    ]
    elements = [rotor] + [e for k in range(3) for trio in parts if (e := trio[k]) is not None]
    blocks = [b for e in elements for b in e.blocks()]
    M, C, G, K, q = dofs.scatter(blocks)
    N = dofs.scatter_circulatory(blocks)
    links = LinkSet([e for e in elements if hasattr(e, "coordinates")])
    S = dofs.selection([pair for link in links.links for pair in link.coordinates()])
    if unbalance is None:
        unbalance = model.unbalances[0] if model.unbalances else None
    return CoupledSystem(
        dofs,
        M,
        C,
        G,
        K,
        q * model.gravity_m_s2,
        S,
        links,
        elements,
        base,
        speed,
        unbalance.amount_kgm if unbalance else 0.0,
        unbalance.node if unbalance else (model.n_nodes - 1) // 2,
        rayleigh=dict(rotor.rayleigh),
        model=model,
        stations=[(st.key, st.node) for st in model.bearings],
        circulatory=N,
    )
