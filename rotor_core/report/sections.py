"""The report's sections: for each of the paper's figures, what the paper says (:mod:`rotor_core.paper`) beside
what this model gave, as sentences computed from the study data they describe, and the plots.

Every number or verdict in a sentence here comes from the cases passed in; explanations (what a ring law does
by construction) appear only when the computed verdict they explain is present.
"""

from __future__ import annotations

import html
import math

import numpy as np

from .. import paper
from ..analysis import response_peaks
from .figures import (
    COLORS,
    TOOLS,
    _bk,
    campbell_plot,
    case_orbit,
    case_spectrum,
    div,
    grid,
    least_damping_plot,
    source,
    table_columns,
    tone_datatable,
)


def section(title: str, paper_says: str, ours: str, *blocks, cases=None):
    """A report section; ``cases``: the study's cases, whose assumptions (ring, Rayleigh ratio, imperfection,
    B_N) are listed under the title."""
    _, _, layouts = _bk()
    used = list(dict.fromkeys(c["assumptions"] for c in cases or [] if c.get("assumptions")))
    head = div(
        f"<h2>{html.escape(title)}</h2>"
        + (f"<p><b>Assumptions:</b> {html.escape('; '.join(used))}.</p>" if used else "")
        + f"<p><b>Paper reports:</b> {html.escape(paper_says)}</p>"
        f"<p><b>This model gives:</b> {html.escape(ours)}</p>"
    )
    return layouts.column(head, *blocks)


def by_ring(cases, ring):
    return [c for c in cases if c.get("ring_model") == ring]


def rings_of(cases) -> list[str]:
    return list(dict.fromkeys(c.get("ring_model") for c in cases if c.get("ring_model")))


def diverged_count(cases) -> int:
    return sum(1 for c in cases if c.get("diverged"))


def _pct(v) -> str:
    return f"{100 * v:.2g}%"


def _assumptions(c) -> str:
    xi = c.get("rayleigh_xi")
    return f"Rayleigh xi = {_pct(xi[0])}" if xi else ""


# ---------------------------------------------------------------------------------------------- modes
def modes_section(modes: dict):
    parts, figs = [], []
    for preset, m in modes.items():
        s = m["summary"]
        cc = s["closed_clearance"]
        unstable = s["closed_clearance"]["unstable_modes"]
        text = (
            f"{preset} preset ({s['ring_model']} ring, B_N = {s['b_n']:g}, geometry gives "
            f"{s['b_n_geometric']:.3f}; Rayleigh xi = {_pct(s['rayleigh_xi'][0])} at the shaft's pinned-pinned "
            f"{s['rayleigh']['f1_hz']:.0f} and {s['rayleigh']['f2_hz']:.0f} Hz): first natural frequency "
            f"{s['first_natural_hz']:.1f} Hz about the static equilibrium, "
            f"{cc['frequencies_hz'][0]:.1f} Hz with the clearance closed (bearings isotropic at "
            f"{cc['bearing_stiffness_n_m']:.3g} N/m); static equilibrium "
            f"{'stable' if s['stable'] else 'UNSTABLE'}, clearance closed "
            + (
                "stable"
                if not unstable
                else "UNSTABLE: "
                + ", ".join(f"{u['whirl']} {u['freq_hz']:.1f} Hz (zeta {u['damping_ratio']:.3f})" for u in unstable)
            )
        )
        if unstable and s["ring_model"] == "skew" and all(u["whirl"] == "backward" for u in unstable):
            text += (
                ". Every growing mode whirls backward: the skew ring (eq. 10) is circulatory, it takes energy "
                "out of forward whirl and feeds backward whirl"
            )
        est = m.get("two_spring_estimate_hz")
        if est:
            text += (
                f". A two-spring estimate (rigid rotor of {m['rotor_mass_kg']:.1f} kg on two rings in series with "
                f"the {s['rayleigh']['f1_hz']:.0f} Hz bending mode) gives {est:.1f} Hz"
            )
        parts.append(text)
        c = m["campbell"]
        figs.append((campbell_plot(c, f"Campbell diagram, {s['ring_model']} ring"), least_damping_plot(c)))
        cross = (
            f"{preset}: 1X at "
            + (", ".join(f"{k['speed_rpm']:.0f}" for k in c["crossings_1x"][:4]) or "none")
            + " rpm, VC at "
            + (", ".join(f"{k['speed_rpm']:.0f}" for k in c["crossings_vc"][:4]) or "none")
            + " rpm"
        )
        parts.append(f"critical speeds ({cross})")
    _, _, layouts = _bk()
    return section(
        "Natural frequencies, stability and Campbell diagram",
        paper.CLAIMS["modes"],
        "; ".join(parts) + ".",
        layouts.row(*[layouts.column(a, b) for a, b in figs]),
    )


# ---------------------------------------------------------------------------------------------- Fig. 6
def fig6_section(cases, settle_tol: float = 0.01):
    plotting, _, layouts = _bk()
    blocks, texts = [], []
    for c in cases:
        if c.get("status") != "ok":
            texts.append(f"{c['key']} ({c.get('ring_model')} ring): {c.get('status')}")
            continue
        fig = plotting.figure(
            title=f"X waveform, {c['key']} ({c['ring_model']} ring)",
            width=540,
            height=220,
            x_axis_label="t [s]",
            y_axis_label="x - mean [um]",
            tools=TOOLS,
        )
        fig.line(np.asarray(c["t"]), (np.asarray(c["x"]) - c["x_mean"]) * 1e6, color=COLORS[0])
        f_vc = c["f_vc_hz"]
        blocks.append(
            layouts.row(fig, case_spectrum(c, "x", 520, 220, [(f_vc * k, f"{k} f_vc") for k in (1, 2, 3, 4)]))
        )
        top = sorted(c["peaks_x"], key=lambda p: -p["amplitude"])[:4]
        change = c["settle_change"]
        periodic = (
            f"periodic (successive windows differ {_pct(change)})"
            if change <= settle_tol
            else f"not periodic: successive windows differ by {_pct(change)}"
        )
        texts.append(
            f"{c['key']} ({c['ring_model']} ring, {_assumptions(c)}): X p-p {c['pp_x_m'] * 1e6:.2f} um, "
            "largest tones "
            + ", ".join(f"{p['freq_hz']:.1f} Hz ({p['freq_hz'] / f_vc:.2f} f_vc)" for p in top)
            + f"; {periodic}"
        )
    return section(
        "Fig. 6: VC vibration at 300 rpm", paper.CLAIMS["fig6"], "; ".join(texts) + ".", *blocks, cases=cases
    )


# ---------------------------------------------------------------------------------------------- Fig. 7
def fig7_section(cases, modes: dict):
    plotting, models, layouts = _bk()
    figs, lines = [], []
    reference = [c for c in cases if c.get("ring_model") == "none"]
    for ring in [r for r in rings_of(cases) if r != "none"]:
        fig = plotting.figure(
            title=f"run-up with unbalance, {ring} ring",
            width=540,
            height=320,
            x_axis_label="speed [rpm]",
            y_axis_label="Y single amplitude [um]",
            tools=TOOLS + ",hover",
        )
        shown = by_ring(cases, ring) + reference
        bounded = [float(np.max(c["amp_y_m"])) for c in shown if not c.get("diverged") and len(c.get("amp_y_m", []))]
        if bounded:  # a diverging curve would flatten the others: cap the view, the text says where it went
            fig.y_range = models.Range1d(0, 1.3 * max(bounded) * 1e6)
        for i, c in enumerate(shown):
            if len(c.get("speed_rpm", [])):
                fig.line(
                    np.asarray(c["speed_rpm"]),
                    np.asarray(c["amp_y_m"]) * 1e6,
                    color=COLORS[i % 8],
                    legend_label=c["key"],
                )
        fig.legend.location = "top_right"
        figs.append(fig)
    crossings = {preset: m["campbell"]["crossings_1x"] for preset, m in modes.items()}
    ring_preset = {m["summary"]["ring_model"]: preset for preset, m in modes.items()}
    for c in cases:
        pk = c["peaks"][0] if c.get("peaks") else None
        if c.get("diverged"):
            outcome = f"diverged at {c['diverged_at_s']:.2f} s ({c['divergence_speed_rpm']:.0f} rpm)"
        elif pk:
            outcome = f"largest peak {pk['amplitude_m'] * 1e6:.2f} um at {pk['speed_rpm']:.0f} rpm"
            cr = crossings.get(ring_preset.get(c["ring_model"]), [])
            if cr:
                near = min(cr, key=lambda k: abs(k["speed_rpm"] - pk["speed_rpm"]))
                outcome += (
                    f" (nearest steady 1X critical speed {near['speed_rpm']:.0f} rpm, "
                    f"{100 * (pk['speed_rpm'] / near['speed_rpm'] - 1):+.1f}%)"
                )
        else:
            outcome = "no peak"
        lines.append(f"{c['key']} ({c['ring_model']} ring): {outcome}")
    none = modes.get("no ring")
    if none:
        cr = none["campbell"]["crossings_1x"]
        lines.append(
            f"without the ring the first natural frequency is {none['summary']['first_natural_hz']:.0f} Hz"
            + (f", met by 1X at {cr[0]['speed_rpm']:.0f} rpm" if cr else ", not met by 1X in the range")
        )
    return section(
        "Fig. 7: run-up with and without the damping ring",
        paper.CLAIMS["fig7"],
        "; ".join(dict.fromkeys(lines)) + ".",
        layouts.row(*figs),
        cases=cases,
    )


# ---------------------------------------------------------------------------------------------- Fig. 8
def fig8_section(cases, modes: dict):
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title="unbalance response vs speed",
        width=760,
        height=340,
        x_axis_label="speed [rpm]",
        y_axis_label="single amplitude [um]",
        y_axis_type="log",
        tools=TOOLS + ",hover",
    )
    texts = []
    ring_preset = {m["summary"]["ring_model"]: preset for preset, m in modes.items()}
    for i, ring in enumerate(rings_of(cases)):
        cs = sorted(by_ring(cases, ring), key=lambda c: c["overrides"]["speed_rpm"])
        s = np.array([c["overrides"]["speed_rpm"] for c in cs])
        ay = np.array([c.get("pp_y_m", math.nan) / 2 for c in cs])
        ax = np.array([c.get("pp_x_m", math.nan) / 2 for c in cs])
        fig.line(s, ay * 1e6, color=COLORS[2 * i], legend_label=f"Y, {ring}")
        fig.line(s, ax * 1e6, color=COLORS[2 * i + 1], line_dash="dashed", legend_label=f"X, {ring}")
        ok = np.isfinite(ay)
        pk = response_peaks(s[ok], ay[ok]) if ok.sum() > 2 else []
        camp = modes.get(ring_preset.get(ring), {}).get("campbell", {})
        cr = (
            [
                k["speed_rpm"]
                for k in camp.get("crossings_1x", []) + camp.get("crossings_vc", [])
                if s.min() <= k["speed_rpm"] <= s.max()
            ]
            if len(s)
            else []
        )
        texts.append(
            f"{ring} ring: peaks at "
            + (", ".join(f"{p['speed_rpm']:.0f}" for p in pk[:3]) or "none")
            + " rpm"
            + (f" (Campbell crossings in range: {', '.join(f'{c:.0f}' for c in sorted(cr))} rpm)" if cr else "")
            + (f", {diverged_count(cs)} speeds diverged" if diverged_count(cs) else "")
        )
    for x, lab in (
        (paper.VC_PEAK_RPM, f"paper VC {paper.VC_PEAK_RPM:.0f}"),
        (paper.UNBALANCE_PEAK_RPM, f"paper 1X {paper.UNBALANCE_PEAK_RPM:.0f}"),
    ):
        fig.add_layout(models.Span(location=x, dimension="height", line_dash="dotted", line_color="#999"))
        fig.add_layout(models.Label(x=x, y=10, y_units="screen", text=lab, text_font_size="8pt"))
    fig.legend.location = "top_right"
    return section(
        "Fig. 8: unbalance response vs speed", paper.CLAIMS["fig8"], "; ".join(texts) + ".", fig, cases=cases
    )


# ---------------------------------------------------------------------------------------------- orbit grids
def orbit_grid_section(title, claim_key, cases, spectra=False, ncols=4):
    blocks = []
    for ring in rings_of(cases):
        cs = by_ring(cases, ring)
        blocks.append(grid([case_orbit(c) for c in cs], ncols))
        if spectra:
            figs = []
            for c in cs:
                marks = [(c.get("f_vc_hz", paper.F_VC_HZ_4200_RPM), "f_vc")]
                if c["overrides"].get("base_amplitude_m", 0) > 0:
                    marks.append((c["overrides"].get("base_frequency_hz", 0), "f_base"))
                figs += [case_spectrum(c, "x", 330, 200, marks), case_spectrum(c, "y", 330, 200, marks)]
            blocks.append(grid(figs, 4))
    texts = []
    for ring in rings_of(cases):
        cs = by_ring(cases, ring)
        ok = [c for c in cs if c.get("status") == "ok"]
        texts.append(
            f"{ring} ring: {diverged_count(cs)} of {len(cs)} cases diverged"
            + (
                "; " + "; ".join(f"{c['key']}: p-p x {c['pp_x_m'] * 1e6:.2f}, y {c['pp_y_m'] * 1e6:.1f} um" for c in ok)
                if ok
                else ""
            )
            + _hb_orbit_text(cs)
        )
    table = bearing_table(cases)
    if table is not None:
        blocks.append(table)
    return section(title, paper.CLAIMS[claim_key], ". ".join(texts) + ".", *blocks, cases=cases)


def _hb_orbit_text(cases) -> str:
    """What the harmonic-balance orbits drawn with the cases show, as computed: p-p y against the time
    simulation's, the unstable ones, the ones with no solution."""
    with_hb = [c for c in cases if "hb_converged" in c]
    if not with_hb:
        return ""
    parts = []
    both = [c for c in with_hb if c.get("status") == "ok" and "hb_pp_y_m" in c and c.get("pp_y_m", 0) > 0]
    if both:
        diffs = [100 * abs(c["hb_pp_y_m"] - c["pp_y_m"]) / c["pp_y_m"] for c in both]
        parts.append(
            f"harmonic balance (black) p-p y within {max(diffs):.2g}% of the time simulation's ({len(both)} cases)"
        )
    unstable = [c["key"] for c in with_hb if c.get("hb_converged") and not c.get("hb_stable", True)]
    if unstable:
        parts.append(f"unstable by Hill's method (dashed): {', '.join(unstable)}")
    missing = [c["key"] for c in with_hb if not c.get("hb_converged")]
    if missing:
        parts.append(f"no harmonic-balance solution (Newton did not converge): {', '.join(missing)}")
    return "; " + "; ".join(parts)


def bearing_table(cases):
    """Peak-to-peak and strongest tone at the bearing nodes (shaft ends) beside midspan, per bounded case:
    the ends can whirl where midspan barely moves (the skew ring's f_vc/2 conical whirl)."""
    rows = []
    for c in cases:
        if c.get("status") != "ok" or not c.get("bearings"):
            continue
        cells = [
            html.escape(f"{c['key']} ({c.get('ring_model')})"),
            f"{c['pp_x_m'] * 1e6:.2f}",
            f"{c['pp_y_m'] * 1e6:.2f}",
        ]
        for b in c["bearings"][:1]:  # the two ends are alike (symmetric model): the left one
            tone = max(b["peaks_x"] + b["peaks_y"], key=lambda pk: pk["amplitude_m"], default=None)
            cells += [
                f"{b['pp_x_m'] * 1e6:.2f}",
                f"{b['pp_y_m'] * 1e6:.2f}",
                f"{tone['freq_hz']:.1f} Hz, {tone['amplitude_m'] * 1e6:.3g} um" if tone else "-",
            ]
        rows.append("<tr>" + "".join(f"<td>{v}</td>" for v in cells) + "</tr>")
    if not rows:
        return None
    head = (
        "<tr><th>case</th><th>midspan p-p X [um]</th><th>midspan p-p Y [um]</th><th>bearing node p-p X [um]</th>"
        "<th>bearing node p-p Y [um]</th><th>strongest tone at the bearing node</th></tr>"
    )
    return div(
        "<h3>At the bearing nodes (shaft end, node 0)</h3><table border=1 cellpadding=3>"
        + head
        + "".join(rows)
        + "</table>"
    )


# ---------------------------------------------------------------------------------------------- Table 1
def table1_section(cases):
    _, _, layouts = _bk()
    blocks, found = [], []
    for fb in paper.TABLE1:
        row_blocks = []
        for ring in rings_of(cases):
            c = next(
                (
                    c
                    for c in by_ring(cases, ring)
                    if c["overrides"].get("base_frequency_hz") == fb and c["overrides"].get("base_amplitude_m", 0) > 0
                ),
                None,
            )
            if c is None:
                continue
            label = f"<b>f_base = {fb} Hz, {html.escape(c.get('assumptions') or ring + ' ring')}</b>"
            if c.get("status") != "ok":
                when = c.get("diverged_at_s")
                row_blocks.append(
                    div(
                        label
                        + (f": diverged at {when:.3f} s" if when is not None else f": {c['status']}")
                        + ", no steady spectrum",
                        540,
                    )
                )
                continue
            tab = c.get("combination_table", [])
            explained = sum(1 for r in tab if r["relation"])
            row_blocks.append(
                layouts.column(
                    div(label + f": {explained} of {len(tab)} peaks explained", 540),
                    tone_datatable(source(**table_columns(tab))),
                )
            )
            for f_paper, rel in paper.TABLE1[fb]:
                hits = [r for r in tab if r["relation"] == rel]
                got = min(hits, key=lambda r: abs(r["freq_hz"] - f_paper)) if hits else None
                found.append(
                    f"{fb} Hz {ring}: {f_paper:g} ({rel}) -> "
                    + (f"{got['freq_hz']:.1f} Hz" if got else "not among the peaks")
                )
        if row_blocks:
            blocks.append(div(f"<p>Paper, f_base = {fb} Hz: {paper.table1_text(fb)}</p>"))
            blocks.append(layouts.row(*row_blocks))
    return section(
        "Table 1: combination-resonance tones",
        paper.CLAIMS["table1"],
        "each spectral peak labelled with the simplest |m f_base + n f_vc| within the frequency resolution. "
        "The paper's tones, found here: " + "; ".join(found) + ".",
        *blocks,
        cases=cases,
    )


# ---------------------------------------------------------------------------------------------- Figs. 11 and 14
def ratio_figures(cases, x_key, group_key, x_label, title, metric="transmissibility_y", curves=()):
    """Per ring, the time simulations' points against x_key, one line per group_key value; ``curves``: the
    harmonic-balance curves of the same groups (``studies.run_frc_case``), drawn wide and pale beneath them,
    dashed where unstable."""
    plotting, _, _ = _bk()
    figs = []
    y_label = (
        "transmissibility p-p / (2A)"
        if metric == "transmissibility_y"
        else "the paper's amplitude ratio (to the fixed-foundation p-p)"
    )
    for ring in rings_of(cases):
        cs = [c for c in by_ring(cases, ring) if c["overrides"].get("base_amplitude_m", 0) > 0]
        fig = plotting.figure(
            title=f"{title}, {ring} ring",
            width=540,
            height=320,
            x_axis_label=x_label,
            y_axis_label=y_label,
            tools=TOOLS + ",hover",
        )
        for i, g in enumerate(sorted({c["overrides"][group_key] for c in cs})):
            pts = sorted([c for c in cs if c["overrides"].get(group_key) == g], key=lambda c: c["overrides"][x_key])
            xs = np.array([c["overrides"][x_key] for c in pts])
            tr = np.array([c.get(metric, math.nan) for c in pts], dtype=float)
            lab = f"{group_key.replace('base_', '').replace('_m', '').replace('_hz', '')} {g:g}"
            fig.line(xs, tr, color=COLORS[i % 8], legend_label=lab)
            fig.scatter(xs, tr, color=COLORS[i % 8], size=4, legend_label=lab)
            bad = [c["overrides"][x_key] for c in pts if c.get("status") != "ok"]
            if bad:
                fig.scatter(
                    bad, [0.0] * len(bad), marker="x", size=8, color=COLORS[i % 8], legend_label=f"{lab}: diverged"
                )
        groups = sorted({c["overrides"][group_key] for c in cs})
        for cv in (c for c in curves if c.get("ring_model") and ring in c.get("ring_model", "")):
            if cv["group"] not in groups:
                continue
            color = COLORS[groups.index(cv["group"]) % 8]
            rows = sorted(cv["rows"], key=lambda r: r["value"])
            xs = np.array([r["value"] for r in rows])
            ys = np.array([r[metric] if r["converged"] else math.nan for r in rows], dtype=float)
            stable = np.array([r["stable"] for r in rows])
            for mask, dash, what in ((stable, "solid", "stable"), (~stable, "dashed", "unstable")):
                if mask.any():
                    keep = mask | np.r_[False, mask[:-1]]  # join each segment to the point before it
                    fig.line(
                        xs,
                        np.where(keep, ys, np.nan),
                        color=color,
                        line_width=4,
                        alpha=0.35,
                        line_dash=dash,
                        legend_label=f"harmonic balance, {what}",
                    )
        fig.legend.location = "top_right"
        fig.legend.label_text_font_size = "8pt"
        figs.append(fig)
    return figs


def _spread_over(cases, ring, group_key):
    """Per value of group_key: (max - min) / mean of the transmissibility over the other swept parameter,
    bounded cases only."""
    out = {}
    for g in sorted(
        {c["overrides"][group_key] for c in by_ring(cases, ring) if c["overrides"].get("base_amplitude_m", 0) > 0}
    ):
        tr = [
            c["transmissibility_y"]
            for c in by_ring(cases, ring)
            if c["overrides"].get(group_key) == g
            and c.get("status") == "ok"
            and np.isfinite(c.get("transmissibility_y", math.nan))
        ]
        if len(tr) >= 2:
            out[g] = (max(tr) - min(tr)) / float(np.mean(tr))
    return out


def fig11_section(cases, curves=()):
    _, _, layouts = _bk()
    curves = [c for c in curves if c.get("figure") == "fig11"]
    trans = ratio_figures(
        cases, "base_frequency_hz", "base_amplitude_m", "f_base [Hz]", "transmissibility vs f_base", curves=curves
    )
    ratio = ratio_figures(
        cases,
        "base_frequency_hz",
        "base_amplitude_m",
        "f_base [Hz]",
        "amplitude ratio vs f_base",
        metric="amplitude_ratio_y",
        curves=curves,
    )
    texts = []
    for ring in rings_of(cases):
        cs = by_ring(cases, ring)
        ref = next((c for c in cs if c["overrides"].get("base_amplitude_m", 0) == 0), None)
        ok = [c for c in cs if c.get("status") == "ok" and c["overrides"].get("base_amplitude_m", 0) > 0]
        text = f"{ring} ring: {diverged_count(cs)} of {len(cs)} cases diverged"
        if ok and ref and ref.get("status") == "ok":
            best = max(ok, key=lambda c: c["transmissibility_y"])
            spread = _spread_over(cases, ring, "base_frequency_hz")
            text += (
                f"; fixed-foundation p-p y {ref['pp_y_m'] * 1e6:.3f} um; largest transmissibility "
                f"{best['transmissibility_y']:.3g} at {best['overrides']['base_frequency_hz']:.0f} Hz "
                f"(A = {best['overrides']['base_amplitude_m']:g} m)"
            )
            if spread:
                text += (
                    f"; transmissibility differs between amplitudes by at most {_pct(max(spread.values()))} "
                    f"at one frequency (median {_pct(float(np.median(list(spread.values()))))})"
                )
        texts.append(text)
    return section(
        "Fig. 11: amplitude ratio vs base excitation frequency",
        paper.CLAIMS["fig11"],
        "; ".join(texts) + ". Both the amplitude ratio (to the fixed-foundation response) and the "
        "transmissibility p-p / (2A) are plotted and in the data file.",
        layouts.row(*trans),
        layouts.row(*ratio),
        cases=cases,
    )


def fig14_section(cases, curves=()):
    _, _, layouts = _bk()
    curves = [c for c in curves if c.get("figure") == "fig14"]
    figs = ratio_figures(
        cases,
        "base_amplitude_m",
        "base_frequency_hz",
        "A [m]",
        "amplitude ratio vs A",
        metric="amplitude_ratio_y",
        curves=curves,
    )
    figs += ratio_figures(
        cases, "base_amplitude_m", "base_frequency_hz", "A [m]", "transmissibility vs A", curves=curves
    )
    texts = []
    for ring in rings_of(cases):
        spread = _spread_over(cases, ring, "base_frequency_hz")
        texts.append(
            f"{ring} ring: {diverged_count(by_ring(cases, ring))} of {len(by_ring(cases, ring))} cases "
            "diverged"
            + (
                "; deviation from linearity in A (spread of p-p / 2A over A) per f_base: "
                + ", ".join(f"{fb:g} Hz {_pct(v)}" for fb, v in spread.items())
                if spread
                else ""
            )
        )
    n = len(rings_of(cases))
    return section(
        "Fig. 14: amplitude ratio vs base amplitude",
        paper.CLAIMS["fig14"],
        "; ".join(texts) + ".",
        layouts.row(*figs[:n]),
        layouts.row(*figs[n:]),
        cases=cases,
    )


# ---------------------------------------------------------------------------------------------- stability map
def stability_section(cases, prediction: dict):
    """The paper's model (skew ring) at A = 0.2 mm, 4200 rpm: f_base against the Rayleigh ratio, each cell
    bounded or its measured growth rate, with the closed-clearance linearisation's growth rates over it."""
    plotting, models, layouts = _bk()
    xis = sorted({c["rayleigh_xi"][0] for c in cases if c.get("rayleigh_xi")})
    fbs = sorted({c["overrides"]["base_frequency_hz"] for c in cases})
    pred = {row["rayleigh_xi"]: row["unstable"] for row in prediction.get("rows", [])}
    fig = plotting.figure(
        width=760,
        height=380,
        title="Skew ring: measured growth rate (markers; bounded runs at 0, open) and the linear prediction (dashed)",
        x_axis_label="f_base [Hz]",
        y_axis_label="growth rate [1/s]",
        tools=TOOLS,
    )
    rows_html, texts = [], []
    for k, xi in enumerate(xis):
        color = COLORS[k % len(COLORS)]
        cs = sorted(
            (c for c in cases if c.get("rayleigh_xi", [None])[0] == xi),
            key=lambda c: c["overrides"]["base_frequency_hz"],
        )
        grown = [c for c in cs if c.get("diverged") and c.get("growth_rate_1_s") is not None]
        bounded = [c for c in cs if c.get("status") == "ok"]
        label = f"Rayleigh {_pct(xi)}"
        if grown:
            fig.scatter(
                [c["overrides"]["base_frequency_hz"] for c in grown],
                [c["growth_rate_1_s"] for c in grown],
                size=8,
                color=color,
                legend_label=label,
            )
        if bounded:
            fig.scatter(
                [c["overrides"]["base_frequency_hz"] for c in bounded],
                [0.0] * len(bounded),
                size=8,
                line_color=color,
                fill_color=None,
                legend_label=label,
            )
        modes = pred.get(xi) or []
        top = max((m["growth_rate_1_s"] for m in modes), default=None)
        if top is not None:
            fig.line([fbs[0], fbs[-1]], [top, top], line_dash="dashed", color=color, legend_label=label)
        cells = []
        for fb in fbs:
            c = next((c for c in cs if c["overrides"]["base_frequency_hz"] == fb), None)
            if c is None:
                cells.append("<td></td>")
            elif c.get("status") == "ok":
                cells.append("<td>bounded</td>")
            elif c.get("growth_rate_1_s") is not None:
                cells.append(f"<td><b>{c['growth_rate_1_s']:.1f}</b></td>")
            elif c.get("diverged_at_s") is not None:  # grew, but not as one exponential over the record
                cells.append(f"<td>diverged at {c['diverged_at_s']:.2f} s</td>")
            else:
                cells.append(f"<td>{html.escape(str(c.get('status')))}</td>")
        rows_html.append(f"<tr><th>{label}</th>{''.join(cells)}</tr>")
        pred_text = (
            ", ".join(f"{m['whirl']} {m['freq_hz']:.0f} Hz at {m['growth_rate_1_s']:.1f} 1/s" for m in modes)
            if modes
            else "none growing"
        )
        rates = [c["growth_rate_1_s"] for c in grown]
        texts.append(
            f"{label}: {len(bounded)} of {len(cs)} bounded"
            + (f", growth rates {min(rates):.1f}-{max(rates):.1f} 1/s" if rates else "")
            + f"; linear prediction: {pred_text}"
        )
    fig.legend.click_policy = "hide"
    table = div(
        "<table border=1 cellpadding=3><tr><th>growth rate [1/s]</th>"
        + "".join(f"<th>{fb:g} Hz</th>" for fb in fbs)
        + "</tr>"
        + "".join(rows_html)
        + "</table>"
    )
    crit = prediction.get("critical_rayleigh_xi")
    crit_text = f"; every closed-clearance mode is stable above a Rayleigh ratio of {_pct(crit)}" if crit else ""
    return section(
        "Stability map of the paper's model: f_base against the Rayleigh ratio",
        paper.CLAIMS["stability"],
        "; ".join(texts) + crit_text + ". A cell is bounded when the run stayed within the divergence bound "
        "(bearing relative displacement in clearances, see the assumptions); otherwise it shows the growth rate "
        "fitted to the envelope.",
        fig,
        table,
        cases=cases,
    )


def params_block(values: dict, docs: dict, title: str):
    """The parameters of a result, with their meaning; for a model, the model first (name, digest, source, its
    stated assumptions) and none of the paper's knobs it does not use."""
    from ..model.resolve import PAPER, resolve_model, unused_knobs

    unused = unused_knobs(values)
    rows = "".join(
        f"<tr><td>{k}</td><td>{html.escape(str(v))}</td><td>{html.escape(docs.get(k, ''))}</td></tr>"
        for k, v in values.items()
        if k not in unused
    )
    head = ""
    if values.get("model", PAPER) != PAPER:
        m = resolve_model(values["model"])
        head = (
            f"<p>Model {html.escape(repr(m.name))} (digest {m.digest()}, {html.escape(m.source)}), "
            f"{m.n_nodes} nodes, {len(m.bearings)} bearings: {html.escape(m.notes)}</p>"
        )
    return div(
        f"<details><summary><b>{html.escape(title)}</b></summary>{head}<table border=1 cellpadding=3 "
        f"style='font-size:9pt'><tr><th>parameter</th><th>value</th><th>meaning</th></tr>{rows}</table></details>"
    )


def chaos_section(cases: list):
    """Which of the paper's orbits are periodic, quasi-periodic or chaotic, by the Poincare test, per ring; the
    sentences count what the test found."""
    from .study_figures import kind_text

    panels = list(dict.fromkeys(c["panel"] for c in cases))
    presets = list(dict.fromkeys(c["preset"] for c in cases))
    by = {(c["panel"], c["preset"]): c for c in cases}
    head = "".join(f"<th>{html.escape(_ring_name(cases, pr))}</th>" for pr in presets)
    rows = "".join(
        f"<tr><td>{html.escape(panel)}</td><td>{by[(panel, presets[0])]['f_base_hz']:.4g}</td>"
        + "".join(
            f"<td>{html.escape(kind_text(by[(panel, pr)]))}</td>" if (panel, pr) in by else "<td></td>"
            for pr in presets
        )
        + "</tr>"
        for panel in panels
    )
    counts = []
    for pr in presets:
        kinds = [by[(panel, pr)]["kind"] for panel in panels if (panel, pr) in by]
        tally = ", ".join(f"{kinds.count(k)} {k}" for k in dict.fromkeys(kinds))
        counts.append(f"{_ring_name(cases, pr)}: {tally}")
    chaotic = [c["panel"] for c in cases if c["kind"] == "chaotic"]
    test = next((c.get("test") for c in cases if c.get("test")), "")
    return div(
        "<h2>Which of the paper's orbits are chaotic</h2>"
        "<p>The paper calls the orbits of Fig. 9e-g chaotic by eye. Here each case is classified by the test "
        "below (A = 0.2 mm, 4200 rpm; each ring's assumptions in report_data.json). "
        f"Found: {html.escape('; '.join(counts))}."
        + (
            f" Chaotic by the test: {html.escape(', '.join(dict.fromkeys(chaotic)))}."
            if chaotic
            else " None is chaotic by the test."
        )
        + f"</p><p>Test: {html.escape(test)}</p>"
        f"<table border=1 cellpadding=3><tr><th>case</th><th>f_base [Hz]</th>{head}</tr>{rows}</table>"
    )


def _ring_name(cases: list, preset: str) -> str:
    c = next(c for c in cases if c["preset"] == preset)
    return f"{c.get('ring_model', preset)} ring ('{preset}')"


def frc_agreement(cases: list, curves: list, figure: str, x_key: str, group_key: str) -> str:
    """How far the harmonic-balance curves lie from the time simulations' bounded points (computed), per ring."""
    parts = []
    for ring in rings_of(cases):
        errs = []
        for cv in (c for c in curves if c.get("figure") == figure and ring in c.get("ring_model", "")):
            rows = sorted((r for r in cv["rows"] if r["converged"]), key=lambda r: r["value"])
            if len(rows) < 2:
                continue
            xs = [r["value"] for r in rows]
            for c in by_ring(cases, ring):
                o = c["overrides"]
                if c.get("status") == "ok" and o.get(group_key) == cv["group"] and xs[0] <= o[x_key] <= xs[-1]:
                    hb = float(np.interp(o[x_key], xs, [r["pp_y_m"] for r in rows]))
                    errs.append(abs(hb - c["pp_y_m"]) / c["pp_y_m"])
        if errs:
            parts.append(
                f"{ring} ring: harmonic balance within {_pct(float(np.median(errs)))} (median) and "
                f"{_pct(max(errs))} (worst) of the {len(errs)} bounded time simulations' p-p y"
            )
    return "; ".join(parts)
