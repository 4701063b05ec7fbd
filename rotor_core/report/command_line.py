"""The command that reproduces a run from the command line (issue 38 item 6): the dashboard's single run as a
``rotor-core simulate`` line whose parameters are the run's, to the last bit. Here, not in :mod:`rotor_core.cli`,
because the dashboard shows it and never imports the command line (it writes the words; the CLI reads them).

Each parameter that differs from what the command would start from (the preset's value, or on a model what
binding the model gives: its mirrors, unbalance and ``[operating]`` table) becomes its flag, or ``--set
NAME=VALUE`` where it has none; floats are written with ``repr`` (Python reads back the same double).
"""

from __future__ import annotations

import shlex

from ..param_fields import flag_params
from ..params import RotorParams


def start_of(preset: str, model: str) -> RotorParams:
    """The parameters ``rotor-core simulate --preset P [--model M]`` starts from, before any other flag."""
    from ..model.resolve import PAPER, bind_model

    p = RotorParams.preset(preset)
    return p if model == PAPER else bind_model(p, model)


def simulate_line(
    p: RotorParams,
    preset: str,
    node: int,
    discard_s: float,
    duration_s: float,
    model_arg: str | None = None,
) -> str:
    """``rotor-core simulate ...`` running ``p`` at ``node`` with ``discard_s`` of lead-in and ``duration_s``
    analysed; ``model_arg``: how the command names the model (a file name beside it; default ``p.model``)."""
    words = ["rotor-core", "simulate", *parameter_words(p, preset, model_arg)]
    # the windows to 12 digits (0.6, not 0.6000000000000001): the step counts they round to are the same
    words += ["--node", str(node), "--discard", f"{discard_s:.12g}", "--duration", f"{duration_s:.12g}"]
    return " ".join(shlex.quote(w) for w in words)


def parameter_words(p: RotorParams, preset: str, model_arg: str | None = None, skip=()) -> list[str]:
    """The words that give a command ``p``'s parameters: ``--preset``, ``--model`` and a flag (or ``--set``) for
    each value that differs from where they start (:func:`start_of`); ``skip``: names left out (a model's
    unused paper knobs)."""
    start = start_of(preset, p.model).values()
    flags = {name: flag for flag, name in flag_params().items()}
    words = ["--preset", preset]
    if p.model != "paper":
        words += ["--model", model_arg or p.model]
    for name, value in p.values().items():
        if name == "model" or name in skip or value == start[name]:
            continue
        text = "none" if value is None else repr(value) if isinstance(value, float) else str(value)
        words += [flags[name], text] if name in flags else ["--set", f"{name}={text}"]
    return words


def shown_model(model: str) -> str:
    """How a command or snippet names a machine: "paper" or a built-in by its name, a file by its name alone."""
    from pathlib import Path

    from ..model.builtin import NAMES

    return model if model in NAMES else Path(model).name
