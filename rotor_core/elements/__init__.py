"""The physical components, one file per law; each is a linear element, a nonlinear link, or both.

See :mod:`rotor_core.elements.protocol` for what an element provides and ``docs/elements.md`` for adding one.
"""

# the built-in bearing laws register themselves in bearing_laws.BEARING_LAWS as they are imported
from . import ball_bearing, linear_bearing, rigid_bearing  # noqa: F401
from .ball_bearing import BallBearing
from .hysteretic_ring import HystereticRing
from .protocol import Block, Body, CompiledLaw, LinearElement, LinkSet, NonlinearLink, two_point
from .ring_laws import RING_LAWS, RingLaw, register_ring_law, ring_law, rings_from_params
from .rings import DampingRing
from .shaft import Shaft
from .support import Support

__all__ = [
    "BallBearing",
    "Block",
    "Body",
    "CompiledLaw",
    "DampingRing",
    "HystereticRing",
    "LinearElement",
    "LinkSet",
    "NonlinearLink",
    "RING_LAWS",
    "RingLaw",
    "Shaft",
    "Support",
    "register_ring_law",
    "ring_law",
    "rings_from_params",
    "two_point",
]
