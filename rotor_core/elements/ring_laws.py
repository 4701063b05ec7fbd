"""Which damping-ring law a model uses, as data: ``ring_model`` names an entry of :data:`RING_LAWS`.

An entry says how to build the law's element for one side from the parameters and what the rest of the code
needs to know of the law, so that no other module switches on the law's name:

* ``passive``: whether the law dissipates over every orbit (the skew ring does not: it feeds backward whirl),
  read by the explanation of a diverged run;
* ``uses_reference_hz``: whether ``ring_reference_hz`` enters the law (stated in the assumptions line);
* ``energy``: one sentence on the law's energy balance, quoted when a run diverges;
* ``check``: refuses parameters the law cannot represent, with the reason (``ValueError``).

:func:`register_ring_law` adds a law from outside the package (a test does it from its own file); the name
becomes a valid ``ring_model`` at once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .hysteretic_ring import HystereticRing, fit_chain
from .rings import DampingRing

if TYPE_CHECKING:
    from ..params import RotorParams


@dataclass(frozen=True)
class RingLaw:
    name: str
    make: Callable[[RotorParams, str], object]  # (parameters, side "left" | "right") -> the ring's element
    passive: bool
    uses_reference_hz: bool
    energy: str
    check: Callable[[RotorParams], None] | None = None


RING_LAWS: dict[str, RingLaw] = {}


#: called with each law's name as it is registered (RotorParams adds it to ``ring_model``'s choices): the
#: parameters listen to this registry, so the registry does not import the parameters
_LISTENERS: list[Callable[[str], None]] = []


def on_ring_law(listener: Callable[[str], None]) -> None:
    """Call ``listener(name)`` for every law registered so far and every one registered later."""
    _LISTENERS.append(listener)
    for name in RING_LAWS:
        listener(name)


def register_ring_law(law: RingLaw) -> RingLaw:
    """Make ``law.name`` a ``ring_model`` (a name already taken is refused: laws are not replaced silently)."""
    if law.name in RING_LAWS:
        raise ValueError(f"ring law {law.name!r} is already registered")
    RING_LAWS[law.name] = law
    for listener in _LISTENERS:
        listener(law.name)
    return law


def ring_law(name: str) -> RingLaw:
    try:
        return RING_LAWS[name]
    except KeyError:
        raise ValueError(f"ring_model {name!r}: not a ring law (known: {', '.join(RING_LAWS)})") from None


def rings_from_params(p: RotorParams) -> list:
    """The two rings (left, right) of the law ``p.ring_model``."""
    law = ring_law(p.ring_model)
    return [law.make(p, side) for side in ("left", "right")]


def _linear(model: str) -> Callable:
    def make(p: RotorParams, side: str) -> DampingRing:
        return DampingRing(
            model, p.ring_stiffness, p.loss_factor, p.ring_reference_hz, p.rigid_mount_stiffness, side=side
        )

    return make


def ring_stiffness(ring, at_hz: list[float]) -> dict:
    """The stiffnesses a ring element implies, from its own matrices: to a steady load (``static_n_m``), and the
    storage stiffness and loss factor at each of ``at_hz`` [Hz]. What a model file's ``stiffness_n_m`` means
    differs by law (the hysteretic ring's is its storage stiffness at ``reference_hz``, its static one lower)."""
    at = []
    for f in dict.fromkeys(float(f) for f in at_hz if f > 0):
        z = complex(ring.complex_stiffness(f))
        at.append(dict(freq_hz=f, storage_n_m=z.real, loss_factor=z.imag / z.real))
    return dict(law=ring.model, static_n_m=float(ring.static_stiffness), at=at)


def ring_spec_stiffness(spec, at_hz: list[float] = ()) -> dict:
    """:func:`ring_stiffness` of a model file's ring (a :class:`~rotor_core.model.schema.RingSpec`), at its
    reference frequency and at ``at_hz``."""
    return ring_stiffness(ring_law(spec.law).make(spec, "ring"), [spec.reference_hz, *at_hz])


def ring_stiffness_text(stiffness: dict) -> str:
    """:func:`ring_stiffness` in one line."""
    what = "no ring, a rigid fit" if stiffness["law"] == "none" else f"{stiffness['law']} ring"
    parts = [f"{what}: static {stiffness['static_n_m']:.4g} N/m"]
    parts += [
        f"at {a['freq_hz']:g} Hz storage {a['storage_n_m']:.4g} N/m, loss factor {a['loss_factor']:.3g}"
        for a in stiffness["at"]
    ]
    return "; ".join(parts)


def _check_hysteretic(p: RotorParams) -> None:
    fit_chain(p.ring_stiffness, p.loss_factor, p.ring_reference_hz)


_PASSIVE = "passive (it dissipates for every orbit), so the growth did not come from the ring"
for _law in (
    RingLaw(
        "skew",
        _linear("skew"),
        passive=False,
        uses_reference_hz=False,
        energy="the paper's skew form k1 [[1, -eta], [eta, 1]] (eq. 10), a circulatory stiffness that takes energy "
        "out of forward whirl and puts energy into backward whirl; with the clearance closed it can make a "
        "backward-whirl mode grow",
    ),
    RingLaw("viscous", _linear("viscous"), passive=True, uses_reference_hz=True, energy=_PASSIVE),
    RingLaw(
        "hysteretic",
        lambda p, side: HystereticRing(p.ring_stiffness, p.loss_factor, p.ring_reference_hz, side),
        passive=True,
        uses_reference_hz=True,
        energy=_PASSIVE,
        check=_check_hysteretic,
    ),
    RingLaw(
        "none",
        _linear("none"),
        passive=True,
        uses_reference_hz=False,
        energy="no ring: the outer ring sits in its support through an undamped fit, which neither takes nor "
        "gives energy, so the growth did not come from a ring",
    ),
):
    RING_LAWS[_law.name] = _law
