"""Hertzian deep-groove ball bearing with radial clearance and varying compliance (paper eqs. 1-7).

Ball i sits at ``theta_i = cage_angle + 2 pi i / N``. With (dx, dy) the shaft end node's displacement relative
to its outer ring, its contact deformation is ``d_i = dx cos theta_i + dy sin theta_i - gamma0``, and it pushes
the shaft back with ``kp d_i^1.5`` along ``-(cos theta_i, sin theta_i)`` while ``d_i > 0``. The outer ring gets
the opposite force. As the cage turns, the set of loaded balls changes N times a cage revolution: the
varying-compliance (VC) excitation at ``f_vc = B_N f_rot``. The cage angle is ``cage0 + (B_N / N) x shaft
angle``, so ``N x cage speed = B_N x shaft speed`` exactly.

As an element the bearing owns its outer ring (a point mass with its weight), adds its viscous damping on the
shaft-outer ring relative velocity (eqs. 5-6), and is a nonlinear link on that relative displacement. The
law is written twice, side by side: the numpy reference (:meth:`BallBearing.force`, :meth:`BallBearing.tangent`)
and the compiled twin (:func:`_prepare`, :func:`_force`) that the integrator calls; tests hold them equal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bearing_laws import BearingLaw, register_bearing_law
from .compiled import law_function
from .protocol import Block, Body, CompiledLaw, two_point


@dataclass(frozen=True)
class BallBearing:
    n_balls: int
    clearance_m: float
    contact_stiffness: float  # kp [N/m^1.5]
    damping: float  # c [N s/m], on the shaft-outer ring relative velocity
    b_n: float  # f_vc / f_rot [-]
    cage_angle0_rad: float = 0.0
    side: str = "left"
    node: int = 0  # shaft node the inner ring sits on
    outer_ring_mass_kg: float = 0.0

    @property
    def length_scale_m(self) -> float:
        """The law's natural length [m]: its clearance (the contact starts there)."""
        return self.clearance_m

    # ------------------------------------------------------------------ kinematics
    @property
    def cage_ratio(self) -> float:
        """Cage angle per shaft angle, so that N * cage speed = B_N * shaft speed."""
        return self.b_n / self.n_balls

    def cage_angle(self, shaft_angle: float) -> float:
        return self.cage_angle0_rad + self.cage_ratio * shaft_angle

    def ball_angles(self, cage_angle_rad: float) -> np.ndarray:
        return cage_angle_rad + 2.0 * np.pi * np.arange(self.n_balls) / self.n_balls

    # ------------------------------------------------------------------ the law in cage coordinates
    def contact_force(self, dx: float, dy: float, cage_angle_rad: float) -> np.ndarray:
        """Restoring force on the shaft [N] for a relative displacement (dx, dy) [m] at a cage angle."""
        th = self.ball_angles(cage_angle_rad)
        d = dx * np.cos(th) + dy * np.sin(th) - self.clearance_m
        p = self.contact_stiffness * np.where(d > 0, d, 0.0) ** 1.5
        return -np.array([np.sum(p * np.cos(th)), np.sum(p * np.sin(th))])

    def ball_loads(self, dx, dy, cage_angle_rad) -> np.ndarray:
        """Contact force of each ball [N] (ball i at cage + 2 pi i / N), zero where it is clear; for arrays of
        samples (dx, dy, cage angle), one row per sample."""
        th = np.asarray(cage_angle_rad, dtype=float)[..., None] + 2.0 * np.pi * np.arange(self.n_balls) / self.n_balls
        d = np.asarray(dx, dtype=float)[..., None] * np.cos(th) + np.asarray(dy, dtype=float)[..., None] * np.sin(th)
        d = d - self.clearance_m
        return self.contact_stiffness * np.where(d > 0, d, 0.0) ** 1.5

    def contact_tangent(self, dx: float, dy: float, cage_angle_rad: float) -> np.ndarray:
        """-d(force)/d(dx, dy): the 2x2 stiffness the shaft feels [N/m]."""
        th = self.ball_angles(cage_angle_rad)
        c, s = np.cos(th), np.sin(th)
        d = dx * c + dy * s - self.clearance_m
        k = 1.5 * self.contact_stiffness * np.sqrt(np.where(d > 0, d, 0.0))
        return np.array([[np.sum(k * c * c), np.sum(k * c * s)], [np.sum(k * c * s), np.sum(k * s * s)]])

    def mean_tangent(self, dx: float, dy: float, cage_angle_rad: float = 0.0, samples: int = 64) -> np.ndarray:
        """Tangent stiffness averaged over one ball pass (cage angle over 2 pi / N): what a linear model sees."""
        angles = cage_angle_rad + np.linspace(0.0, 2.0 * np.pi / self.n_balls, samples, endpoint=False)
        return np.mean([self.contact_tangent(dx, dy, a) for a in angles], axis=0)

    # ------------------------------------------------------------------ LinearElement
    @property
    def outer_ring(self) -> str:
        return f"outer_ring_{self.side}"

    @property
    def shaft_node(self) -> str:
        return f"shaft[{self.node}]"

    def bodies(self) -> list[Body]:
        return [Body(self.outer_ring)]

    def blocks(self) -> list[Block]:
        ring = Body(self.outer_ring).dof_names
        pair = [f"{self.shaft_node}.x", f"{self.shaft_node}.y", *ring]
        m = self.outer_ring_mass_kg
        return [
            Block(ring, mass=np.eye(2) * m, gravity=np.array([0.0, -m])),
            Block(pair, damping=two_point(np.eye(2) * self.damping)),
        ]

    # ------------------------------------------------------------------ NonlinearLink
    def coordinates(self) -> list[tuple[str, str]]:
        return [(f"{self.shaft_node}.{c}", f"{self.outer_ring}.{c}") for c in "xy"]

    def force(self, r: np.ndarray, t: float, shaft_angle: float) -> np.ndarray:
        return self.contact_force(r[0], r[1], self.cage_angle(shaft_angle))

    def tangent(self, r: np.ndarray, t: float, shaft_angle: float, averaged: bool = False) -> np.ndarray:
        f = self.mean_tangent if averaged else self.contact_tangent
        return f(r[0], r[1], self.cage_angle(shaft_angle))

    def compiled(self) -> CompiledLaw:
        offsets = 2 * np.pi * np.arange(self.n_balls) / self.n_balls
        params = np.concatenate(
            [
                [self.n_balls, self.clearance_m, self.contact_stiffness, self.cage_angle0_rad, self.cage_ratio],
                np.cos(offsets),
                np.sin(offsets),
            ]
        )
        return CompiledLaw(_prepare, _force, params[None, :], 2, 2)


# ---------------------------------------------------------------------- the compiled twin
# One row of params per bearing: [N, gamma0, kp, cage0, cage_ratio, cos(2 pi i / N)..., sin(2 pi i / N)...];
# work row: [cos, sin] of that bearing's cage angle, computed once per step. r holds (dx, dy) per bearing.


@law_function
def _prepare(t, shaft_angle, params, work) -> None:
    for b in range(params.shape[0]):
        if b > 0 and params[b, 3] == params[b - 1, 3] and params[b, 4] == params[b - 1, 4]:
            work[b, 0] = work[b - 1, 0]  # same cage position as the previous bearing: no second sin/cos
            work[b, 1] = work[b - 1, 1]
            continue
        phase = params[b, 3] + params[b, 4] * shaft_angle
        work[b, 0] = np.cos(phase)
        work[b, 1] = np.sin(phase)


@law_function(fastmath={"reassoc", "contract"})
def _force(r, params, work, g, dg) -> None:
    for b in range(params.shape[0]):
        nb = int(params[b, 0])
        gap = params[b, 1]
        kp = params[b, 2]
        c0 = work[b, 0]
        s0 = work[b, 1]
        dx = r[2 * b]
        dy = r[2 * b + 1]
        fx = 0.0
        fy = 0.0
        kxx = 0.0
        kxy = 0.0
        kyy = 0.0
        for i in range(nb):
            ci = params[b, 5 + i]
            si = params[b, 5 + nb + i]
            c = c0 * ci - s0 * si  # cos(cage + 2 pi i / N)
            s = s0 * ci + c0 * si
            d = max(dx * c + dy * s - gap, 0.0)  # branch-free: an unloaded ball adds exact zeros
            sq = np.sqrt(d)
            f = kp * d * sq
            k = 1.5 * kp * sq
            fx += f * c
            fy += f * s
            kxx += k * c * c
            kxy += k * c * s
            kyy += k * s * s
        i0 = 2 * b
        g[i0] = -fx
        g[i0 + 1] = -fy
        dg[i0, i0] = -kxx
        dg[i0, i0 + 1] = -kxy
        dg[i0 + 1, i0] = -kxy
        dg[i0 + 1, i0 + 1] = -kyy


# ---------------------------------------------------------------------- as a model file's law
_BALL_KEYS = {
    "n_balls",
    "clearance_m",
    "contact_stiffness_n_m15",
    "damping_ns_m",
    "b_n",
    "inner_race_radius_m",
    "outer_race_radius_m",
    "ball_diameter_m",
    "pitch_diameter_m",
    "cage_angle0_deg",
}


#: the ways a file gives B_N: itself, the race radii at the contacts, or the ball and pitch diameters
_B_N_FROM = (("b_n",), ("inner_race_radius_m", "outer_race_radius_m"), ("ball_diameter_m", "pitch_diameter_m"))


def read_law(where: str, t: dict):
    """The ``ball = {...}`` table of a model file's bearing: a :class:`~rotor_core.model.schema.BallBearingLaw`."""
    from ..model.fields import integer, keys, num
    from ..model.schema import BallBearingLaw, ModelFileError

    keys(where, t, _BALL_KEYS, {"n_balls", "clearance_m", "contact_stiffness_n_m15", "damping_ns_m"})
    n = integer(where, t, "n_balls")
    given = [g for g in _B_N_FROM if all(k in t for k in g)]
    partial = [k for g in _B_N_FROM for k in g if k in t and g not in given]
    if len(given) != 1 or partial:
        raise ModelFileError(
            f"{where}: give one of b_n, inner_race_radius_m and outer_race_radius_m, or ball_diameter_m and "
            f"pitch_diameter_m (got {', '.join(k for g in _B_N_FROM for k in g if k in t) or 'none'})"
        )
    if given[0] == ("b_n",):
        b_n = num(where, t, "b_n")
    else:
        a, b = (num(where, t, k) for k in given[0])
        if a <= 0 or b <= 0:
            raise ModelFileError(f"{where}: {given[0][0]} and {given[0][1]} must be positive")
        if given[0] == ("ball_diameter_m", "pitch_diameter_m"):
            if a >= b:
                raise ModelFileError(f"{where}.ball_diameter_m: {a:g} m, not below the pitch diameter {b:g} m")
            a, b = (b - a) / 2, (b + a) / 2  # the race radii at the ball contacts (radial contact, angle 0)
        b_n = n * a / (a + b)  # ball passes per shaft revolution, the paper's B_N (cage speed r / (r + R))
    return BallBearingLaw(
        n,
        num(where, t, "clearance_m"),
        num(where, t, "contact_stiffness_n_m15"),
        num(where, t, "damping_ns_m"),
        b_n,
        num(where, t, "cage_angle0_deg", 0.0),
    )


def make_bearing(law, station, key: str, coefficient_speed_rad_s: float, below: str | None) -> BallBearing:
    """A station's ball bearing (on its outer ring: :meth:`BallBearingLaw.check` makes sure it has one)."""
    return BallBearing(
        n_balls=law.n_balls,
        clearance_m=law.clearance_m,
        contact_stiffness=law.contact_stiffness_n_m15,
        damping=law.damping_ns_m,
        b_n=law.b_n,
        cage_angle0_rad=float(np.deg2rad(law.cage_angle0_deg)),
        side=key,
        node=station.node,
        outer_ring_mass_kg=station.outer_ring_mass_kg,
    )


register_bearing_law(BearingLaw("ball", read_law, make_bearing))
