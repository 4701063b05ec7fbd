"""A/B comparison in the page (issue 38 item 3): any finished result pinned as "A" (the single run, or any study
view's), drawn grey beneath what runs next ("B") in the same figures, with what differs between the two
configurations and B - A listed, and a comparison report of both.

The differences and the figures' overlay are rotor_core's (:mod:`rotor_core.model.diff`,
:mod:`rotor_core.analysis.compare`, :func:`rotor_core.report.compare.overlay`): the page, ``--compare`` on the
command line and the comparison report list the same things. A view pins by overlaying a copy of its own
figures' data at that moment onto themselves (the renderers named "pinned", removed when A is cleared or
replaced)."""

from __future__ import annotations

from rotor_core.analysis.compare import measure_rows
from rotor_core.analysis.measures import measure_keys
from rotor_core.model.diff import configuration_differences

from .loop import on_loop
from .text import plain_markdown

#: the run measures compared (the node's, absolute and relative to the foundation) and the run's settings
RUN_MEASURES = [*measure_keys(), "growth_rate_1_s"]
#: at most this many differences are listed in the page (the comparison report lists them all)
SHOWN_DIFFERENCES = 12


def unpin(fig) -> None:
    """Remove a figure's pinned renderers and their legend entry."""
    from bokeh.models import Legend

    fig.renderers = [r for r in fig.renderers if r.name != "pinned"]
    for legend in (x for x in fig.center + fig.right if isinstance(x, Legend)):
        legend.items = [i for i in legend.items if not any(r.name == "pinned" for r in i.renderers)]


def pin_figures(figures: list, pinned: bool, label: str, sources=None) -> None:
    """Each figure's pinned copy replaced by a copy of what it draws now (``pinned``; ``sources``: only what
    these sources hold), or removed."""
    from rotor_core.report.compare import overlay

    for fig in figures:
        unpin(fig)
        if pinned:
            overlay(fig, fig, label, sources)


def _value(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    text = str(v)
    return text if len(text) <= 48 else text[:45] + "..."


def differences_markdown(differences: list) -> str:
    """What differs between A and B, a line each (the first :data:`SHOWN_DIFFERENCES`)."""
    from .uploads import public

    differences = public(differences)  # an upload by its file name: no server path
    if not differences:
        return "Nothing differs between A and B: the same parameters and machine."
    lines = [
        f"- {plain_markdown(d['name'])}: A {plain_markdown(_value(d['a']))}, B {plain_markdown(_value(d['b']))}"
        for d in differences[:SHOWN_DIFFERENCES]
    ]
    if len(differences) > SHOWN_DIFFERENCES:
        lines.append(f"- and {len(differences) - SHOWN_DIFFERENCES} more (the comparison report lists them all)")
    return f"What differs ({len(differences)}):\n\n" + "\n".join(lines)


def measures_markdown(rows: list) -> str:
    """The measures as a Markdown table: A, B and B - A, motion in um."""
    if not rows:
        return ""
    out = ["| measure | A | B | B - A |", "|---|---|---|---|"]
    for m in rows:
        um = m["name"].endswith("_m")
        name, scale = (m["name"][:-2] + " [um]", 1e6) if um else (m["name"], 1.0)
        out.append(f"| {name} | {m['a'] * scale:.4g} | {m['b'] * scale:.4g} | {m['difference'] * scale:.4g} |")
    return "\n".join(out)


class RunComparison:
    """A part of :class:`rotor_dashboard.session.DashboardSession` (which declares its ``pin_job`` and
    ``comparison_text`` parameters): the single run pinned as A."""

    @on_loop
    def pin_run(self) -> str | None:
        """The run shown, finished, as A (the reason if there is none)."""
        done = self.last_done
        if done is None or self.running or self.last_result is None:
            self.comparison_text = "Nothing to pin yet: pin a finished run."
            return self.comparison_text
        self.pinned_run = dict(
            job=self.last_result_job,
            values=dict(self._run_values or self.rotor.values()),
            result=self.last_result,
            measures=done.steady.to_dict(),
        )
        self.pin_job += 1
        self.compare_run()
        return None

    @on_loop
    def clear_run_pin(self) -> None:
        self.pinned_run = None
        self.comparison_text = ""
        self.pin_job += 1

    def pinned_label(self) -> str:
        return f"A: run {self.pinned_run['job']}" if getattr(self, "pinned_run", None) else ""

    def compare_run(self) -> None:
        """A against the run shown (called at a pin and when a run ends)."""
        a = getattr(self, "pinned_run", None)
        done = self.last_done
        if a is None or done is None:
            return
        b_values = dict(self._run_values or self.rotor.values())
        differences = configuration_differences(a["values"], b_values)
        measures = measure_rows(a["measures"], done.steady.to_dict(), RUN_MEASURES)
        head = f"**A/B**: A is run {a['job']} (grey in the figures), B is run {self.last_result_job}."
        if self.last_result_job == a["job"]:
            head += " Change something and run: B is the next run."
        parts = (head, differences_markdown(differences), measures_markdown(measures))
        self.comparison_text = "\n\n".join(filter(None, parts))


def study_comparison_text(store) -> str:
    """A study view's A against its last study (B): what differs, and how many values both have."""
    from rotor_core.studies.report import study_comparison

    a, b = store.pinned, store.result
    if a is None:
        return ""
    head = f"**A/B**: A is study {store.pinned_job} (grey in the figures)"
    if b is None or store.job == store.pinned_job:
        return head + ". Change something and press Start: B is the next study."
    compared = study_comparison(a, b)
    shared = len(compared["difference_rows"])
    return "\n\n".join(
        (
            f"{head}, B is study {store.job}; B - A at the {shared} values both have is in the comparison report.",
            differences_markdown(compared["differences"]),
        )
    )
