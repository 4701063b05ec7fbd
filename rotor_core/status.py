"""How a chunk of time integration ended: the compiled kernel's return code (a module of its own, so the kernel
and the integrator that calls it each import it without importing the other)."""

from enum import IntEnum


class Status(IntEnum):
    """How a chunk ended."""

    OK = 0
    DIVERGED = 1  # a link coordinate (a bearing's relative displacement) left its bound: the physical verdict
    NEWTON_FAILED = 2  # the link forces could not be balanced within newton_max iterations
    NUMERIC_GUARD = 3  # some DOF left the numerical guard or became non-finite
