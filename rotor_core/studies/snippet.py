"""A finished study as the Python that runs it again (issue 38 item 5): the notebook API's code (:mod:`rotor_core.api`)
whose parameters are the study's to the last bit. The study views, the study report and ``StudyResult.snippet``
show it. Here, beside the kinds whose spec defaults it reads (``rotor_core.report.command_line`` writes the
single run's shell line and may not import the studies: the report package is below them)."""

from __future__ import annotations

import json
import shlex

from ..params import RotorParams
from ..report.command_line import parameter_words, shown_model, start_of


def _differences(p: RotorParams, preset: str) -> dict:
    """The knobs of ``p`` that differ from where ``load_rotor(p.model, preset)`` starts (a model's own knobs
    left out: its file gives them, and the notebook API refuses them)."""
    from ..model.resolve import PAPER, unused_knobs

    start = start_of(preset, p.model).values()
    skip = {"model"} | (set() if p.model == PAPER else set(unused_knobs(p.values())))
    return {k: v for k, v in p.values().items() if k not in skip and v != start[k]}


def _closest_preset(p: RotorParams) -> str:
    """The preset ``p`` differs least from (the paper's on a tie)."""
    return min(sorted(RotorParams.PRESETS), key=lambda name: (len(_differences(p, name)), name != "paper"))


def _fields_given(spec: dict) -> dict:
    """A spec's fields a call must give: the range always, the rest where they are not the kind's defaults."""
    from dataclasses import MISSING
    from dataclasses import fields as spec_fields

    from .engine import kind_of

    defaults = {f.name: f.default for f in spec_fields(kind_of(spec["kind"]).spec) if f.default is not MISSING}
    return {k: v for k, v in spec.items() if k != "kind" and (k not in defaults or v != defaults[k])}


def field_text(value) -> str:
    """A spec field's value as ``rotor-core study --field NAME=TEXT`` reads it back (:func:`field_value`): JSON,
    but a text that JSON would read as something else (a number, true) stays plain text."""
    if isinstance(value, str):
        try:
            json.loads(value)
        except ValueError:
            return value
    return json.dumps(value)


def field_value(text: str):
    """The value of ``--field NAME=TEXT``: JSON (numbers, true/false, null, lists, objects), else the text."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def study_line(p: RotorParams, spec: dict, model_arg: str | None = None) -> str:
    """The shell command (``rotor-core study KIND``) that runs the study ``spec`` on ``p`` again, its parameters
    ``p``'s to the last bit and its fields the spec's (the same rows: ``--json`` prints them)."""
    from ..model.resolve import unused_knobs

    preset = _closest_preset(p)
    machine = model_arg or shown_model(p.model)
    words = ["rotor-core", "study", spec["kind"], *parameter_words(p, preset, machine, skip=unused_knobs(p.values()))]
    for name, value in _fields_given(spec).items():
        words += ["--field", f"{name}={field_text(value)}"]
    return " ".join(shlex.quote(w) for w in words)


def result_line(result: dict, model_arg: str | None = None) -> str:
    """:func:`study_line` of a finished study (its ``params`` and ``spec``)."""
    return study_line(RotorParams(**result["params"]), result["spec"], model_arg)


def study_snippet(p: RotorParams, spec: dict, model_arg: str | None = None) -> str:
    """Python (the notebook API, :mod:`rotor_core.api`) that runs the study ``spec`` (a spec's ``to_dict``) on
    ``p``: its parameters are ``p``'s to the last bit. The preset is the one ``p`` differs least from; every
    other difference is the operating point's (speed, unbalance, the foundation's sine) or its ``settings``.
    ``model_arg``: how the snippet names the model (default: a built-in by its name, a file by its name alone,
    to be run beside it: no server path is shown)."""
    preset = _closest_preset(p)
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
    fields = _fields_given(spec)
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


def result_snippet(result: dict, model_arg: str | None = None) -> str:
    """:func:`study_snippet` of a finished study (its ``params`` and ``spec``)."""
    return study_snippet(RotorParams(**result["params"]), result["spec"], model_arg)
