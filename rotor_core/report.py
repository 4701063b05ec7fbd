"""Static, fully offline HTML reports (Bokeh ``file_html`` with inline resources) and their data files.

``studies_report(studies, out_dir)`` writes ``report.html`` (every figure of the paper as an interactive plot,
the combination tables, parameters, code version, and beside each result what the paper reports and where this
model differs and why) and ``report_data.json`` (the same numbers, machine-readable).
``run_report(result, path)`` does the same for one simulation.
"""
from __future__ import annotations

import datetime as _dt
import html
import json
import math
import os
import subprocess

import numpy as np

from . import __version__
from .params import RotorParams

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def code_version() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        rev = ""
    return f"rotor_core {__version__}" + (f" (git {rev})" if rev else "")


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return float(f"{v:.7g}") if math.isfinite(v) else None   # 7 digits: plenty for plots, 2x smaller
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


# ----------------------------------------------------------------------------------------------- Bokeh pieces
def _bk():
    from bokeh import layouts, models, plotting
    return plotting, models, layouts


def _div(text: str, width: int = 1100):
    _, models, _ = _bk()
    return models.Div(text=text, width=width)


def _fmt(v, unit="", digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}g}{unit}"


def _case_title(case) -> str:
    ring = "skew ring" if case["preset"] == "paper" else "viscous ring"
    return f"{case['key']} ({ring})"


def orbit_figure(case, width=260, height=260):
    plotting, models, _ = _bk()
    # axes scale independently (as in the paper's orbit plots): a Y-dominated orbit still shows its shape
    fig = plotting.figure(title=_case_title(case), width=width, height=height,
                          x_axis_label="x - mean [um]", y_axis_label="y - mean [um]",
                          tools="pan,wheel_zoom,box_zoom,reset,save")
    if case.get("status") == "ok" and "x" in case:
        x = (np.asarray(case["x"]) - case["x_mean"]) * 1e6
        y = (np.asarray(case["y"]) - case["y_mean"]) * 1e6
        fig.line(x, y, line_width=1, color=COLORS[0] if case["preset"] == "paper" else COLORS[2])
    else:
        _diverged_label(fig, case)
    return fig


def _diverged_label(fig, case):
    _, models, _ = _bk()
    when = case.get("diverged_at_s")
    text = f"diverged at {when:.3f} s" if case.get("diverged") and when is not None else case.get("status", "?")
    fig.add_layout(models.Title(text=text, text_color="#d62728", align="center"), "below")
    fig.scatter([0], [0], size=0)


def spectrum_figure(case, axis="y", width=420, height=220, marks=()):
    plotting, models, _ = _bk()
    fig = plotting.figure(title=f"{axis.upper()} spectrum, {_case_title(case)}", width=width, height=height,
                          y_axis_type="log", x_axis_label="frequency [Hz]", y_axis_label="amplitude [m]",
                          tools="pan,wheel_zoom,box_zoom,reset,save,hover")
    f, a = case.get(f"spec_f_{axis}"), case.get(f"spec_a_{axis}")
    if f is not None and len(f):
        a = np.maximum(np.asarray(a), 1e-13)
        fig.line(np.asarray(f), a, color=COLORS[0] if case["preset"] == "paper" else COLORS[2])
        for fm, label in marks:
            fig.add_layout(models.Span(location=fm, dimension="height", line_dash="dashed", line_color="#888"))
            fig.add_layout(models.Label(x=fm, y=float(a.max()), text=label, text_font_size="8pt",
                                        text_color="#555"))
    else:
        _diverged_label(fig, case)
    return fig


def combination_datatable(rows, width=560, height=220):
    _, models, _ = _bk()
    rows = [r for r in rows]
    src = models.ColumnDataSource(dict(
        direction=[r["direction"] for r in rows], freq=[round(r["freq_hz"], 2) for r in rows],
        amp=[f"{r['amplitude_m']:.3g}" for r in rows], relation=[r["relation"] or "unexplained" for r in rows],
        order=["" if r["order"] is None else r["order"] for r in rows]))
    cols = [models.TableColumn(field="direction", title="dir", width=40),
            models.TableColumn(field="freq", title="frequency [Hz]", width=100),
            models.TableColumn(field="amp", title="amplitude [m]", width=100),
            models.TableColumn(field="relation", title="relation", width=200),
            models.TableColumn(field="order", title="order", width=50)]
    return models.DataTable(source=src, columns=cols, width=width, height=height, index_position=None)


def _grid(figs, ncols):
    _, _, layouts = _bk()
    return layouts.gridplot([figs[i:i + ncols] for i in range(0, len(figs), ncols)], toolbar_location="right")


def _section(title, paper_says, ours, *blocks):
    _, _, layouts = _bk()
    head = _div(f"<h2>{html.escape(title)}</h2>"
                f"<p><b>Paper reports:</b> {paper_says}</p><p><b>This model gives:</b> {ours}</p>")
    return layouts.column(head, *blocks)


def _by_preset(cases, preset):
    return [c for c in cases if c["preset"] == preset]


def _diverged_count(cases):
    return sum(1 for c in cases if c.get("diverged"))


# ----------------------------------------------------------------------------------------------- sections
def _modes_section(modes):
    plotting, models, layouts = _bk()
    mp, mv = modes["paper"], modes["passive"]
    ours = (f"first natural frequency {mp['first_natural_hz']:.1f} Hz linearised about the static equilibrium "
            f"(bearings soft in X there: only the bottom balls touch), and "
            f"{mp['closed_clearance']['frequencies_hz'][0]:.1f} Hz with the clearance closed (bearings isotropic, "
            f"{mp['closed_clearance_k_n_m']:.3g} N/m); the paper's 85 Hz is not reached. With the listed parameters "
            "the rotor (12.9 kg) on two 1.5e6 N/m rings in series with its 230 Hz pinned-pinned bending mode gives "
            "about 73-77 Hz by hand; no parameter was tuned to move it. Static equilibrium: "
            + ("stable" if mp["modes"]["stable"] else "UNSTABLE") + "; clearance closed: "
            + ("stable" if not mp["closed_clearance_unstable"] else "UNSTABLE, " + ", ".join(
                f"{u['whirl']} {u['freq_hz']:.1f} Hz (zeta {u['zeta']:.3f})" for u in mp["closed_clearance_unstable"]))
            + ". <b>Cause:</b> the skew ring (eq. 10) is circulatory: it takes energy out of forward whirl and "
            "feeds backward whirl. At static equilibrium the strongly anisotropic bearings make the modes nearly "
            "planar, which hides it; once vibration closes the clearance all round, the backward modes lose more "
            "to the ring than the rotor and bearing damping can supply. The passive ring is "
            + ("stable" if not mv["closed_clearance_unstable"] else "unstable") + " in the same linearisation. "
            f"B_N = {mp['b_n']:g} as the paper uses (geometry gives {mp['b_n_geometric']:.3f}). Rayleigh damping "
            f"xi = 1% at the shaft's pinned-pinned modes ({mp['rayleigh']['f1_hz']:.0f} and "
            f"{mp['rayleigh']['f2_hz']:.0f} Hz), not given by the paper.")
    figs = []
    for preset, m in (("paper", mp), ("passive", mv)):
        c = m["campbell"]
        fig = plotting.figure(title=f"Campbell diagram, {'skew' if preset == 'paper' else 'viscous'} ring",
                              width=540, height=360, x_axis_label="speed [rpm]", y_axis_label="frequency [Hz]",
                              y_range=(0, 300), tools="pan,wheel_zoom,box_zoom,reset,save,hover")
        s = np.asarray(c["speeds_rpm"])
        F = np.asarray(c["frequencies_hz"])
        for j in range(F.shape[1]):
            w = [row[j] for row in c["whirl"]]
            color = COLORS[0] if w.count("forward") >= w.count("backward") else COLORS[1]
            fig.line(s, F[:, j], color=color, line_width=1.5,
                     legend_label="forward" if color == COLORS[0] else "backward")
        fig.line(s, s / 60, color="black", line_dash="dashed", legend_label="1X")
        fig.line(s, m["b_n"] * s / 60, color="#777", line_dash="dotted", legend_label=f"VC ({m['b_n']:g}X)")
        for cr, mk in ((m["crossings_1x"], "circle"), (m["crossings_vc"], "square")):
            if cr:
                fig.scatter([k["speed_rpm"] for k in cr], [k["freq_hz"] for k in cr], marker=mk, size=7,
                            color="black")
        fig.legend.location = "top_left"
        figs.append(fig)
        zeta = np.asarray(c["damping_ratios"])
        fz = plotting.figure(title="least damping ratio vs speed", width=540, height=200,
                             x_axis_label="speed [rpm]", y_axis_label="min zeta", tools="pan,box_zoom,reset,save")
        fz.line(s, zeta.min(axis=1), color=COLORS[2], legend_label="static equilibrium")
        fz.line(s, np.asarray(c["closed_clearance_min_zeta"]), color=COLORS[1], legend_label="clearance closed")
        fz.add_layout(models.Span(location=0, dimension="width", line_color="red"))
        figs.append(fz)
    crossing_text = "; ".join(
        f"{preset}: 1X at " + ", ".join(f"{k['speed_rpm']:.0f}" for k in m["crossings_1x"][:4]) + " rpm, VC at "
        + ", ".join(f"{k['speed_rpm']:.0f}" for k in m["crossings_vc"][:4]) + " rpm"
        for preset, m in (("skew", mp), ("viscous", mv)))
    return _section("Natural frequencies, stability and Campbell diagram",
                    "first natural frequency 85 Hz (from the 1593 rpm VC and 5100 rpm unbalance peaks, ratio 3.2); "
                    "no stability analysis.", ours + f" Critical speeds (crossings): {crossing_text}.",
                    layouts.row(layouts.column(figs[0], figs[1]), layouts.column(figs[2], figs[3])))


def _fig6_section(cases):
    plotting, models, layouts = _bk()
    blocks = []
    texts = []
    for c in cases:
        if c.get("status") != "ok":
            texts.append(f"{_case_title(c)}: {c.get('status')}")
            continue
        fig = plotting.figure(title=f"X waveform at 300 rpm, {_case_title(c)}", width=540, height=220,
                              x_axis_label="t [s]", y_axis_label="x [um]", tools="pan,wheel_zoom,box_zoom,reset,save")
        fig.line(np.asarray(c["t"]), (np.asarray(c["x"]) - c["x_mean"]) * 1e6, color=COLORS[0])
        f_vc = c["f_vc_hz"]
        blocks.append(layouts.row(fig, spectrum_figure(c, "x", 520, 220, [(f_vc * k, f"{k} f_vc") for k in (1, 2, 3, 4)])))
        top = sorted(c["peaks_x"], key=lambda p: -p["amplitude"])[:4]
        texts.append(f"{_case_title(c)}: X p-p {c['pp_x_m'] * 1e6:.2f} um, largest tones "
                     + ", ".join(f"{p['freq_hz']:.1f} Hz ({p['freq_hz'] / f_vc:.2f} f_vc)" for p in top)
                     + (f"; settled (windows differ {100 * c['settle_change']:.2g}%)" if c["settled"] else
                        f"; not periodic: successive windows differ by {100 * c['settle_change']:.2g}%"))
    return _section("Fig. 6: VC vibration at 300 rpm",
                    "periodic X waveform with N small ripples per period; spectrum shows f_vc and its harmonics.",
                    " ".join(texts) + ". With the skew ring the shaft keeps wandering in the clearance (not "
                    "strictly periodic); with the passive ring the orbit is exactly periodic.", *blocks)


def _fig7_section(cases):
    plotting, models, layouts = _bk()
    figs = []
    lines = []
    for preset in ("paper", "passive"):
        fig = plotting.figure(title=f"run-up to 20000 rpm with 10 g mm unbalance, "
                                    f"{'skew' if preset == 'paper' else 'viscous'} ring",
                              width=540, height=320, x_axis_label="speed [rpm]", y_axis_label="Y single amplitude [um]",
                              tools="pan,wheel_zoom,box_zoom,reset,save,hover")
        shown = [c for c in cases if c["preset"] == preset or c["key"] == "no ring"]
        bounded = [float(np.max(c["amp_y_m"])) for c in shown if not c.get("diverged") and len(c.get("amp_y_m", []))]
        if bounded:   # a diverging curve would flatten the others: cap the view, the text says where it went
            fig.y_range = models.Range1d(0, 1.3 * max(bounded) * 1e6)
        for i, c in enumerate(shown):
            if len(c.get("speed_rpm", [])):
                fig.line(np.asarray(c["speed_rpm"]), np.asarray(c["amp_y_m"]) * 1e6, color=COLORS[i % 8],
                         legend_label=c["key"])
            pk = c["peaks"][0] if c.get("peaks") else None
            ring = "no ring" if c["key"] == "no ring" else ("skew" if c["preset"] == "paper" else "viscous")
            outcome = (f"diverged at {c['diverged_at_s']:.2f} s" if c.get("diverged") else
                       f"largest peak {pk['amplitude_m'] * 1e6:.2f} um at {pk['speed_rpm']:.0f} rpm" if pk
                       else "no peak")
            lines.append(f"{c['key']} ({ring}): {outcome}")
        fig.legend.location = "top_right"
        figs.append(fig)
    return _section("Fig. 7: run-up with and without the damping ring",
                    "without the ring the system stays subcritical (amplitude grows with speed); with the ring it "
                    "passes a critical speed with a large peak; a larger eta lowers the peak and raises the critical "
                    "speed.", "; ".join(dict.fromkeys(lines)) + ". Without the ring this model's shaft is still "
                    "flexible: its first bending mode on the stiff supports (~225 Hz) is crossed near 13400 rpm, so "
                    "it is not subcritical all the way to 20000 rpm. The run-up sweeps quickly through resonance, so "
                    "peaks sit a little above the steady critical speeds.", layouts.row(*figs))


def _fig8_section(cases):
    plotting, models, layouts = _bk()
    fig = plotting.figure(title="unbalance response (10 g mm at the middle node) vs speed", width=760, height=340,
                          x_axis_label="speed [rpm]", y_axis_label="single amplitude [um]", y_axis_type="log",
                          tools="pan,wheel_zoom,box_zoom,reset,save,hover")
    texts = []
    for i, preset in enumerate(("paper", "passive")):
        cs = sorted(_by_preset(cases, preset), key=lambda c: c["overrides"]["speed_rpm"])
        s = np.array([c["overrides"]["speed_rpm"] for c in cs])
        ay = np.array([c.get("pp_y_m", math.nan) / 2 for c in cs])
        ax = np.array([c.get("pp_x_m", math.nan) / 2 for c in cs])
        name = "skew" if preset == "paper" else "viscous"
        fig.line(s, ay * 1e6, color=COLORS[2 * i], legend_label=f"Y, {name}")
        fig.line(s, ax * 1e6, color=COLORS[2 * i + 1], line_dash="dashed", legend_label=f"X, {name}")
        from .analysis import response_peaks
        ok = np.isfinite(ay)
        pk = response_peaks(s[ok], ay[ok]) if ok.sum() > 2 else []
        texts.append(f"{name} ring: peaks at " + (", ".join(f"{p['speed_rpm']:.0f}" for p in pk[:3]) or "none")
                     + " rpm" + (f", {_diverged_count(cs)} speeds diverged" if _diverged_count(cs) else ""))
    for x, lab in ((1593, "paper VC 1593"), (5100, "paper 1X 5100")):
        fig.add_layout(models.Span(location=x, dimension="height", line_dash="dotted", line_color="#999"))
        fig.add_layout(models.Label(x=x, y=10, y_units="screen", text=lab, text_font_size="8pt"))
    fig.legend.location = "top_right"
    return _section("Fig. 8: unbalance response vs speed",
                    "peaks at 1593 rpm (VC resonance) and 5100 rpm (unbalance), ratio B_N = 3.2; the cited "
                    "hinged-end reference has 5294 rpm (88.23 Hz).",
                    "; ".join(texts) + ". The peaks sit where the model's own first natural frequency "
                    "(see the Campbell diagram) meets 1X and B_N x speed: lower speeds than the paper's, in the "
                    "same ratio.", fig)


def _orbit_grid_section(title, paper_says, cases, extra_text="", spectra=False, ncols=4):
    _, _, layouts = _bk()
    blocks = []
    for preset in ("paper", "passive"):
        cs = _by_preset(cases, preset)
        blocks.append(_grid([orbit_figure(c) for c in cs], ncols))
        if spectra:
            figs = []
            for c in cs:
                marks = [(c.get("f_vc_hz", 224.0), "f_vc")]
                fb = c["overrides"].get("base_frequency_hz", 0)
                if c["overrides"].get("base_amplitude_m", 0) > 0:
                    marks.append((fb, "f_base"))
                figs.append(spectrum_figure(c, "x", 330, 200, marks))
                figs.append(spectrum_figure(c, "y", 330, 200, marks))
            blocks.append(_grid(figs, 4))
    div_p, div_v = _diverged_count(_by_preset(cases, "paper")), _diverged_count(_by_preset(cases, "passive"))
    ours = (f"skew ring: {div_p} of {len(_by_preset(cases, 'paper'))} cases diverged (growing backward whirl, "
            f"see the stability section); viscous ring: {div_v} diverged. " + extra_text)
    return _section(title, paper_says, ours, *blocks)


def _pp_summary(cases):
    out = []
    for c in _by_preset(cases, "passive"):
        if c.get("status") == "ok":
            out.append(f"{c['key']}: p-p x {c['pp_x_m'] * 1e6:.2f}, y {c['pp_y_m'] * 1e6:.1f} um")
    return "Viscous ring: " + "; ".join(out) + "." if out else ""


PAPER_TABLE1 = {
    80: "80 (f_base), 368 (2 f_vc - f_base), 224 (f_vc)",
    100: "24.3 (f_vc - 2 f_base), 75.9 (3 f_base - f_vc), 100, 124.1 (f_vc - f_base), 200 (2 f_base), 224 (f_vc), "
         "300 (3 f_base), 324 (f_vc + f_base)",
    128: "96.7 (f_vc - f_base), 128, 224, 351.4 (f_vc + f_base), 448 (2 f_vc)",
}


def _table1_section(cases):
    _, models, layouts = _bk()
    blocks = []
    summary = []
    for fb, paper_rows in PAPER_TABLE1.items():
        row_blocks = []
        for preset in ("paper", "passive"):
            c = next((c for c in cases if c["preset"] == preset and c["overrides"].get("base_frequency_hz") == fb
                      and c["overrides"].get("base_amplitude_m", 0) > 0), None)
            if c is None:
                continue
            tab = c.get("combination_table", [])
            label = f"<b>f_base = {fb} Hz, {'skew' if preset == 'paper' else 'viscous'} ring</b>"
            if c.get("status") != "ok":
                row_blocks.append(_div(label + f": diverged at {c.get('diverged_at_s', float('nan')):.3f} s, no "
                                               "steady spectrum", 540))
                continue
            explained = sum(1 for r in tab if r["relation"])
            row_blocks.append(layouts.column(_div(label + f": {explained} of {len(tab)} peaks explained", 540),
                                             combination_datatable(tab)))
            if preset == "passive":
                summary.append(f"{fb} Hz: " + ", ".join(f"{r['freq_hz']:.1f} ({r['relation']})"
                                                        for r in tab if r["relation"] and r["order"] <= 3)[:400])
        if row_blocks:
            blocks.append(_div(f"<p>Paper, f_base = {fb} Hz: {paper_rows}</p>"))
            blocks.append(layouts.row(*row_blocks))
    return _section("Table 1: combination-resonance tones",
                    "tones at |m f_base +- n f_vc| (f_vc = 224 Hz); see each table below.",
                    "each spectral peak labelled with the simplest |m f_base + n f_vc| within the frequency "
                    "resolution. Low-order tones (viscous ring): " + "; ".join(summary) + ". The paper's 24.3, "
                    "75.9 and 124.1 Hz at f_base = 100 Hz appear here at 24, 76 and 124 Hz (its decimals come from "
                    "its own f_vc, which is not exactly 224).", *blocks)


def _ratio_lines(cases, x_key, group_key, x_label, title, metric="transmissibility_y"):
    plotting, models, layouts = _bk()
    figs = []
    y_label = "transmissibility p-p / (2A)" if metric == "transmissibility_y" else "amplitude ratio (to fixed foundation)"
    for preset in ("paper", "passive"):
        cs = _by_preset(cases, preset)
        fig = plotting.figure(title=f"{title}, {'skew' if preset == 'paper' else 'viscous'} ring", width=540,
                              height=320, x_axis_label=x_label, y_axis_label=y_label,
                              tools="pan,wheel_zoom,box_zoom,reset,save,hover")
        groups = sorted({c["overrides"][group_key] for c in cs if c["overrides"].get("base_amplitude_m", 0) > 0})
        for i, g in enumerate(groups):
            pts = sorted([c for c in cs if c["overrides"].get(group_key) == g
                          and c["overrides"].get("base_amplitude_m", 0) > 0], key=lambda c: c["overrides"][x_key])
            xs = np.array([c["overrides"][x_key] for c in pts])
            tr = np.array([c.get(metric, math.nan) for c in pts], dtype=float)
            lab = f"{group_key.replace('base_', '').replace('_m', '').replace('_hz', '')} {g:g}"
            fig.line(xs, tr, color=COLORS[i % 8], legend_label=lab)
            fig.scatter(xs, tr, color=COLORS[i % 8], size=4, legend_label=lab)
            bad = [c["overrides"][x_key] for c in pts if c.get("status") != "ok"]
            if bad:
                fig.scatter(bad, [0.0] * len(bad), marker="x", size=8, color=COLORS[i % 8],
                            legend_label=f"{lab}: diverged")
        fig.legend.location = "top_right"
        fig.legend.label_text_font_size = "8pt"
        figs.append(fig)
    return figs, cases


def _fig11_section(cases):
    _, _, layouts = _bk()
    figs, _ = _ratio_lines(cases, "base_frequency_hz", "base_amplitude_m", "f_base [Hz]",
                           "transmissibility vs base frequency")
    ratio_figs, _ = _ratio_lines(cases, "base_frequency_hz", "base_amplitude_m", "f_base [Hz]",
                                 "amplitude ratio vs base frequency", metric="amplitude_ratio_y")
    texts = []
    for preset in ("paper", "passive"):
        cs = _by_preset(cases, preset)
        ref = next((c for c in cs if c["overrides"].get("base_amplitude_m", 0) == 0), None)
        ok = [c for c in cs if c.get("status") == "ok" and c["overrides"].get("base_amplitude_m", 0) > 0]
        name = "skew" if preset == "paper" else "viscous"
        if ok and ref and ref.get("status") == "ok":
            best = max(ok, key=lambda c: c["pp_y_m"] / (2 * c["overrides"]["base_amplitude_m"]))
            texts.append(f"{name} ring: fixed-foundation p-p y {ref['pp_y_m'] * 1e6:.3f} um (so amplitude ratios are "
                         f"of order {ok[0]['pp_y_m'] / ref['pp_y_m']:.0f} and more); largest transmissibility at "
                         f"{best['overrides']['base_frequency_hz']:.0f} Hz; {_diverged_count(cs)} of {len(cs)} cases "
                         "diverged")
        else:
            texts.append(f"{name} ring: {_diverged_count(cs)} of {len(cs)} cases diverged")
    return _section("Fig. 11: amplitude ratio vs base excitation frequency (4200 rpm)",
                    "rises to a maximum near the natural frequency, then falls (the ring isolates); larger A is "
                    "always higher.", "; ".join(texts) + ". Plotted as transmissibility p-p / (2A) (the rotor's "
                    "single amplitude over the base amplitude), because the amplitude ratio's denominator, the "
                    "fixed-foundation VC vibration, is a fraction of a micrometre (both are plotted, and both are in "
                    "the data file as transmissibility_y and amplitude_ratio_y). With the passive ring, curves for different A nearly "
                    "coincide as transmissibility, i.e. the ratio is about proportional to A (larger A higher).",
                    layouts.row(*figs), layouts.row(*ratio_figs))


def _fig14_section(cases):
    _, _, layouts = _bk()
    figs, _ = _ratio_lines(cases, "base_amplitude_m", "base_frequency_hz", "A [m]",
                           "amplitude ratio vs base amplitude", metric="amplitude_ratio_y")
    figs += _ratio_lines(cases, "base_amplitude_m", "base_frequency_hz", "A [m]",
                         "transmissibility vs base amplitude")[0]
    dev = []
    for fb in sorted({c["overrides"]["base_frequency_hz"] for c in cases}):
        pts = sorted([c for c in _by_preset(cases, "passive") if c["overrides"]["base_frequency_hz"] == fb
                      and c.get("status") == "ok"], key=lambda c: c["overrides"]["base_amplitude_m"])
        if len(pts) >= 2:
            tr = [c["pp_y_m"] / (2 * c["overrides"]["base_amplitude_m"]) for c in pts]
            dev.append(f"{fb:g} Hz: {100 * (max(tr) - min(tr)) / np.mean(tr):.0f}%")
    return _section("Fig. 14: amplitude ratio vs base amplitude",
                    "linear in A at 10, 40, 100, 112, 140, 224 Hz; slopes largest below the natural frequency.",
                    "viscous ring: the response is close to linear in A (a flat transmissibility line); its spread "
                    "over A per frequency: " + ", ".join(dev) + ". Far below the isolation mode it is linear to "
                    "1%; near and above it the bearing clearance makes the slope change with A (the model is "
                    "nonlinear there, the paper's straight lines are an idealisation). Skew ring: cases near "
                    "resonance diverge.", layouts.row(*figs[:2]), layouts.row(*figs[2:]))


def _params_block(preset="paper"):
    p = RotorParams.preset(preset)
    rows = "".join(f"<tr><td>{k}</td><td>{html.escape(str(v))}</td><td>{html.escape(p.param[k].doc or '')}</td></tr>"
                   for k, v in p.values().items())
    return _div(f"<details><summary><b>Parameters of the '{preset}' preset</b> (the 'passive' preset differs "
                f"only in ring_model = 'viscous')</summary><table border=1 cellpadding=3 style='font-size:9pt'>"
                f"<tr><th>parameter</th><th>value</th><th>meaning</th></tr>{rows}</table></details>")


def studies_report(studies: dict, out_dir: str) -> dict:
    """Write report.html and report_data.json into out_dir; returns their paths."""
    from bokeh.embed import file_html
    from bokeh.resources import INLINE
    _, _, layouts = _bk()
    os.makedirs(out_dir, exist_ok=True)
    meta = studies.get("meta", {})
    header = _div(
        "<h1>Rotor - ball bearings - damping rings under base excitation: the paper's studies</h1>"
        f"<p>{html.escape(code_version())}, generated {_dt.datetime.now().isoformat(timespec='seconds')}, "
        f"{meta.get('n_cases', '?')} time simulations on {html.escape(str(meta.get('backend')))} in "
        f"{meta.get('wall_s', float('nan')):.0f} s{' (QUICK mode: shortened studies)' if meta.get('quick') else ''}."
        " Paper preset: the paper's parameters with B_N = 3.2 and its skew ring (eq. 10); every time-domain case "
        "is also run with the passive viscous ring (eta k1 / (2 pi 75 Hz)). Speed 4200 rpm (f_vc = 224 Hz) and "
        "A = 2e-4 m in Y unless stated; unbalance off in the base-excitation studies; amplitudes at the middle "
        "node; spectra: Hann window, amplitude of a sinusoid (sqrt(2 P)).</p>")
    sections = [header, _params_block()]
    if "modes" in studies:
        sections.append(_modes_section(studies["modes"]))
    if "fig6" in studies:
        sections.append(_fig6_section(studies["fig6"]))
    if "fig7" in studies:
        sections.append(_fig7_section(studies["fig7"]))
    if "fig8" in studies:
        sections.append(_fig8_section(studies["fig8"]))
    if "fig9" in studies:
        sections.append(_orbit_grid_section(
            "Fig. 9: orbits and spectra for f_base = 0 ... 224 Hz (A = 2e-4 m)",
            "single ellipse at f_base = 0; Y grows with base excitation, X barely changes; near the natural "
            "frequency X is affected too and combination tones appear; at f_base = f_vc a single ellipse again.",
            studies["fig9"], _pp_summary(studies["fig9"]), spectra=True))
        sections.append(_table1_section(studies["fig9"]))
    if "fig10" in studies:
        sections.append(_orbit_grid_section(
            "Fig. 10: f_base = f_vc/3, f_vc/2, 2 f_vc, 3 f_vc", "three-loop, figure-eight, inverted figure-eight and "
            "inverted three-loop orbits.", studies["fig10"], _pp_summary(studies["fig10"])))
    if "fig11" in studies:
        sections.append(_fig11_section(studies["fig11"]))
    if "fig12_13" in studies:
        sections.append(_orbit_grid_section(
            "Figs. 12-13: A = 2e-4, 4e-4, 8e-4 m at f_base = 10, 112, 224, 672 Hz",
            "amplitude grows with A, the orbit's shape barely changes; the f_base line grows with A, the f_vc "
            "lines do not.", studies["fig12_13"], _pp_summary(studies["fig12_13"]), ncols=6))
    if "fig14" in studies:
        sections.append(_fig14_section(studies["fig14"]))
    html_path = os.path.join(out_dir, "report.html")
    doc = file_html(layouts.column(*sections), resources=INLINE, title="rotor_core: the paper's studies")
    with open(html_path, "w") as fh:
        fh.write(doc)
    data_path = os.path.join(out_dir, "report_data.json")
    with open(data_path, "w") as fh:
        json.dump(_jsonable(dict(studies, version=code_version(),
                                 params=dict(paper=RotorParams.preset("paper").values(),
                                             passive=RotorParams.preset("passive").values()))), fh)
    return dict(html=html_path, data=data_path)


def run_report(result, path: str, summary: dict | None = None) -> dict:
    """One simulation's report: orbit, waveforms, spectra, combination table, parameters (offline HTML + JSON)."""
    from bokeh.embed import file_html
    from bokeh.resources import INLINE
    from .analysis import amplitude_spectrum, decimate_max, result_combination_table
    plotting, models, layouts = _bk()
    x, y = result.orbit()
    case = dict(key=f"{result.params['speed_rpm']:g} rpm", preset="paper" if result.params["ring_model"] == "skew"
                else "passive", overrides=result.params, status="diverged" if result.diverged else "ok",
                diverged=result.diverged, diverged_at_s=result.diverged_at_s)
    blocks = [_div(f"<h1>rotor_core simulation report</h1><p>{html.escape(code_version())}, "
                   f"{_dt.datetime.now().isoformat(timespec='seconds')}</p>")]
    if result.diverged:
        blocks.append(_div(f"<p style='color:#d62728'><b>{html.escape(result.divergence_reason or '')}</b></p>"))
    if len(x) >= 8 and np.all(np.isfinite(x)):
        case.update(t=result.t, x=x, y=y, x_mean=float(np.mean(x)), y_mean=float(np.mean(y)))
        for nm, sig in (("x", x), ("y", y)):
            f, a = amplitude_spectrum(result.t, sig)
            case[f"spec_f_{nm}"], case[f"spec_a_{nm}"] = decimate_max(f, a, max(3 * result.f_vc_hz, 500.0), 3000)
        wave = plotting.figure(title="waveforms at the node", width=640, height=260, x_axis_label="t [s]",
                               y_axis_label="displacement - mean [um]", tools="pan,wheel_zoom,box_zoom,reset,save")
        wave.line(result.t, (x - x.mean()) * 1e6, color=COLORS[0], legend_label="x")
        wave.line(result.t, (y - y.mean()) * 1e6, color=COLORS[1], legend_label="y")
        marks = [(result.f_vc_hz, "f_vc")]
        if result.params["base_amplitude_m"] > 0:
            marks.append((result.params["base_frequency_hz"], "f_base"))
        blocks.append(layouts.row(orbit_figure(case, 360, 360), wave))
        blocks.append(layouts.row(spectrum_figure(case, "x", 560, 260, marks), spectrum_figure(case, "y", 560, 260, marks)))
        table = result_combination_table(result)
        blocks.append(_div("<h3>Combination-resonance table</h3>"))
        blocks.append(combination_datatable(table, 700, 300))
    summary = summary or {}
    facts = "".join(f"<tr><td>{k}</td><td>{html.escape(str(v))}</td></tr>" for k, v in summary.items()
                    if not isinstance(v, (list, dict)))
    blocks.append(_div(f"<h3>Summary</h3><table border=1 cellpadding=3>{facts}</table>"))
    prm = "".join(f"<tr><td>{k}</td><td>{html.escape(str(v))}</td></tr>" for k, v in result.params.items())
    blocks.append(_div(f"<details><summary><b>Parameters</b></summary><table border=1 cellpadding=3>{prm}</table>"
                       "</details>"))
    doc = file_html(layouts.column(*blocks), resources=INLINE, title="rotor_core simulation")
    with open(path, "w") as fh:
        fh.write(doc)
    data_path = os.path.splitext(path)[0] + ".json"
    with open(data_path, "w") as fh:
        json.dump(_jsonable(dict(summary=summary, params=result.params, version=code_version(),
                                 t=result.t, x=x, y=y)), fh)
    return dict(html=path, data=data_path)
