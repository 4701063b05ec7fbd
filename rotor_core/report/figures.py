"""Bokeh figure functions, shared by the offline report and the dashboard.

Each ``*_plot`` draws from a ``ColumnDataSource`` with the fields it names, so the report passes a source built
from a finished result and the dashboard passes the source it streams into. Units on screen: um for
displacements, Hz, rpm; the data stay SI until these functions' callers scale them.
"""

from __future__ import annotations

import math

import numpy as np

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def _bk():
    from bokeh import layouts, models, plotting

    return plotting, models, layouts


def source(**columns):
    """A ColumnDataSource of the given columns (arrays or lists)."""
    _, models, _ = _bk()
    return models.ColumnDataSource({k: list(v) if not isinstance(v, np.ndarray) else v for k, v in columns.items()})


def subtitle(fig, text: str) -> None:
    """A line of detail under a figure's title (issue 38 item 7: titles that fit, the detail beneath)."""
    _, models, _ = _bk()
    fig.add_layout(models.Title(text=text, text_font_size="8pt", text_font_style="italic"), "above")


def div(text: str, width: int = 1100):
    _, models, _ = _bk()
    return models.Div(text=text, width=width)


def fmt(v, unit: str = "", digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}g}{unit}"


# ---------------------------------------------------------------------------------------------- plots on sources
def orbit_plot(src, title: str, width=260, height=260, color=COLORS[0], equal_aspect=False, **fig_kw):
    """Orbit from fields ``x``, ``y`` [um]."""
    plotting, _, _ = _bk()
    fig = plotting.figure(
        title=title,
        width=width,
        height=height,
        x_axis_label="x [um]",
        y_axis_label="y [um]",
        tools=TOOLS,
        match_aspect=equal_aspect,
        **fig_kw,
    )
    fig.line("x", "y", source=src, line_width=1, color=color)
    return fig


def waveform_plot(src, title: str = "waveforms", width=560, height=250, **fig_kw):
    """X and Y against time from fields ``t`` [s], ``x``, ``y`` [um]."""
    plotting, _, _ = _bk()
    fig = plotting.figure(
        title=title,
        width=width,
        height=height,
        x_axis_label="t [s]",
        y_axis_label="displacement [um]",
        tools=TOOLS,
        **fig_kw,
    )
    fig.line("t", "x", source=src, color=COLORS[0], legend_label="x")
    fig.line("t", "y", source=src, color=COLORS[1], legend_label="y")
    fig.legend.location = "top_left"
    return fig


def spectrum_plot(src, title: str, axes=("x", "y"), width=560, height=260, log=True, **fig_kw):
    """Amplitude spectra (log scale, or linear) from fields ``f`` [Hz] and ``a_x``, ``a_y`` [m]."""
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title=title,
        width=width,
        height=height,
        y_axis_type="log" if log else "linear",
        x_axis_label="frequency [Hz]",
        y_axis_label="amplitude [m]",
        tools=TOOLS,
        **fig_kw,
    )
    for axis in axes:
        fig.line("f", f"a_{axis}", source=src, color=COLORS[0] if axis == "x" else COLORS[1], legend_label=axis)
    fig.add_tools(
        models.HoverTool(tooltips=[("f [Hz]", "@f{0.0}")] + [(f"{a} [m]", f"@a_{a}{{0.00e0}}") for a in axes])
    )
    fig.legend.location = "top_right"
    return fig


def frequency_marks(fig, marks, with_labels: bool = False) -> list:
    """Dashed vertical lines with labels at (frequency, label) pairs; returns the Span models (with
    ``with_labels``: (Span, Label) pairs, to move both)."""
    _, models, _ = _bk()
    spans = []
    for f, label in marks:
        span = models.Span(location=f, dimension="height", line_dash="dashed", line_color="#888")
        fig.add_layout(span)
        text = models.Label(x=f, y=5, y_units="screen", text=label, text_font_size="8pt", text_color="#555")
        fig.add_layout(text)
        spans.append((span, text) if with_labels else span)
    return spans


TABLE_FIELDS = [
    ("direction", "dir", 40),
    ("freq_hz", "frequency [Hz]", 100),
    ("amplitude_um", "amplitude [um]", 100),
    ("relation", "relation", 220),
    ("order", "order", 50),
]


def table_columns(rows: list) -> dict:
    """Combination-table rows as the columns :func:`tone_datatable` shows (amplitudes in um)."""
    return dict(
        direction=[r["direction"] for r in rows],
        freq_hz=[round(r["freq_hz"], 2) for r in rows],
        amplitude_um=[float(f"{r['amplitude_m'] * 1e6:.4g}") for r in rows],
        relation=[r["relation"] or "unexplained" for r in rows],
        order=["" if r.get("order") is None else r["order"] for r in rows],
    )


def tone_datatable(src, width=560, height=220):
    _, models, _ = _bk()
    cols = [models.TableColumn(field=f, title=t, width=w) for f, t, w in TABLE_FIELDS]
    return models.DataTable(source=src, columns=cols, width=width, height=height, index_position=None)


def campbell_plot(camp: dict, title: str, width=540, height=360, f_max_hz=300.0):
    """Campbell diagram from a :class:`~rotor_core.modal.CampbellDiagram` dict: modes coloured by whirl, 1X and
    VC lines, crossings marked."""
    plotting, _, _ = _bk()
    fig = plotting.figure(
        title=title,
        width=width,
        height=height,
        x_axis_label="speed [rpm]",
        y_axis_label="frequency [Hz]",
        y_range=(0, f_max_hz),
        tools=TOOLS + ",hover",
    )
    s = np.asarray(camp["speeds_rpm"])
    F = np.asarray(camp["frequencies_hz"])
    for j in range(F.shape[1]):
        w = [row[j] for row in camp["whirl"]]
        forward = w.count("forward") >= w.count("backward")
        fig.line(
            s,
            F[:, j],
            color=COLORS[0] if forward else COLORS[1],
            line_width=1.5,
            legend_label="forward" if forward else "backward",
        )
    fig.line(s, s / 60, color="black", line_dash="dashed", legend_label="1X")
    if camp.get("b_n") is not None:  # no VC line without ball bearings
        fig.line(s, camp["b_n"] * s / 60, color="#777", line_dash="dotted", legend_label=f"VC ({camp['b_n']:g}X)")
    for cr, mk in ((camp["crossings_1x"], "circle"), (camp["crossings_vc"], "square")):
        if cr:
            fig.scatter([k["speed_rpm"] for k in cr], [k["freq_hz"] for k in cr], marker=mk, size=7, color="black")
    fig.legend.location = "top_left"
    return fig


def least_damping_plot(camp: dict, width=540, height=200):
    plotting, models, _ = _bk()
    s = np.asarray(camp["speeds_rpm"])
    fig = plotting.figure(
        title="least damping ratio vs speed",
        width=width,
        height=height,
        x_axis_label="speed [rpm]",
        y_axis_label="min zeta",
        tools=TOOLS,
    )
    fig.line(s, np.asarray(camp["damping_ratios"]).min(axis=1), color=COLORS[2], legend_label="static equilibrium")
    if camp.get("closed_clearance_min_zeta") is not None:
        fig.line(s, np.asarray(camp["closed_clearance_min_zeta"]), color=COLORS[1], legend_label="clearance closed")
    fig.add_layout(models.Span(location=0, dimension="width", line_color="red"))
    return fig


# ---------------------------------------------------------------------------------------------- study cases
def case_title(case) -> str:
    return f"{case['key']} ({case.get('ring_model', '?')} ring)"


def case_color(case) -> str:
    return COLORS[0] if case.get("ring_model") == "skew" else COLORS[2]


def status_label(fig, case) -> None:
    """Write why a case has nothing to draw (diverged at t, failed) under its empty plot."""
    _, models, _ = _bk()
    when = case.get("diverged_at_s")
    text = f"diverged at {when:.3f} s" if case.get("diverged") and when is not None else case.get("status", "?")
    fig.add_layout(models.Title(text=text, text_color="#d62728", align="center"), "below")
    fig.scatter([0], [0], size=0)


def case_orbit(case, width=260, height=260):
    """A study case's orbit about its mean (axes scale independently, as in the paper's orbit plots)."""
    if case.get("status") == "ok" and "x" in case:
        src = source(x=(np.asarray(case["x"]) - case["x_mean"]) * 1e6, y=(np.asarray(case["y"]) - case["y_mean"]) * 1e6)
    else:
        src = source(x=[], y=[])
    fig = orbit_plot(src, case_title(case), width, height, color=case_color(case))
    fig.xaxis.axis_label, fig.yaxis.axis_label = "x - mean [um]", "y - mean [um]"
    if "hb_x" in case:  # the harmonic-balance orbit at the same instants, about the same mean
        ok = case.get("status") == "ok" and "x" in case
        mx, my = (case["x_mean"], case["y_mean"]) if ok else (np.mean(case["hb_x"]), np.mean(case["hb_y"]))
        fig.line(
            (np.asarray(case["hb_x"]) - mx) * 1e6,
            (np.asarray(case["hb_y"]) - my) * 1e6,
            color="black",
            line_width=1,
            line_dash="solid" if case.get("hb_stable") else "dashed",
            legend_label="harmonic balance" + ("" if case.get("hb_stable") else ", unstable"),
        )
        fig.legend.label_text_font_size = "7pt"
        fig.legend.location = "top_left"
        fig.legend.background_fill_alpha = 0.5
    if not (case.get("status") == "ok" and "x" in case):
        status_label(fig, case)
    return fig


def case_spectrum(case, axis="y", width=420, height=220, marks=()):
    f, a = case.get(f"spec_f_{axis}"), case.get(f"spec_a_{axis}")
    have = f is not None and len(f)
    src = source(f=np.asarray(f) if have else [], **{f"a_{axis}": np.maximum(np.asarray(a), 1e-13) if have else []})
    fig = spectrum_plot(src, f"{axis.upper()} spectrum, {case_title(case)}", axes=(axis,), width=width, height=height)
    if have:
        frequency_marks(fig, marks)
    else:
        status_label(fig, case)
    return fig


def grid(figs, ncols):
    _, _, layouts = _bk()
    return layouts.gridplot([figs[i : i + ncols] for i in range(0, len(figs), ncols)], toolbar_location="right")


# ---------------------------------------------------------------------------------------------- the machine
def rotor_drawing(model, width=1000, height=260):
    """The machine as an engineer checks it first: shaft sections to scale (outer and inner radius, mirrored
    about the axis), disks (bars at their nodes as tall as the uniform disk of their mass and polar inertia: a
    disk is its inertia, not a shape), couplings (dashed), and
    each bearing station below its node, named (its parts, law, ring and support, on hover). Axial position [m]
    against radius [mm]."""
    plotting, models, _ = _bk()
    from ..elements.shaft import assemble_line

    z = assemble_line(model).node_z_m
    fig = plotting.figure(
        title=f"{model.name}: {model.n_nodes} nodes, {len(model.bearings)} bearings",
        width=width,
        height=height,
        x_axis_label="axial position [m]",
        y_axis_label="radius [mm]",
        tools=TOOLS,
    )
    node = 0
    r_max = 0.0
    for k, shaft in enumerate(model.shafts):
        if k:
            node += 1
        for sec in shaft.sections:
            o_r, i_r = sec.diameters_right
            z0, z1 = z[node], z[node + sec.n_elements]
            for sign in (1, -1):
                outer = [sign * 500 * sec.outer_diameter_m, sign * 500 * o_r]
                inner = [sign * 500 * sec.inner_diameter_m, sign * 500 * i_r]
                fig.patch([z0, z1, z1, z0], [outer[0], outer[1], inner[1], inner[0]], color="#8c8c8c", alpha=0.8)
            r_max = max(r_max, 500 * sec.outer_diameter_m, 500 * o_r)
            node += sec.n_elements
    length = z[-1] - z[0] or 1.0
    disks = dict(left=[], right=[], bottom=[], top=[], name=[], radius=[], mass=[])
    for d in model.disks:
        # to scale: the uniform disk of its mass and polar inertia (I_p = m r^2 / 2); a point mass (no inertia)
        # as a bar twice the shaft's largest radius (issue 38 item 7: a 350 mm impeller was a 100 mm bar)
        r_disk = 1e3 * math.sqrt(2.0 * d.polar_inertia_kgm2 / d.mass_kg) if d.mass_kg > 0 else 0.0
        h = r_disk if r_disk > 0 else max(2.0 * r_max, 1.0)
        w = 0.01 * length
        disks["left"].append(z[d.node] - w / 2)
        disks["right"].append(z[d.node] + w / 2)
        disks["bottom"].append(-h)
        disks["top"].append(h)
        disks["name"].append(d.name)
        disks["radius"].append(f"{r_disk:.4g} mm (uniform disk of its I_p)" if r_disk > 0 else "a point mass")
        disks["mass"].append(d.mass_kg)
    reach = max([r_max, *disks["top"]])  # the largest radius drawn [mm]
    if disks["name"]:
        bars = fig.quad("left", "right", "top", "bottom", source=source(**disks), color=COLORS[3], alpha=0.7)
        fig.add_tools(
            models.HoverTool(
                tooltips=[("disk", "@name"), ("radius", "@radius"), ("mass", "@mass kg")], renderers=[bars]
            )
        )
    last = {s.name: b for s, (_, b) in zip(model.shafts, model.shaft_node_ranges())}
    for c in model.couplings:
        zc = z[last[c.upstream]]
        fig.line([zc, zc], [-1.2 * reach, 1.2 * reach], color=COLORS[4], line_width=3, line_dash="dashed")
    rows = dict(z=[], y=[], name=[], parts=[])
    for b in model.bearings:
        parts = [b.law.kind + " bearing"]
        if b.ring is not None:
            parts.append(f"{b.ring.law} ring")
        if b.support is not None:
            parts.append("support")
        rows["z"].append(z[b.node])
        rows["y"].append(-1.3 * reach)
        rows["name"].append(b.name)
        rows["parts"].append(", ".join(parts))
    src = source(**rows)
    marks = fig.scatter("z", "y", source=src, marker="triangle", size=14, color=COLORS[0])
    # every label inside the frame: centred under its station, the ranges padded for them
    fig.add_layout(
        models.LabelSet(x="z", y="y", text="name", source=src, y_offset=-20, text_font_size="8pt", text_align="center")
    )
    fig.add_tools(
        models.HoverTool(tooltips=[("bearing", "@name"), ("parts", "@parts"), ("z [m]", "@z")], renderers=[marks])
    )
    fig.y_range = models.Range1d(-2.3 * reach, 1.4 * reach)
    fig.x_range = models.Range1d(z[0] - 0.06 * length, z[-1] + 0.06 * length)
    return fig


def mode_shape_columns(shape: dict | None, node_z_m=None) -> dict:
    """A mode shape's (:func:`rotor_core.analysis.mode_shapes.mode_shape`) columns for
    :func:`mode_shape_figure`: x and y at phase 0 and a quarter period on (x(t) = Re(X e^{i w t}): -Im X at
    w t = pi / 2), the orbit's semi-major axis as the envelope; ``node_z_m`` where the shape does not carry it
    (a Campbell row's); None: empty."""
    keys = ("z", "x", "y", "x_later", "y_later", "envelope", "below")
    if shape is None:
        return {k: [] for k in keys}
    return dict(
        z=list(shape.get("node_z_m", node_z_m)),
        x=shape["x_re"],
        y=shape["y_re"],
        x_later=[-v for v in shape["x_im"]],
        y_later=[-v for v in shape["y_im"]],
        envelope=shape["semi_major"],
        below=[-v for v in shape["semi_major"]],
    )


def mode_shape_titles(shape: dict | None) -> tuple[str, str]:
    """(title, subtitle) of a shape: its index, frequency, whirl and damping; its largest strain-energy shares."""
    if shape is None:
        return "mode shape: tap a mode on the Campbell diagram", ""
    shares = sorted(shape["strain_energy_share"].items(), key=lambda kv: -kv[1])[:3]
    energy = ", ".join(f"{k} {100 * v:.0f}%" for k, v in shares)
    head = f"mode {shape['index']}: {shape['freq_hz']:.2f} Hz {shape['whirl']}, zeta {shape['damping_ratio']:.4f}"
    return head, f"strain energy: {energy}"


def mode_shape_figure(src, titles: tuple[str, str], bearing_z_m=(), width=620, height=240, **fig_kw):
    """A mode shape from ``src`` (:func:`mode_shape_columns`): x and y at phase 0 (solid) and a quarter period
    on (dashed), the orbit's size as the envelope (largest 1), the bearing stations marked; ``titles``:
    :func:`mode_shape_titles` (the figure's ``title`` and its second title, ``above[0]``)."""
    plotting, models, _ = _bk()
    fig = plotting.figure(
        title=titles[0],
        width=width,
        height=height,
        x_axis_label="axial position [m]",
        y_axis_label="deflection (largest orbit 1)",
        tools=TOOLS,
        **fig_kw,
    )
    fig.varea("z", "below", "envelope", source=src, color="#cccccc", alpha=0.5, legend_label="orbit size")
    fig.line("z", "x", source=src, color=COLORS[0], line_width=2, legend_label="x")
    fig.line("z", "y", source=src, color=COLORS[1], line_width=2, legend_label="y")
    fig.line("z", "x_later", source=src, color=COLORS[0], line_dash="dashed", legend_label="x, 1/4 period on")
    fig.line("z", "y_later", source=src, color=COLORS[1], line_dash="dashed", legend_label="y, 1/4 period on")
    if len(bearing_z_m):
        fig.scatter(list(bearing_z_m), [-1.05] * len(bearing_z_m), marker="triangle", size=11, color="black")
    fig.add_layout(models.Title(text=titles[1], text_font_size="9pt"), "above")
    legend = fig.legend[0]
    legend.label_text_font_size = "8pt"
    legend.click_policy = "hide"
    fig.add_layout(legend, "right")  # beside the axes, off the curves
    return fig


def mode_shape_plot(shape: dict, bearing_z_m=(), width=620, height=240):
    """One mode's shape along the shaft, drawn at once (the report's): :func:`mode_shape_figure`."""
    return mode_shape_figure(source(**mode_shape_columns(shape)), mode_shape_titles(shape), bearing_z_m, width, height)
