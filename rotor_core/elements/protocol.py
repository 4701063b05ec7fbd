"""The element seam: what a physical component must provide to enter the coupled model.

Two kinds of element, and the assembly (:mod:`rotor_core.assembly`) needs nothing else from either:

* A **linear element** (:class:`LinearElement`) owns zero or more bodies (named DOFs it brings, e.g. a support
  mass's ``support_left.x, support_left.y``) and returns its :class:`Block` contributions: small dense mass,
  damping, stiffness and gyroscopic matrices and a gravity load on DOFs it names. Names, not indices: the
  :class:`~rotor_core.assembly.DofMap` turns them into indices, so no element does index arithmetic.
* A **nonlinear link** (:class:`NonlinearLink`) acts on a few *link coordinates*, each the difference of two
  DOFs (e.g. a shaft end node minus its outer ring). It gives the force ``g(r)`` on those coordinates and its
  Jacobian, twice: a plain-numpy reference (``force``, ``tangent``: readable, used by statics and modes) and a
  compiled twin (:class:`CompiledLaw`, used by the time integrator and tested equal to the reference). A link
  may also be a linear element (a bearing's viscous damping and its outer ring mass).

Adding a bearing law or a ring law is one new file in this folder with such a class, plus its tests; see
``docs/elements.md`` for a worked example.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class Body:
    """DOFs an element brings into the model: ``name.comp`` for each component (e.g. ``support_left.x``)."""

    name: str
    components: tuple[str, ...] = ("x", "y")

    @property
    def dof_names(self) -> list[str]:
        return [f"{self.name}.{c}" for c in self.components]


@dataclass
class Block:
    """One element's linear contribution on the DOFs it names (SI units; any matrix may be omitted).

    ``gravity`` is the load per unit gravitational acceleration [N/(m/s^2)] (multiplied by g in assembly).
    """

    dofs: list[str]
    mass: np.ndarray | None = None
    damping: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    gyroscopic: np.ndarray | None = None
    gravity: np.ndarray | None = None
    # multiplied by the spin speed Omega [rad/s] and added to the stiffness: the fixed-frame image of damping
    # that acts in the rotating frame (:func:`rotor_core.elements.rotating.circulatory`)
    circulatory: np.ndarray | None = None


def two_point(matrix2: np.ndarray) -> np.ndarray:
    """The 4x4 matrix of a 2x2 law acting on ``u = a - b`` for DOFs ordered (a.x, a.y, b.x, b.y)."""
    m = np.asarray(matrix2, dtype=float)
    return np.block([[m, -m], [-m, m]])


@runtime_checkable
class LinearElement(Protocol):
    """A component with linear matrices (shaft, supports, rings, a bearing's damping and outer ring)."""

    def bodies(self) -> list[Body]:
        """The bodies (DOF groups) this element owns, in the order they should stand in the DOF map."""
        ...

    def blocks(self) -> list[Block]:
        """Its matrices and gravity load on named DOFs."""
        ...


class CompiledLaw(NamedTuple):
    """The compiled twin of a link law, called by the time-step kernel.

    A law serves any number of *instances* (e.g. both bearings), one row of ``params`` and of ``work`` each,
    instance i on link coordinates ``[i * coords, (i + 1) * coords)``. ``prepare(t, shaft_angle, params,
    work)`` runs once per step (e.g. each cage position's cos and sin); ``force(r, params, work, g, dg)``
    fills the force ``g`` on the coordinates ``r`` and its Jacobian ``dg = dg/dr`` (dense, zero where the
    law does not couple), once per Newton iteration. Links of one law are stacked into one call. Both are plain
    functions marked :func:`~rotor_core.elements.compiled.law_function` (not ``@njit``: see that module).
    """

    prepare: Callable
    force: Callable
    params: np.ndarray  # (instances, n_params) float64
    work_size: int  # per instance
    coords: int  # link coordinates per instance

    @property
    def instances(self) -> int:
        return self.params.shape[0]

    def stacked(self, other: CompiledLaw) -> CompiledLaw | None:
        """Both as one law if they are the same law with the same parameter layout, else None."""
        same = (self.prepare, self.force, self.work_size, self.coords) == (
            other.prepare,
            other.force,
            other.work_size,
            other.coords,
        )
        if not same or self.params.shape[1] != other.params.shape[1]:
            return None
        return self._replace(params=np.vstack([self.params, other.params]))


@runtime_checkable
class NonlinearLink(Protocol):
    """A local nonlinear force on link coordinates ``r_k = x[plus_k] - x[minus_k]``."""

    def coordinates(self) -> list[tuple[str, str]]:
        """(plus DOF, minus DOF) for each link coordinate."""
        ...

    @property
    def length_scale_m(self) -> float:
        """The law's natural length [m] (a ball bearing's clearance): the solvers' tolerances are fractions of
        it. Declared by every link; 0 where the law has none."""
        ...

    def force(self, r: np.ndarray, t: float, shaft_angle: float) -> np.ndarray:
        """Force on the plus side [N] for link coordinates r [m] (numpy reference)."""
        ...

    def tangent(self, r: np.ndarray, t: float, shaft_angle: float, averaged: bool = False) -> np.ndarray:
        """Stiffness the plus side feels, -dg/dr [N/m] (``averaged``: over the law's own period, e.g. one
        ball pass, for linearisation)."""
        ...

    def compiled(self) -> CompiledLaw:
        """The compiled twin used by the integrator."""
        ...


@dataclass
class LinkSet:
    """All nonlinear links of a model, stacked: link k owns coordinates ``slices[k]`` of r."""

    links: list
    slices: list[slice] = field(default_factory=list)

    def __post_init__(self):
        start = 0
        self.slices = []
        for link in self.links:
            m = len(link.coordinates())
            self.slices.append(slice(start, start + m))
            start += m
        self.size = start

    def force(self, r: np.ndarray, t: float = 0.0, shaft_angle: float = 0.0) -> np.ndarray:
        return (
            np.concatenate([lk.force(r[s], t, shaft_angle) for lk, s in zip(self.links, self.slices)])
            if self.links
            else np.zeros(0)
        )

    def tangent(self, r: np.ndarray, t: float = 0.0, shaft_angle: float = 0.0, averaged: bool = False) -> np.ndarray:
        T = np.zeros((self.size, self.size))
        for lk, s in zip(self.links, self.slices):
            T[s, s] = lk.tangent(r[s], t, shaft_angle, averaged)
        return T

    def compiled_groups(self) -> list[CompiledLaw]:
        """The compiled laws in coordinate order, consecutive links of one law stacked into one group (the
        usual case: both bearings make one group of two instances)."""
        groups: list[CompiledLaw] = []
        for link in self.links:
            law = link.compiled()
            merged = groups[-1].stacked(law) if groups else None
            if merged is None:
                groups.append(law)
            else:
                groups[-1] = merged
        return groups


def stacked_data(groups: list[CompiledLaw]) -> tuple[np.ndarray, np.ndarray]:
    """(params, work) of all groups as one padded 2D array each, one row per instance, in group order."""
    if not groups:
        return np.zeros((1, 1)), np.zeros((1, 1))
    rows = sum(g.instances for g in groups)
    params = np.zeros((rows, max(g.params.shape[1] for g in groups)))
    r = 0
    for g in groups:
        params[r : r + g.instances, : g.params.shape[1]] = g.params
        r += g.instances
    return params, np.zeros((rows, max(max(g.work_size for g in groups), 1)))
