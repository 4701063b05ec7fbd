"""A finished study as the Python that runs it again (issue 38 item 5): the notebook API's code (:mod:`rotor_core.api`)
whose parameters are the study's to the last bit. The study views, the study report and ``StudyResult.snippet``
show it. Here, beside the kinds whose spec defaults it reads (``rotor_core.report.command_line`` writes the
single run's shell line and may not import the studies: the report package is below them)."""

from __future__ import annotations

from ..params import RotorParams
from ..report.command_line import shown_model, start_of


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

    from .engine import kind_of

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


def result_snippet(result: dict, model_arg: str | None = None) -> str:
    """:func:`study_snippet` of a finished study (its ``params`` and ``spec``)."""
    return study_snippet(RotorParams(**result["params"]), result["spec"], model_arg)
