"""The physical components, one file per law; each is a linear element, a nonlinear link, or both.

See :mod:`rotor_core.elements.protocol` for what an element provides and ``docs/elements.md`` for adding one.
"""

from .ball_bearing import BallBearing, bearings_from_params
from .hysteretic_ring import HystereticRing
from .protocol import Block, Body, CompiledLaw, LinearElement, LinkSet, NonlinearLink, two_point
from .rings import DampingRing, rings_from_params
from .shaft import Shaft
from .support import Support, supports_from_params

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
    "Shaft",
    "Support",
    "bearings_from_params",
    "rings_from_params",
    "supports_from_params",
    "two_point",
]
