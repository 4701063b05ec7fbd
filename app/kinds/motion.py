"""A foundation motion described in a study view: the environment view's motion, and the one the run-up,
frequency-response and bifurcation views put on top of their sine (issue 34 item 2: one foundation motion for
every view). The description is what :func:`rotor_core.environment.motion_from_spec` takes; the kinds a view
offers are its own (a steady study takes tones or random motion, a run-up a shock too, the environment view a
record as well)."""

from __future__ import annotations

import panel as pn
import param

#: the environment view's first PSD table: assets/environments/helicopter_like_psd.csv's (a stated, helicopter-like
#: profile, not a standard's), with the 4/rev and 8/rev tones of a 5.4 Hz main rotor on top
DEFAULT_PSD = "frequency_hz,psd_g2_hz\n10,0.002\n40,0.02\n300,0.02\n500,0.004\n"
DEFAULT_TONES = "21.6:2.66e-4,43.2:4.0e-5"
#: "none": the view's own sine alone (its motion field empty)
NONE = "none"

#: store field -> label, in the order the inputs are shown
FIELDS = {
    "motion_kind": "Foundation motion",
    "tones": "Tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],...",
    "psd_csv": "PSD table (CSV: frequency_hz,psd_g2_hz)",
    "seed": "Seed",
    "shock": "Shock SHAPE:PEAK_G:MS",
}
#: the motion's own inputs (the others are hidden): tones go on random motion too
APPLIES = {"tones": ("tones", "random"), "psd_csv": ("random",), "seed": ("random",), "shock": ("shock",)}
#: the fields a link carries (neither the PSD table nor an upload)
SHARED = ("motion_kind", "tones", "seed", "shock")
WIDGETS = {"psd_csv": lambda p, **kw: pn.widgets.TextAreaInput.from_param(p, height=120, **kw)}


def parameters(kinds: tuple, default: str) -> dict:
    """The store fields of a motion offering ``kinds`` (display values as typed)."""
    return dict(
        motion_kind=param.Selector(default=default, objects=list(kinds), doc="The kind of foundation motion"),
        tones=param.String(DEFAULT_TONES, doc="Tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],... (on random too)"),
        psd_csv=param.String(DEFAULT_PSD, doc="The acceleration PSD table (CSV: frequency_hz,psd_g2_hz)"),
        seed=param.Integer(1, bounds=(0, 2**31 - 1), doc="The random motion's seed"),
        shock=param.String("half-sine:20:11", doc="A shock SHAPE:PEAK_G:MS (half-sine or haversine)"),
    )


def applies(store, name: str, kinds: tuple) -> bool:
    """Whether the input of motion field ``name`` applies to the motion kind chosen."""
    return store.motion_kind in APPLIES.get(name, kinds)


def described(store) -> dict:
    """The motion the store's fields describe ({} for none); a record's path is the store's own (the
    environment view's upload)."""
    tones = store.tones.strip()
    kind = store.motion_kind
    if kind == NONE:
        return {}
    if kind == "tones":
        return {"tones": tones}
    if kind == "random":
        return {"psd_csv": store.psd_csv, "seed": int(store.seed), **({"tones": tones} if tones else {})}
    if kind == "shock":
        return {"shock": store.shock.strip()}
    if getattr(store, "record_path", ""):
        return {"record_path": store.record_path}
    raise ValueError("record: upload a recorded acceleration (CSV or NPZ) first")


class OnTop:
    """A study view whose kind puts a foundation motion on top of its own sine: the motion inputs after the
    view's own fields, and the spec's ``motion`` from them. Mixed in before :class:`~.base.KindView`; a view
    with its own ``parameters`` or ``form`` adds :meth:`motion_parameters` or ``motion=described(store)``."""

    motion_kinds: tuple = (NONE, "tones", "random")

    def motion_parameters(self) -> dict:
        return parameters(self.motion_kinds, NONE)

    def parameters(self) -> dict:
        return dict(super().parameters(), **self.motion_parameters())

    def applies(self, store, name: str | None) -> bool:
        if name not in FIELDS or name == "motion_kind":
            return True
        return store.motion_kind != NONE and applies(store, name, self.motion_kinds)

    def form(self, store) -> dict:
        own = {k: v for k, v in super().form(store).items() if k not in FIELDS}
        return dict(own, motion=described(store))

    def shared_fields(self) -> tuple:
        return tuple(f for f in self.own_fields if f not in FIELDS or f in SHARED)
