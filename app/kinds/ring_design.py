"""The ring designer's view (issue 38 item 4): every damping ring's k1 and loss factor searched within bounds for
the least worst response over a band of the foundation's sine, stable throughout (``rotor-core design-rings``,
:mod:`rotor_core.studies.ring_design`); its evaluations drawn as they come, the Pareto front and the best design,
which downloads as a model file that extends the machine."""

from __future__ import annotations

import panel as pn
import param

from rotor_core.report import study_figures as sf

from . import motion as mo
from .base import KindView, register

#: the law selector's entry that keeps each ring's own law
OWN_LAW = "each ring's own"


def _laws() -> list[str]:
    from rotor_core.elements.ring_laws import RING_LAWS

    return [OWN_LAW, *RING_LAWS]


@register
class RingDesignView(mo.OnTop, KindView):
    kind = "ring-design"
    view_name = "ring designer"
    title = "Ring designer: the rings' stiffness and loss factor for the least worst response"
    help = (
        "Every damping ring of the machine on the left gets one k1 and loss factor, searched within the bounds: "
        "a grid first (stiffness log-spaced), then Nelder-Mead from its best cell. Each candidate is the model "
        "with its rings replaced and its harmonic-balance curve over the band of the base sine (amplitude and "
        "direction from the left); it counts only where every point converged and is stable (Hill's method). "
        "Shown: each evaluation (circle: feasible, x: a point unstable or unsolved) against k1, coloured by loss "
        "factor, the Pareto front (a stiffer ring sags less), the baseline (dashed) and the best (star). Not "
        "searched: each ring on its own, the supports, the clearance-open fraction, flight motion beyond tones on "
        "top of the sine. Needs a model "
        "(a built-in or an uploaded file; the paper's machine as a file is paper-machine, which an upload can "
        "extend)."
    )
    fields = {
        "start": "Band from [Hz]",
        "stop": "Band to [Hz]",
        "n": "Points on each curve",
        "stiffness_min_n_m": "k1 from [N/m]",
        "stiffness_max_n_m": "k1 to [N/m]",
        "loss_min": "Loss factor from",
        "loss_max": "Loss factor to",
        "n_stiffness": "Grid: stiffnesses",
        "n_loss": "Grid: loss factors",
        "refine_evaluations": "Nelder-Mead evaluations after the grid",
        "objective": "Objective",
        "law": "Rings' law",
        **mo.FIELDS,
    }
    defaults = {"start": 10.0, "stop": 300.0, "n": 12}
    widgets = mo.WIDGETS
    motion_kinds = (mo.NONE, "tones")  # the harmonic balance's: each tone a base frequency of the lattice

    def parameters(self) -> dict:
        return dict(
            stiffness_min_n_m=param.Number(3e5, bounds=(1.0, 1e10), doc="The rings' k1 lower bound [N/m]"),
            stiffness_max_n_m=param.Number(3e6, bounds=(1.0, 1e10), doc="The rings' k1 upper bound [N/m]"),
            loss_min=param.Number(0.05, bounds=(0.0, 2.0), doc="The loss factor's lower bound"),
            loss_max=param.Number(0.5, bounds=(0.0, 2.0), doc="The loss factor's upper bound"),
            n_stiffness=param.Integer(3, bounds=(1, 20), doc="Stiffnesses on the grid"),
            n_loss=param.Integer(3, bounds=(1, 20), doc="Loss factors on the grid"),
            refine_evaluations=param.Integer(6, bounds=(0, 200), doc="Nelder-Mead evaluations after the grid"),
            objective=param.Selector(
                default="transmissibility", objects=["transmissibility", "response"], doc="What is minimised"
            ),
            law=param.Selector(default=OWN_LAW, objects=_laws(), doc="The rings' law in the design"),
            **self.motion_parameters(),
        )

    def form(self, store) -> dict:
        fields = {name: getattr(store, name) for name in self.own_fields if name not in mo.FIELDS}
        fields["law"] = None if store.law == OWN_LAW else store.law
        return dict(fields, motion=mo.described(store))

    def what(self, result: dict) -> str:
        return f"{len(result['rows']) - 1} candidates and the baseline"

    def extra_panes(self, view) -> list:
        """The evaluations' figure, drawn again as they come (its colour scale spans the loss factors seen)."""
        from rotor_core.studies.ring_design import pareto_front

        store = view.store
        pane = pn.pane.Bokeh(sizing_mode="stretch_width", css_classes=["w-ring-design-plot"])

        def redraw(event=None) -> None:
            rows = store.rows
            if store.result is not None:
                meta = store.result["meta"]
            elif rows:  # so far: the front and the best of the feasible candidates seen
                seen = [r for r in rows if r["stage"] != "baseline"]
                feasible = [r for r in seen if r["feasible"]]
                meta = dict(
                    objective=store.objective,
                    baseline=rows[0],
                    front=pareto_front(seen),
                    best=min(feasible, key=lambda r: r["objective"]) if feasible else None,
                )
            else:
                pane.object = None
                return
            pane.object = sf.ring_design_plot(rows, meta, sizing_mode="stretch_width")

        store.param.watch(redraw, ["points", "summary"])

        return [pane]

    def downloads(self, store) -> list:
        def write_design(path: str) -> None:
            from rotor_core.atomic import atomic_open

            from .. import uploads

            text = (store.result or {}).get("meta", {}).get("design_text")
            if not text:
                raise LookupError("no feasible design yet: run the designer (a design needs a stable candidate)")
            with atomic_open(path, "w", encoding="utf-8") as fh:  # its extends: an upload by its file name
                fh.write(uploads.scrub_text(text))

        return [("Best design (model file, TOML)", "w-ring-design-file", write_design, "rotor_ring_design.toml")]
