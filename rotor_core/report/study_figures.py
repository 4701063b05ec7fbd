"""The studies' figures (:mod:`rotor_core.studies`), shared by the dashboard's study views and the study
report: ``*_columns(rows)`` turns a study's rows (SI) into a source's columns in display units (um, mm, Hz, rpm),
and ``*_plot(src, ...)`` draws from such a source, so the dashboard streams the same columns into the same
figures that the offline report fills at once.
"""

from __future__ import annotations

import math

import numpy as np

from .figures import COLORS, TOOLS, _bk

KIND_COLORS = {
    "periodic": COLORS[2],
    "quasi-periodic": COLORS[3],
    "chaotic": COLORS[1],
    "diverged": "black",
    "too short": "#999",
    "failed": "#999",
}
WHIRL_COLORS = {"forward": COLORS[0], "backward": COLORS[1], "planar": "#888"}
VARIABLE_AXIS = {"base_frequency_hz": ("f_base [Hz]", 1.0), "base_amplitude_m": ("A [mm]", 1e3)}


def _f(v) -> float:
    return math.nan if v is None else float(v)


# ---------------------------------------------------------------------------------------------- frequency response
def response_columns(rows: list, variable: str) -> dict:
    """One point per bounded case: value (Hz or mm), p-p [um], amplitude ratio, transmissibility, and a hover
    text; diverged and failed cases are in :func:`response_diverged_columns`."""
    _, scale = VARIABLE_AXIS[variable]
    ok = [r for r in rows if r["status"] == "ok"]
    return dict(
        value=[r["value"] * scale for r in ok],
        si_value=[r["value"] for r in ok],
        pp_x_um=[_f(r["pp_x_m"]) * 1e6 for r in ok],
        pp_y_um=[_f(r["pp_y_m"]) * 1e6 for r in ok],
        ratio=[_f(r["amplitude_ratio"]) for r in ok],
        trans=[_f(r["transmissibility"]) for r in ok],
        settled=["settled" if r["settled"] else "not settled" for r in ok],
    )


def response_diverged_columns(rows: list, variable: str) -> dict:
    """The cases that did not give a steady state, drawn on the transmissibility axis at 0 with why."""
    _, scale = VARIABLE_AXIS[variable]
    bad = [r for r in rows if r["status"] != "ok"]
    return dict(
        value=[r["value"] * scale for r in bad],
        si_value=[r["value"] for r in bad],
        zero=[0.0] * len(bad),
        why=[why_no_steady_state(r) for r in bad],
    )


def why_no_steady_state(r: dict) -> str:
    """Why a case has no steady state, in words: its divergence (growth rate and frequency) or its failure."""
    if r.get("diverged"):
        rate, f = _f(r.get("growth_rate_1_s")), _f(r.get("growth_frequency_hz"))
        grows = f"grows at {rate:.3g} 1/s" if math.isfinite(rate) else "grows"
        return f"diverged at {_f(r.get('diverged_at_s')):.3g} s: {grows}" + (
            f" at {f:.4g} Hz" if math.isfinite(f) else ""
        )
    return f"{r.get('status')}: {r.get('error') or ''}"


def hb_columns(rows: list, variable: str) -> dict:
    """The harmonic-balance curve as two lines per quantity, stable and unstable (NaN where the other is; the
    point where the verdict changes is on both, so the curve is unbroken)."""
    _, scale = VARIABLE_AXIS[variable]
    out = dict(value=[], ratio_stable=[], ratio_unstable=[], trans_stable=[], trans_unstable=[])
    rows = sorted(rows, key=lambda r: r["value"])
    for i, r in enumerate(rows):
        before = rows[i - 1]["stable"] if i else r["stable"]
        on_stable = r["stable"] or before
        on_unstable = not r["stable"] or not before
        out["value"].append(r["value"] * scale)
        for key, name in (("amplitude_ratio", "ratio"), ("transmissibility", "trans")):
            v = _f(r[key]) if r.get("converged", True) else math.nan
            out[f"{name}_stable"].append(v if on_stable else math.nan)
            out[f"{name}_unstable"].append(v if on_unstable else math.nan)
    return out


def jump_columns(values: list, rows: list, variable: str) -> dict:
    """Where the natural continuation jumped (a fold between two points), at the curve's value there."""
    _, scale = VARIABLE_AXIS[variable]
    rows = sorted(rows, key=lambda r: r["value"])
    xs = [r["value"] for r in rows]
    out = dict(value=[], ratio=[], trans=[])
    for v in values:
        if not xs:
            break
        out["value"].append(v * scale)
        out["ratio"].append(float(np.interp(v, xs, [_f(r["amplitude_ratio"]) for r in rows])))
        out["trans"].append(float(np.interp(v, xs, [_f(r["transmissibility"]) for r in rows])))
    return out


def response_plots(src, bad_src, variable: str, width=520, height=320, hb_src=None, jump_src=None, **fig_kw) -> tuple:
    """(transmissibility figure with the unbounded cases marked at 0, the paper's amplitude ratio figure [log]):
    the engineering quantity leads (issue 19); the ratio divides by the fixed-foundation p-p, a fraction of a
    micrometre from the varying compliance alone, so it is large wherever the foundation moves at all; points
    are tappable (TapTool) so a view can open one. With ``hb_src`` (:func:`hb_columns`) the harmonic-balance
    curve under the points: solid where stable, dashed where not, jumps (``jump_src``) as diamonds."""
    plotting, models, _ = _bk()
    x_label, _ = VARIABLE_AXIS[variable]
    hover = [("value", "@value{0.[000]}"), ("p-p y", "@pp_y_um{0.[00]} um"), ("p-p x", "@pp_x_um{0.[00]} um")]
    hover += [("ratio", "@ratio{0.[000]}"), ("T", "@trans{0.[000]}"), ("", "@settled")]
    ratio = plotting.figure(
        title="the paper's amplitude ratio: p-p with base excitation / p-p on a fixed foundation",
        x_axis_label=x_label,
        y_axis_label="amplitude ratio (paper)",
        y_axis_type="log",
        width=width,
        height=height,
        tools=TOOLS + ",tap",
        **fig_kw,
    )
    ratio.line("value", "ratio", source=src, color=COLORS[0])
    ratio.scatter("value", "ratio", source=src, size=7, color=COLORS[0])
    trans = plotting.figure(
        title="transmissibility p-p / 2A (cases without a steady state: x at 0)",
        x_axis_label=x_label,
        y_axis_label="transmissibility",
        width=width,
        height=height,
        tools=TOOLS + ",tap",
        **fig_kw,
    )
    trans.line("value", "trans", source=src, color=COLORS[2])
    trans.scatter("value", "trans", source=src, size=7, color=COLORS[2])
    bad = trans.scatter("value", "zero", source=bad_src, marker="x", size=12, line_width=2, color=COLORS[1])
    for fig in (ratio, trans):
        fig.add_tools(models.HoverTool(tooltips=hover, renderers=[fig.renderers[1]]))
    if hb_src is not None:
        for fig, name in ((ratio, "ratio"), (trans, "trans")):
            fig.line(
                "value",
                f"{name}_stable",
                source=hb_src,
                color="black",
                line_width=1.5,
                legend_label="harmonic balance, stable",
            )
            fig.line(
                "value",
                f"{name}_unstable",
                source=hb_src,
                color="black",
                line_width=1.5,
                line_dash="dashed",
                legend_label="harmonic balance, unstable",
            )
            if jump_src is not None:
                fig.scatter(
                    "value",
                    name,
                    source=jump_src,
                    marker="diamond",
                    size=11,
                    color=COLORS[3],
                    legend_label="jump (a fold or another branch)",
                )
            fig.legend.location = "top_right"
            fig.legend.label_text_font_size = "8pt"
    trans.add_tools(models.HoverTool(tooltips=[("value", "@value"), ("", "@why")], renderers=[bad]))
    return trans, ratio


# ---------------------------------------------------------------------------------------------- Campbell
def frc_columns(rows: list, key: str, scale: float = 1.0) -> dict:
    """A harmonic-balance curve's p-p [um] in x and y along ``key`` (times ``scale``), as stable and unstable
    lines (NaN where the other is; a point where the verdict changes is on both), and its points without a
    converged answer (at 0)."""
    out = {c: [] for c in ("value", "x_stable", "x_unstable", "y_stable", "y_unstable")}
    failed = dict(value=[], zero=[])
    rows = sorted(rows, key=lambda r: r[key])
    for i, r in enumerate(rows):
        if not r["converged"]:
            failed["value"].append(r[key] * scale)
            failed["zero"].append(0.0)
        stable = r["stable"] is not False
        before = rows[i - 1]["stable"] is not False if i else stable
        out["value"].append(r[key] * scale)
        for axis in "xy":
            v = _f(r[f"pp_{axis}_m"]) * 1e6 if r["converged"] else math.nan
            out[f"{axis}_stable"].append(v if stable or before else math.nan)
            out[f"{axis}_unstable"].append(v if not stable or not before else math.nan)
    return dict(curve=out, failed=failed)


def frc_plot(columns: dict, x_label: str, width=640, height=340, **fig_kw):
    """The harmonic-balance curve (:func:`frc_columns`): p-p y and x, solid where stable, dashed where not
    (the verdict :mod:`rotor_core.studies.frc` states), points without a converged answer as x at 0."""
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title="harmonic balance: p-p at the node (solid: stable, dashed: unstable; x at 0: not converged)",
        x_axis_label=x_label,
        y_axis_label="p-p [um]",
        width=width,
        height=height,
        tools=TOOLS,
        **fig_kw,
    )
    src = models.ColumnDataSource(columns["curve"])
    for axis, color in (("y", COLORS[0]), ("x", COLORS[2])):
        fig.line("value", f"{axis}_stable", source=src, color=color, line_width=2, legend_label=f"p-p {axis}")
        fig.line("value", f"{axis}_unstable", source=src, color=color, line_width=2, line_dash="dashed")
    if columns["failed"]["value"]:
        fig.scatter(
            "value", "zero", source=models.ColumnDataSource(columns["failed"]), marker="x", size=12, color=COLORS[1]
        )
    fig.legend.location = "top_left"
    return fig


def campbell_columns(rows: list, first_row: int = 0) -> dict:
    """One point per mode and speed: speed [rpm], frequency [Hz], damping ratio, whirl and its colour, and
    which row and mode it is (``first_row``: the rows' index in the whole study, for rows streamed later)."""
    out = dict(speed=[], freq=[], zeta=[], whirl=[], color=[], row=[], mode=[])
    for i, r in enumerate(rows):
        for k, (f, z, w) in enumerate(zip(r["frequencies_hz"], r["damping_ratios"], r["whirl"])):
            out["row"].append(first_row + i)
            out["mode"].append(k)
            out["speed"].append(r["speed_rpm"])
            out["freq"].append(f)
            out["zeta"].append(z)
            out["whirl"].append(w)
            out["color"].append(WHIRL_COLORS.get(w, "#888"))
    return out


def campbell_unstable_columns(rows: list) -> dict:
    """The closed-clearance modes with negative damping, per speed: where the ring feeds whirl."""
    out = dict(speed=[], freq=[], zeta=[], whirl=[])
    for r in rows:
        for u in r["closed_clearance_unstable"]:
            out["speed"].append(r["speed_rpm"])
            out["freq"].append(u["freq_hz"])
            out["zeta"].append(u["damping_ratio"])
            out["whirl"].append(u["whirl"])
    return out


def order_line_columns(speed_from: float, speed_to: float, b_n: float | None) -> dict:
    """1X and the VC line (B_N x speed; none without ball bearings, b_n None) over the range, as multi_line
    columns."""
    s = [speed_from, speed_to]
    cols = dict(xs=[s], ys=[[v / 60 for v in s]], label=["1X"], color=["black"])
    if b_n is not None:
        cols["xs"].append(s)
        cols["ys"].append([b_n * v / 60 for v in s])
        cols["label"].append(f"VC ({b_n:.3g}X)")
        cols["color"].append("#777")
    return cols


def crossing_columns(crossings: list) -> dict:
    return dict(
        speed=[c["speed_rpm"] for c in crossings],
        freq=[c["freq_hz"] for c in crossings],
        line=[c["line"] for c in crossings],
        whirl=[c.get("whirl") or "" for c in crossings],
        zero=[0.0] * len(crossings),
    )


def campbell_live_plot(src, unstable_src, lines_src, cross_src, width=640, height=400, f_max_hz=400.0, **fig_kw):
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title="Campbell diagram: modes about static equilibrium (colour: whirl); x: unstable with the clearance closed",
        x_axis_label="speed [rpm]",
        y_axis_label="frequency [Hz]",
        y_range=(0, f_max_hz),
        width=width,
        height=height,
        tools=TOOLS + ",tap",
        **fig_kw,
    )
    modes = fig.scatter("speed", "freq", source=src, color="color", size=5, legend_field="whirl")
    bad = fig.scatter("speed", "freq", source=unstable_src, marker="x", size=11, line_width=2, color="red")
    fig.multi_line("xs", "ys", source=lines_src, color="color", line_dash="dashed", line_width=1.5)
    fig.scatter("speed", "freq", source=cross_src, marker="circle", size=9, fill_alpha=0, line_color="black")
    fig.add_tools(
        models.HoverTool(
            tooltips=[("speed", "@speed{0} rpm"), ("f", "@freq{0.0} Hz"), ("zeta", "@zeta{0.0000}"), ("", "@whirl")],
            renderers=[modes, bad],
        )
    )
    fig.legend.location = "top_left"
    return fig


# ---------------------------------------------------------------------------------------------- bifurcation
def bifurcation_columns(rows: list) -> dict:
    """One point per Poincare sample: f_base [Hz], the sample's y and x [um] about that run's mean, its run's
    kind and colour; a run without samples (diverged, failed) is one point at 0."""
    out = dict(f=[], x=[], y=[], kind=[], color=[], label=[])
    for r in rows:
        xs = np.asarray(r.get("poincare_x_m") or [], float)
        ys = np.asarray(r.get("poincare_y_m") or [], float)
        kind = r.get("kind", "failed")
        text = kind_text(r)
        if len(ys) == 0:
            xs, ys = np.zeros(1), np.zeros(1)
        else:
            xs, ys = xs - xs.mean(), ys - ys.mean()
        n = len(ys)
        out["f"] += [r["f_base_hz"]] * n
        out["x"] += (xs * 1e6).tolist()
        out["y"] += (ys * 1e6).tolist()
        out["kind"] += [kind] * n
        out["color"] += [KIND_COLORS.get(kind, "#999")] * n
        out["label"] += [text] * n
    return out


def kind_text(r: dict) -> str:
    kind = r.get("kind", "failed")
    if kind == "periodic":
        return f"periodic, period {r['period']}"
    if kind in ("chaotic", "quasi-periodic") and r.get("k_01") is not None:
        return f"{kind}, K = {r['k_01']:.2f}"
    if kind == "diverged":
        rate = _f(r.get("growth_rate_1_s"))
        return "diverged" + (f", grows at {rate:.3g} 1/s" if math.isfinite(rate) else "")
    return kind


def bifurcation_plot(src, width=640, height=400, **fig_kw):
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title="bifurcation diagram: Poincare samples (once per base period) of y about each run's mean",
        x_axis_label="f_base [Hz]",
        y_axis_label="y at the Poincare section [um]",
        width=width,
        height=height,
        tools=TOOLS,
        **fig_kw,
    )
    r = fig.scatter("f", "y", source=src, color="color", size=4, legend_field="kind")
    fig.add_tools(models.HoverTool(tooltips=[("f_base", "@f{0.0} Hz"), ("", "@label")], renderers=[r]))
    fig.legend.location = "top_left"
    return fig


# ---------------------------------------------------------------------------------------------- run-up
def cascade_columns(rows: list) -> dict:
    """The run-up's cascade as rectangles: per frame and frequency bin, speed [rpm], frequency [Hz], their
    sizes and log10 of the amplitude [um]."""
    out = dict(speed=[], f=[], w=[], h=[], level=[])
    for r in rows:
        f = np.asarray(r["spec_f_hz"], float)
        a = np.asarray(r["spec_a_m"], float)
        if len(f) < 2:
            continue
        h = np.gradient(f)
        out["speed"] += [r["speed_rpm"]] * len(f)
        out["f"] += f.tolist()
        out["w"] += [r.get("frame_rpm", 0.0)] * len(f)
        out["h"] += h.tolist()
        out["level"] += np.log10(np.maximum(a * 1e6, 1e-6)).tolist()
    return out


def envelope_columns(speed_rpm, amp_y_m) -> dict:
    return dict(speed=list(speed_rpm), amp=[a * 1e6 for a in amp_y_m])


def runup_plots(env_src, cascade_src, lines_src, cross_src, f_max_hz: float, width=640, height=300, **fig_kw):
    """(envelope against speed with the critical-speed crossings marked at 0, cascade of spectra against speed
    as a colour map [log10 um] with 1X, the VC line and the crossings)."""
    plotting, models, _ = _bk()
    env = plotting.figure(
        title="run-up: single amplitude of y against speed (triangles: Campbell crossings with 1X and VC)",
        x_axis_label="speed [rpm]",
        y_axis_label="amplitude [um]",
        width=width,
        height=height,
        tools=TOOLS,
        **fig_kw,
    )
    env.line("speed", "amp", source=env_src, color=COLORS[0])
    marks = env.scatter("speed", "zero", source=cross_src, marker="triangle", size=10, color="black")
    env.add_tools(models.HoverTool(tooltips=[("", "@line @speed{0} rpm, @freq{0.0} Hz, @whirl")], renderers=[marks]))
    mapper = models.LinearColorMapper(palette="Viridis256", low=-3, high=2)
    cas = plotting.figure(
        title="cascade: spectrum of y against speed (colour: log10 amplitude [um]), 1X and VC dashed",
        x_axis_label="speed [rpm]",
        y_axis_label="frequency [Hz]",
        y_range=(0, f_max_hz),
        width=width,
        height=height + 60,
        tools=TOOLS,
        **fig_kw,
    )
    cas.rect(
        "speed", "f", "w", "h", source=cascade_src, fill_color={"field": "level", "transform": mapper}, line_color=None
    )
    cas.multi_line("xs", "ys", source=lines_src, color="white", line_dash="dashed", line_width=1.5)
    cas.scatter("speed", "freq", source=cross_src, marker="circle", size=9, fill_alpha=0, line_color="white")
    cas.add_layout(models.ColorBar(color_mapper=mapper, title="log10 um"), "right")
    return env, cas


# ---------------------------------------------------------------------------------------------- ring design
def ring_design_plot(rows: list, meta: dict, width=640, height=360, **fig_kw):
    """The ring designer's evaluations: objective against the rings' k1 (log), coloured by loss factor, feasible
    candidates as circles and infeasible ones (an unstable or unsolved point in the band) as crosses at their
    peak; the Pareto front as a line, the baseline as a dashed level, the best design as a star."""
    plotting, models, _ = _bk()
    what = meta["objective"]
    scale = 1.0 if what == "transmissibility" else 1e6
    fig = plotting.figure(
        title=f"ring design: worst {what} over the band (x: a point unstable or unsolved)",
        x_axis_label="ring k1 [N/m]",
        y_axis_label=what if what == "transmissibility" else "p-p y [um]",
        x_axis_type="log",
        width=width,
        height=height,
        tools=TOOLS,
        **fig_kw,
    )
    cands = [r for r in rows if r["stage"] != "baseline" and r["objective"] is not None]
    mapper = models.LinearColorMapper(
        palette="Viridis256",
        low=min((r["loss_factor"] for r in cands), default=0.0),
        high=max((r["loss_factor"] for r in cands), default=1.0),
    )
    for feasible, marker in ((True, "circle"), (False, "x")):
        part = [r for r in cands if r["feasible"] is feasible]
        src = models.ColumnDataSource(
            dict(
                k=[r["stiffness_n_m"] for r in part],
                v=[r["objective"] * scale for r in part],
                eta=[r["loss_factor"] for r in part],
                at=[r["at_hz"] for r in part],
                stage=[r["stage"] for r in part],
            )
        )
        fig.scatter("k", "v", source=src, marker=marker, size=9, color={"field": "eta", "transform": mapper})
    front = meta["front"]
    if front:
        fig.line([r["stiffness_n_m"] for r in front], [r["objective"] * scale for r in front], color="black")
    base = meta["baseline"]
    if base["objective"] is not None:
        fig.add_layout(models.Span(location=base["objective"] * scale, dimension="width", line_dash="dashed"))
    best = meta["best"]
    if best is not None:
        fig.scatter([best["stiffness_n_m"]], [best["objective"] * scale], marker="star", size=18, color=COLORS[1])
    fig.add_layout(models.ColorBar(color_mapper=mapper, title="loss factor"), "right")
    fig.add_tools(
        models.HoverTool(
            tooltips=[("k1", "@k{0.000a} N/m"), ("loss", "@eta{0.000}"), ("worst", "@v{0.000}"), ("at", "@at Hz")]
        )
    )
    return fig
