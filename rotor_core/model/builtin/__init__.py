"""Built-in models, by name: ``paper`` (the paper's machine, from the parameters) and the model files here:
``tail-rotor-driveline`` and ``paper-machine`` (the paper's machine as a file, its skew ring: one to extend)."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).parent
FILES = {"tail-rotor-driveline": HERE / "tail_rotor_driveline.toml", "paper-machine": HERE / "paper_machine.toml"}
NAMES = ("paper", *FILES)
