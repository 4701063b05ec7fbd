"""The model's parameter panel: one card per bearing station with its law's, ring's and support's values, each
editable (an edit makes the machine an edited model file: :meth:`MachineChoice.edit_bearing`).

Built from the model in force, rebuilt when the machine changes; empty (hidden) for the paper's machine, whose
knobs are the advanced parameters.
"""

from __future__ import annotations

import panel as pn

from rotor_core.elements.ring_laws import ring_spec_stiffness, ring_stiffness_text
from rotor_core.model.resolve import PAPER, resolve_model

from .machines import EDITABLE
from .text import plain, plain_markdown


def station_fields(station) -> list[tuple[str, str, str, str, int | None, float]]:
    """The editable values of a station: (part, field, label, unit, index, value); an (x, y) pair gives two,
    a speed-tabulated linear law none (its table is the file's)."""
    out = []
    for part, fields in EDITABLE.items():
        if part == "station":
            target = station
        elif part in ("ball", "linear", "rigid"):
            if part != station.law.kind:
                continue
            target = station.law
            if getattr(station.law, "speed_dependent", False):
                continue
        else:
            target = getattr(station, part)
        if target is None:
            continue
        for field, label, unit in fields:
            value = getattr(target, field)
            if value is None:
                continue
            if isinstance(value, tuple):
                if len(value) == 1:
                    out.append((part, field, label, unit, 0, float(value[0])))
                else:
                    out += [
                        (part, field, f"{label} {ax}", unit, i, float(v)) for i, (ax, v) in enumerate(zip("xy", value))
                    ]
            else:
                out.append((part, field, label, unit, None, float(value)))
    return out


def _summary(station) -> str:
    law = station.law
    if law.kind == "ball":
        what = f"{law.n_balls} balls, B_N {law.b_n:.4g}"
    elif getattr(law, "speed_dependent", False):
        what = f"{law.kind}, tabulated at {len(law.speeds_rad_s)} speeds"
    else:
        what = law.kind
    ring = f", {station.ring.law} ring" if station.ring else ", no ring"
    support = ", on a support" if station.support else ", on the ground"
    return f"{station.name}: node {station.node}, {what}{ring}{support}"


class BearingPanel(pn.viewable.Viewer):
    """Cards of the model's bearing stations, their values editable."""

    def __init__(self, session, **params) -> None:
        super().__init__(**params)
        self.session = session
        self._layout = pn.Column(css_classes=["w-bearings"], sizing_mode="stretch_width", margin=0)
        session.param.watch(lambda e: self._rebuild(), ["machine", "edit_refusals"])
        self._rebuild()

    def _rebuild(self) -> None:
        session = self.session
        if session.machine == PAPER:
            self._layout.objects = []
            self._layout.visible = False
            return
        model = resolve_model(session.machine)
        cards = []
        for station in model.bearings:
            inputs = []
            for part, field, label, unit, index, value in station_fields(station):
                box = pn.widgets.FloatInput(
                    label=f"{part} {label} [{unit}]",
                    value=value,
                    format="0.[000000]e+0",
                    sizing_mode="stretch_width",
                    css_classes=[f"w-bearing-{station.key}-{part}-{field}" + ("" if index is None else f"-{index}")],
                )
                box.param.watch(self._edit_callback(station.name, part, field, index, value), ["value"])
                inputs.append(box)
            if station.ring is not None:  # what the ring's stiffness_n_m means for its law, as numbers
                said = plain_markdown(ring_stiffness_text(ring_spec_stiffness(station.ring)))
                inputs.insert(0, pn.pane.Markdown(said, css_classes=[f"w-bearing-{station.key}-ring-stiffness"]))
            cards.append(pn.Card(*inputs, title=plain(_summary(station)), collapsed=True, sizing_mode="stretch_width"))
        self._layout.objects = [pn.pane.Markdown("### Bearings of the model"), *cards]
        self._layout.visible = True

    def _edit_callback(self, name: str, part: str, field: str, index: int | None, shown: float):
        def edited(event) -> None:
            if event.new is None or event.new == shown:
                return
            self.session.edit_bearing(name, part, field, event.new, index)

        return edited

    def __panel__(self):
        return self._layout
