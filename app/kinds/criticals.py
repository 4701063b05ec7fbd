"""The critical-speeds view (issue 38 item 1): each forward 1X critical against the operating band with its
amplification factor and API 617's required margin (the ``criticals`` command's table), and the unbalance
response beside it: Bode magnitude and phase and the polar plot at the first critical's antinode."""

from __future__ import annotations

import html

import panel as pn
import param

from rotor_core.report import study_figures as sf

from .base import KindView, register


def criticals_html(rows: list, meta: dict) -> str:
    """The criticals table, every cell escaped."""
    if not rows:
        return ""
    heads = ("speed [rpm]", "mode [Hz]", "damping ratio", "AF", "margin [%]", "required [%]", "verdict", "clearance")
    body = []
    for r in rows:
        af = r["amplification_factor"]
        cells = (
            f"{r['speed_rpm']:.0f}",
            f"{r['mode_hz']:.2f}",
            f"{r['damping_ratio']:.4f}",
            "-" if af is None else f"{af:.3g}",
            f"{r['separation_margin_pct']:.1f}",
            f"{r['required_margin_pct']:.1f}",
            "passes" if r["passes"] else "FAILS" + (" (inside the band)" if r["separation_margin_pct"] < 0 else ""),
            "passes" if r["clearance_passes"] else "FAILS",
        )
        body.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    head = "".join(f"<th>{h}</th>" for h in heads)
    rule = html.escape(
        f"{meta['standard']}; unbalance {meta['unbalance_kgm'] * 1e6:.4g} g mm ({meta['unbalance_rule']})"
    )
    return f"<p><b>Critical speeds</b> ({rule})</p><table class='rotor-table'><tr>{head}</tr>{''.join(body)}</table>"


@register
class CriticalsView(KindView):
    kind = "criticals"
    view_name = "critical speeds"
    title = "Critical speeds against the operating band (API 617 margins) and the unbalance response"
    help = (
        "Each forward mode's crossing with 1X up to the top speed is a critical speed; its amplification factor "
        "comes from the unbalance response at its mode's antinode (half-power method), its separation margin from "
        "the operating band, and API 617 requires a margin for that factor (rotor_core/analysis/margins.py). The "
        "unbalance is API's 6350 W / N g mm unless a balance grade or an amount is given. Below: the Bode magnitude "
        "and phase and the polar plot at the first critical's antinode."
    )
    fields = {
        "start": "Band from [rpm]",
        "stop": "Band to [rpm]",
        "n": "Speeds of the Bode sweep",
        "to_rpm": "Top speed [rpm] (0: 1.5 x the band's top)",
        "grade": "Balance grade G [mm/s] (0: API's unbalance)",
    }
    defaults = {"start": 3800.0, "stop": 4600.0, "n": 161}

    def parameters(self) -> dict:
        return dict(
            to_rpm=param.Number(0.0, bounds=(0.0, 60000.0), doc="The highest speed searched [rpm] (0: 1.5 x top)"),
            grade=param.Number(0.0, bounds=(0.0, 4000.0), doc="ISO 21940-11 balance grade [mm/s] (0: API 617's)"),
        )

    def form(self, store) -> dict:
        return dict(
            to_rpm=float(store.to_rpm) or None,
            grade_mm_s=float(store.grade) or None,
        )

    def sources(self) -> dict:
        return {
            "bode_src": ("bode", sf.bode_columns(None)),
            "crit_src": ("criticals", sf.criticals_columns([], None)),
            "band_src": ("band", dict(lo=[0.0], hi=[0.0])),
        }

    def started(self, store, e) -> None:
        store.band_src.data = dict(lo=[float(store.start)], hi=[float(store.stop)])

    def done(self, store, e) -> None:
        meta = e.result["meta"]
        store.bode_src.data = sf.bode_columns(meta)
        store.crit_src.data = sf.criticals_columns(e.result["rows"], meta)
        store.band_src.data = dict(lo=[meta["band_rpm"][0]], hi=[meta["band_rpm"][1]])

    def what(self, result: dict) -> str:
        return f"{len(result['rows'])} critical speeds"

    def figures(self, view) -> list:
        s = view.store
        return sf.bode_plots(s.bode_src, s.crit_src, (0.0, 0.0), band_src=s.band_src, sizing_mode="stretch_width")

    def extra_panes(self, view) -> list:
        store = view.store
        return [
            pn.pane.HTML(
                pn.bind(
                    lambda summary: criticals_html(store.result["rows"], store.meta) if store.result else "",
                    store.param.summary,
                ),
                sizing_mode="stretch_width",
                css_classes=["w-criticals-table"],
            )
        ]
