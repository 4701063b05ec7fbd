import pytest

from rotor_core import RotorParams


@pytest.fixture
def paper():
    return RotorParams.preset("paper")
