"""Built-in models, by name: ``paper`` (the paper's machine, from the parameters) and the model files here."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).parent
FILES = {"tail-rotor-driveline": HERE / "tail_rotor_driveline.toml"}
NAMES = ("paper", *FILES)
