"""Command line: ``python -m rotor_core {modes,simulate,...}`` (also the ``rotor-core`` console script).

A thin layer over the Python API: each command parses and checks its flags, calls rotor_core and prints. Exit
status: 0 ran, 2 bad input (one line on stderr naming the parameter and its allowed range), 3 the simulation
diverged (its JSON is still printed), 1 an internal error, 130 Ctrl-C.

``parser`` (the flags), ``common`` (what every command shares), one module per group of commands (``machine``,
``runs``, ``study_commands``; ``environment_flags`` reads simulate's foundation-motion flags) and ``main``.
"""

from .main import console, main

__all__ = ["console", "main"]
