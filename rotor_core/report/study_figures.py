"""The studies' figures (:mod:`rotor_core.studies`), shared by the dashboard's study views and the study
report: ``*_columns(rows)`` turns a study's rows (SI) into a source's columns in display units (um, mm, Hz, rpm),
and ``*_plot(src, ...)`` draws from such a source, so the dashboard streams the same columns into the same
figures that the offline report fills at once.
"""

from __future__ import annotations

import math

import numpy as np

from .figures import COLORS, TOOLS, _bk, subtitle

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


#: a tracked mode's marker by its line's whirl (analysis.mode_tracking.line_whirl)
WHIRL_MARKERS = {"forward": "triangle", "backward": "inverted_triangle"}
#: the damping ratio's colour scale on the Campbell lines: red at or below 0 (growing), green at 20 % and above
ZETA_RANGE = (0.0, 0.2)


def campbell_columns(rows: list) -> dict:
    """One point per mode and speed: speed [rpm], frequency [Hz], damping ratio, its whirl at that speed, the
    tracked line it belongs to (``analysis.mode_tracking``), that line's whirl and marker, and which row and mode
    of the study it is."""
    from ..analysis.mode_tracking import track_modes

    out = dict(speed=[], freq=[], zeta=[], whirl=[], line=[], line_whirl=[], marker=[], row=[], mode=[])
    for k, line in enumerate(track_modes(rows)):
        for i, j in line["points"]:
            r = rows[i]
            out["row"].append(i)
            out["mode"].append(j)
            out["speed"].append(r["speed_rpm"])
            out["freq"].append(r["frequencies_hz"][j])
            out["zeta"].append(r["damping_ratios"][j])
            out["whirl"].append(r["whirl"][j])
            out["line"].append(k)
            out["line_whirl"].append(line["whirl"])
            out["marker"].append(WHIRL_MARKERS.get(line["whirl"], "circle"))
    return out


def campbell_segment_columns(points: dict) -> dict:
    """The tracked lines as segments between consecutive speeds of each (``points``: :func:`campbell_columns`),
    each coloured by the mean damping ratio of its ends."""
    out = dict(x0=[], y0=[], x1=[], y1=[], zeta=[], line_whirl=[])
    n = len(points["line"])
    for a in range(n - 1):
        b = a + 1
        if points["line"][a] == points["line"][b]:
            out["x0"].append(points["speed"][a])
            out["y0"].append(points["freq"][a])
            out["x1"].append(points["speed"][b])
            out["y1"].append(points["freq"][b])
            out["zeta"].append(0.5 * (points["zeta"][a] + points["zeta"][b]))
            out["line_whirl"].append(points["line_whirl"][a])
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
        line_whirl=[c.get("line_whirl") or c.get("whirl") or "" for c in crossings],
        zeta=[c.get("damping_ratio", float("nan")) for c in crossings],
        zero=[0.0] * len(crossings),
    )


def crossing_table(src, width=560, height=200):
    """The critical speeds (the mode lines' crossings with 1X and the VC line) as a table."""
    _, models, _ = _bk()
    number = lambda f: models.NumberFormatter(format=f)  # noqa: E731
    cols = [
        models.TableColumn(field="line", title="line", width=60),
        models.TableColumn(field="speed", title="speed [rpm]", formatter=number("0"), width=90),
        models.TableColumn(field="freq", title="frequency [Hz]", formatter=number("0.0"), width=100),
        models.TableColumn(field="line_whirl", title="mode (tracked)", width=110),
        models.TableColumn(field="zeta", title="damping ratio", formatter=number("0.0000"), width=100),
    ]
    return models.DataTable(source=src, columns=cols, width=width, height=height, index_position=None)


def campbell_live_plot(
    src, unstable_src, lines_src, cross_src, width=640, height=400, f_max_hz=400.0, seg_src=None, **fig_kw
):
    """The Campbell diagram as ROSS users read it: each mode followed across speeds as a line coloured by its
    damping ratio (``seg_src``: :func:`campbell_segment_columns`), its points marked by the line's whirl
    (triangle forward, inverted backward, circle planar), 1X and the VC line in the legend, crossings circled,
    red crosses where a mode grows with the clearance closed."""
    plotting, models, _ = _bk()
    from bokeh.palettes import RdYlGn11
    from bokeh.transform import linear_cmap

    fig = plotting.figure(
        title="Campbell diagram about static equilibrium",
        x_axis_label="speed [rpm]",
        y_axis_label="frequency [Hz]",
        y_range=(0, f_max_hz),
        width=width,
        height=height,
        tools=TOOLS + ",tap",
        **fig_kw,
    )
    subtitle(fig, "colour: damping ratio; marker: the mode's whirl; x: unstable with the clearance closed")
    lo, hi = ZETA_RANGE
    palette = tuple(reversed(RdYlGn11))  # red (little or negative damping) to green
    cmap = linear_cmap("zeta", palette, lo, hi, low_color="#67001f", high_color=palette[-1])
    if seg_src is not None:
        fig.segment("x0", "y0", "x1", "y1", source=seg_src, line_color=cmap, line_width=2.5)
    modes = fig.scatter(
        "speed",
        "freq",
        source=src,
        marker="marker",
        fill_color=cmap,
        line_color="#333",
        size=7,
        legend_field="line_whirl",
    )
    bad = fig.scatter("speed", "freq", source=unstable_src, marker="x", size=11, line_width=2, color="red")
    fig.multi_line(
        "xs", "ys", source=lines_src, color="color", line_dash="dashed", line_width=1.5, legend_field="label"
    )
    fig.scatter("speed", "freq", source=cross_src, marker="circle", size=9, fill_alpha=0, line_color="black")
    fig.add_tools(
        models.HoverTool(
            tooltips=[
                ("speed", "@speed{0} rpm"),
                ("f", "@freq{0.0} Hz"),
                ("zeta", "@zeta{0.0000}"),
                ("whirl here", "@whirl"),
                ("mode", "@line_whirl"),
            ],
            renderers=[modes, bad],
        )
    )
    fig.add_layout(
        models.ColorBar(color_mapper=cmap["transform"], title="damping ratio", width=10, location=(0, 0)), "right"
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


# ---------------------------------------------------------------------------------------------- criticals
def bode_columns(meta: dict | None) -> dict:
    """The unbalance response of a criticals study (``meta["bode"]``): speed [rpm], semi-major axis, x and y
    amplitudes [um] and phases [deg], and x as a point of the polar plot [um]."""
    b = (meta or {}).get("bode")
    if not b:
        return dict(speed=[], semi=[], amp_x=[], amp_y=[], phase_x=[], phase_y=[], re=[], im=[])
    um = lambda v: [1e6 * q for q in v]  # noqa: E731
    return dict(
        speed=list(b["speed_rpm"]),
        semi=um(b["semi_major_m"]),
        amp_x=um(b["amp_x_m"]),
        amp_y=um(b["amp_y_m"]),
        phase_x=list(b["phase_x_deg"]),
        phase_y=list(b["phase_y_deg"]),
        re=um(b["x_re_m"]),
        im=um(b["x_im_m"]),
    )


def criticals_columns(rows: list, meta: dict | None) -> dict:
    """Each critical speed where the Bode magnitude draws it (its orbit's semi-major axis there [um]), with its
    verdict as a label; and the operating band (``lo``, ``hi`` [rpm], one row) in ``band_*``."""
    b = (meta or {}).get("bode")
    speeds = [r["speed_rpm"] for r in rows]
    y = list(np.interp(speeds, b["speed_rpm"], np.asarray(b["semi_major_m"]) * 1e6)) if b and speeds else []
    text = [
        f"{r['speed_rpm']:.0f} rpm, AF {r['amplification_factor']:.3g}: {'passes' if r['passes'] else 'FAILS'}"
        if r.get("amplification_factor") is not None
        else f"{r['speed_rpm']:.0f} rpm"
        for r in rows
    ]
    color = [COLORS[2] if r["passes"] else "#d62728" for r in rows]
    dy = [4 + 12 * (i % 2) for i in range(len(rows))]  # neighbouring criticals' labels one above the other
    return dict(speed=speeds, semi=y, text=text, color=color, dy=dy)


def bode_plots(bode_src, crit_src, band_rpm, band_src=None, **fig_kw) -> list:
    """Bode magnitude (the orbit's semi-major axis, log) and phase against speed, the operating band shaded and
    each critical marked with its verdict; the polar plot of x (real against imaginary, equal aspect)."""
    plotting, models, _ = _bk()
    band_src = band_src or models.ColumnDataSource(dict(lo=[band_rpm[0]], hi=[band_rpm[1]]))
    kw = dict(width=640, height=300, tools=TOOLS, **fig_kw)
    mag = plotting.figure(
        title="unbalance response (Bode)",
        x_axis_label="speed [rpm]",
        y_axis_label="semi-major axis [um]",
        y_axis_type="log",
        **kw,
    )
    subtitle(mag, "the orbit's semi-major axis at the node; shaded: the operating band")
    mag.vstrip(x0="lo", x1="hi", source=band_src, fill_color="orange", fill_alpha=0.15, line_alpha=0)
    mag.line("speed", "semi", source=bode_src, color=COLORS[0], legend_label="semi-major")
    mag.line("speed", "amp_y", source=bode_src, color=COLORS[1], line_dash="dashed", legend_label="|y|")
    mag.scatter("speed", "semi", source=crit_src, marker="diamond", size=12, color="color")
    mag.add_layout(
        models.LabelSet(
            x="speed", y="semi", text="text", source=crit_src, x_offset=6, y_offset="dy", text_font_size="8pt"
        )
    )
    mag.legend.location = "top_left"
    phase = plotting.figure(
        title="phase lag of x and y behind the unbalance",
        x_axis_label="speed [rpm]",
        y_axis_label="phase lag [deg]",
        x_range=mag.x_range,
        **kw,
    )
    phase.vstrip(x0="lo", x1="hi", source=band_src, fill_color="orange", fill_alpha=0.15, line_alpha=0)
    phase.line("speed", "phase_x", source=bode_src, color=COLORS[0], legend_label="x")
    phase.line("speed", "phase_y", source=bode_src, color=COLORS[1], line_dash="dashed", legend_label="y")
    phase.legend.location = "top_left"
    polar = plotting.figure(
        title="polar plot of x (speed along the curve)",
        x_axis_label="Re x [um]",
        y_axis_label="Im x [um]",
        match_aspect=True,
        width=380,
        height=380,
        tools=TOOLS,
        **fig_kw,
    )
    polar.line("re", "im", source=bode_src, color=COLORS[0])
    polar.add_tools(models.HoverTool(tooltips=[("speed", "@speed{0} rpm"), ("|x|", "@amp_x{0.000} um")]))
    return [mag, phase, polar]
