"""A rotor as data: the description every analysis builds its system from (:mod:`.schema`), read from a
model file (:mod:`.files`) or a ROSS rotor (:mod:`.ross`), or the paper's machine (:mod:`.paper`)."""

from .schema import ModelFileError, RotorModel

__all__ = ["ModelFileError", "RotorModel"]
