"""The study views' kinds, one module each (see :mod:`.base`); importing this registers them, in the order the
page lists them. A kind added elsewhere registers its own :class:`KindView` the same way."""

# isort: off
from . import response, runup, campbell, criticals, bifurcation, environment, ring_design  # noqa: F401  (registers)

# isort: on
from .base import KIND_VIEWS, KindView, kind_view, register

__all__ = ["KIND_VIEWS", "KindView", "kind_view", "register"]
