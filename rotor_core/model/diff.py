"""What differs between two configurations (issue 38 item 3): their parameters, and where both are model files,
their descriptions entry by entry (``bearings[fan end].law.stiffness_n_m``), so an A/B comparison lists every
change that made B, not just two file names."""

from __future__ import annotations

from dataclasses import asdict, is_dataclass

from ..analysis.compare import value_differences
from .resolve import PAPER, resolve_model, unused_knobs


def _flat(value, path: str, out: dict) -> None:
    """``value`` (a model's description: dicts, lists, numbers, text) as ``path -> leaf``; a list's entries by
    their ``name`` where they have one, else by index."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(v, f"{path}.{k}" if path else str(k), out)
    elif isinstance(value, (list, tuple)):
        names = [v.get("name") if isinstance(v, dict) else None for v in value]
        by_name = all(names) and len(set(names)) == len(names)
        for i, v in enumerate(value):
            _flat(v, f"{path}[{names[i] if by_name else i}]", out)
    else:
        out[path] = value


def model_differences(model_a, model_b) -> list[dict]:
    """Every entry of two :class:`~rotor_core.model.schema.RotorModel` descriptions that differs: ``{"name",
    "a", "b"}``, ``name`` the entry's path (where it was read from and its operating table left out: they are
    not the machine)."""
    flat = []
    for m in (model_a, model_b):
        d = asdict(m) if is_dataclass(m) else dict(m)
        d.pop("source", None)
        d.pop("operating", None)
        out: dict = {}
        _flat(d, "", out)
        flat.append(out)
    return value_differences(*flat)


def configuration_differences(values_a: dict, values_b: dict) -> list[dict]:
    """What differs between two runs' parameters (``RotorParams.values()`` or a result's ``params``): each
    parameter (a model's unused paper knobs left out), then, where both run model files, each entry of the two
    models' descriptions that differs (named ``model: PATH``)."""
    skip = unused_knobs(values_a) | unused_knobs(values_b)
    out = value_differences(values_a, values_b, skip=skip)
    ma, mb = values_a.get("model", PAPER), values_b.get("model", PAPER)
    if ma != PAPER and mb != PAPER and ma != mb:
        out += [dict(d, name=f"model: {d['name']}") for d in model_differences(resolve_model(ma), resolve_model(mb))]
    return out
