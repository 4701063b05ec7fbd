import os

import pytest

# the dashboard's pools in this process keep no warm worker (ROTOR_WARM_WORKERS): the tests that make real
# workers count and time them; test_app.py tests the warm one with its own pool
os.environ.setdefault("ROTOR_WARM_WORKERS", "0")

from rotor_core import RotorParams


@pytest.fixture
def paper():
    """The paper preset with the rotor damping this suite assumes stated: Rayleigh xi = 1% at both modes."""
    return RotorParams.preset("paper", rayleigh_xi1=0.01, rayleigh_xi2=0.01)
