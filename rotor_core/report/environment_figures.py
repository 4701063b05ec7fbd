"""An environment run's figures (:mod:`rotor_core.environment`), shared by the dashboard's environment view and
the study report: ``*_columns(summary)`` turns a summary (SI) into a source's columns in display units, and
:func:`environment_plots` draws from such sources: the input's acceleration PSD beside its table, and the
response PSDs at the node and each bearing.
"""

from __future__ import annotations

import numpy as np

from .figures import COLORS, TOOLS, _bk


def input_columns(summary: dict | None) -> dict:
    """Realised input PSD lines [g^2/Hz] of each shaken axis: multi-line columns xs, ys, label, color."""
    out = dict(xs=[], ys=[], label=[], color=[])
    for k, (axis, item) in enumerate(((summary or {}).get("input") or {}).items()):
        series = item.get("psd_g2_hz")
        if not series:
            continue
        f, v = _positive(series)
        out["xs"].append(f)
        out["ys"].append(v)
        out["label"].append(f"input {axis} (realised)")
        out["color"].append(COLORS[k])
    return out


def table_columns(summary: dict | None) -> dict:
    """A random motion's PSD table [g^2/Hz], its points joined (log-log, as interpolated)."""
    rows = ((summary or {}).get("base_motion") or {}).get("psd_table") or []
    factor = 1.0 if (summary or {}).get("base_motion", {}).get("psd_unit") == "g^2/Hz" else 1 / 9.80665**2
    return dict(f=[r[0] for r in rows], g=[r[1] * factor for r in rows])


def response_columns(summary: dict | None) -> dict:
    """Response PSD lines [um^2/Hz]: the node's x and y (absolute), each bearing's relative y."""
    from ..environment import bearing_text

    out = dict(xs=[], ys=[], label=[], color=[])
    if not summary or summary.get("diverged") or not summary.get("spectra"):
        return out
    lines = [(f"node {summary['node']} {c}", summary["midspan"][c].get("psd_m2_hz")) for c in "yx"]
    lines += [(f"{bearing_text(b['station'])} y (relative)", b["y"].get("psd_m2_hz")) for b in summary["bearings"]]
    for k, (label, series) in enumerate(lines):
        if not series:
            continue
        f, v = _positive(series, 1e12)
        out["xs"].append(f)
        out["ys"].append(v)
        out["label"].append(label)
        out["color"].append(COLORS[k % len(COLORS)])
    return out


def _positive(series: dict, scale: float = 1.0) -> tuple[list, list]:
    """Lines above 0 Hz with a positive value (a log axis shows nothing else)."""
    f = np.asarray(series["frequency_hz"], float)
    v = np.asarray(series["value"], float) * scale
    keep = (f > 0) & (v > 0)
    return f[keep].tolist(), v[keep].tolist()


def environment_plots(input_src, table_src, response_src, width=560, height=340, **fig_kw) -> tuple:
    plotting, models, _ = _bk()
    kw = dict(width=width, height=height, tools=TOOLS, x_axis_type="log", y_axis_type="log", **fig_kw)
    fin = plotting.figure(
        title="foundation acceleration PSD (Welch) and its table",
        x_axis_label="frequency [Hz]",
        y_axis_label="PSD [g^2/Hz]",
        **kw,
    )
    fin.multi_line("xs", "ys", source=input_src, color="color", legend_field="label", line_width=1.5)
    fin.line("f", "g", source=table_src, color="black", line_dash="dashed", line_width=2, legend_label="table")
    fin.scatter("f", "g", source=table_src, color="black", size=5)
    fout = plotting.figure(
        title="response PSDs (Welch): the node, and each bearing relative to its outer ring",
        x_axis_label="frequency [Hz]",
        y_axis_label="PSD [um^2/Hz]",
        **kw,
    )
    fout.multi_line("xs", "ys", source=response_src, color="color", legend_field="label", line_width=1.5)
    for fig in (fin, fout):
        fig.legend.location = "bottom_left"
        fig.legend.click_policy = "hide"
        fig.add_tools(models.HoverTool(tooltips=[("", "@label")]))
    return fin, fout


def srs_columns(summary: dict | None) -> dict:
    """A shock's response spectrum (``summary["shock"]``): natural frequency [Hz] and the maximax absolute
    acceleration [g] of a 5 % damped oscillator on the foundation; empty for any other motion."""
    sh = (summary or {}).get("shock") or {}
    return dict(f=list(sh.get("srs_frequency_hz", [])), a=[v / 9.80665 for v in sh.get("srs_m_s2", [])])


def srs_plot(src, width=560, height=340, **fig_kw):
    """The shock response spectrum, log-log (issue 38 item 7: a shock's SRS drawn, not only said)."""
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title="shock response spectrum of the foundation's pulse (maximax, 5 % damping)",
        x_axis_label="natural frequency [Hz]",
        y_axis_label="peak acceleration [g]",
        x_axis_type="log",
        y_axis_type="log",
        width=width,
        height=height,
        tools=TOOLS,
        **fig_kw,
    )
    fig.line("f", "a", source=src, color=COLORS[0], line_width=2)
    fig.add_tools(models.HoverTool(tooltips=[("f", "@f{0.0} Hz"), ("peak", "@a{0.00} g")]))
    return fig


def environment_blocks(summary: dict) -> list:
    """A report's environment section: the input and response PSD figures (stationary motion) and the run's
    summary in words (:func:`rotor_core.environment.summary_text`)."""
    import html

    from ..environment import motion_text, summary_text
    from .figures import div, source

    blocks = []
    if summary.get("spectra") and not summary.get("diverged"):
        blocks += environment_plots(
            source(**input_columns(summary)), source(**table_columns(summary)), source(**response_columns(summary))
        )
    if summary.get("shock"):
        blocks.append(srs_plot(source(**srs_columns(summary))))
    said = html.escape(motion_text(summary["base_motion"])) + "<br>" + html.escape(summary_text(summary))
    return blocks + [div("<p>" + said.replace("\n", "<br>") + "</p>")]
