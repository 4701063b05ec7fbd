import pytest

from rotor_core import RotorParams


@pytest.fixture
def paper():
    """The paper preset with the rotor damping this suite assumes stated: Rayleigh xi = 1% at both modes."""
    return RotorParams.preset("paper", rayleigh_xi1=0.01, rayleigh_xi2=0.01)
