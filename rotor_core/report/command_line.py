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
    start = start_of(preset, p.model)
    flags = {name: flag for flag, name in flag_params().items()}
    words = ["rotor-core", "simulate", "--preset", preset]
    if p.model != "paper":
        words += ["--model", model_arg or p.model]
    for name, value in p.values().items():
        if name == "model" or value == start.values()[name]:
            continue
        text = repr(value) if isinstance(value, float) else str(value)
        if value is None:
            text = "none"
        words += [flags[name], text] if name in flags else ["--set", f"{name}={text}"]
    # the windows to 12 digits (0.6, not 0.6000000000000001): the step counts they round to are the same
    words += ["--node", str(node), "--discard", f"{discard_s:.12g}", "--duration", f"{duration_s:.12g}"]
    return " ".join(shlex.quote(w) for w in words)


def _differences(p: RotorParams, preset: str) -> dict:
    """The knobs of ``p`` that differ from where ``load_rotor(p.model, preset)`` starts (a model's own knobs
    left out: its file gives them, and the notebook API refuses them)."""
    from ..model.resolve import PAPER, unused_knobs

    start = start_of(preset, p.model).values()
    skip = {"model"} | (set() if p.model == PAPER else set(unused_knobs(p.values())))
    return {k: v for k, v in p.values().items() if k not in skip and v != start[k]}


def study_snippet(p: RotorParams, spec: dict, model_arg: str | None = None) -> str:
    """Python (the notebook API, :mod:`rotor_core.api`) that runs the study ``spec`` (a spec's ``to_dict``) on
    ``p``: its parameters are ``p``'s to the last bit. The preset is the one ``p`` differs least from; every
    other difference is the operating point's (speed, unbalance, the foundation's sine) or its ``settings``.
    ``model_arg``: how the snippet names the model (default: a built-in by its name, a file by its name alone,
    to be run beside it: no server path is shown)."""
    presets = sorted(RotorParams.PRESETS)
    preset = min(presets, key=lambda name: (len(_differences(p, name)), name != "paper"))
    diff = _differences(p, preset)
    args = []
    for name in ("speed_rpm", "unbalance_kgm"):
        if name in diff:
            args.append(f"{name}={diff.pop(name)!r}")
    sine = ("base_frequency_hz", "base_amplitude_m", "base_direction")
    if any(k in diff for k in sine) and p.base_amplitude_m > 0:
        for k in sine:
            diff.pop(k, None)
        args.append(f"base=rc.sine({p.base_frequency_hz!r}, {p.base_amplitude_m!r}, {p.base_direction!r})")
    elif "base_amplitude_m" in diff:  # off: the frequency and direction, where they differ, stay settings
        diff.pop("base_amplitude_m")
        args.append('base="none"')
    if diff:
        args.append(f"settings={diff!r}")
    from dataclasses import MISSING
    from dataclasses import fields as spec_fields

    from ..studies import kind_of

    defaults = {f.name: f.default for f in spec_fields(kind_of(spec["kind"]).spec) if f.default is not MISSING}
    # the range always, the rest where it is not the spec's default
    fields = {k: v for k, v in spec.items() if k != "kind" and (k not in defaults or v != defaults[k])}
    machine = model_arg or shown_model(p.model)
    load = f"rc.load_rotor({machine!r}" + (f", preset={preset!r})" if preset != "paper" else ")")
    return "\n".join(
        [
            "import rotor_core as rc",
            "",
            f"rotor = {load}",
            f"op = rc.OperatingPoint({', '.join(args)})",
            f"result = rotor.study({spec['kind']!r}, op, " + ", ".join(f"{k}={v!r}" for k, v in fields.items()) + ")",
        ]
    )


def shown_model(model: str) -> str:
    """How a command or snippet names a machine: "paper" or a built-in by its name, a file by its name alone."""
    from pathlib import Path

    from ..model.builtin import NAMES

    return model if model in NAMES else Path(model).name


def result_snippet(result: dict, model_arg: str | None = None) -> str:
    """:func:`study_snippet` of a finished study (its ``params`` and ``spec``)."""
    return study_snippet(RotorParams(**result["params"]), result["spec"], model_arg)
