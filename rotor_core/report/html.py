"""Writing reports: one offline HTML file (Bokeh ``file_html`` with inline resources) and its data as JSON."""

from __future__ import annotations

import datetime as _dt
import html
import json
import math
import os
import subprocess

import numpy as np

from ..atomic import atomic_open
from ..elements.ring_laws import ring_law
from ..params import RotorParams, assumption_text
from ..version import __version__
from . import sections as sec
from .figures import (
    _bk,
    div,
    frequency_marks,
    orbit_plot,
    source,
    spectrum_plot,
    table_columns,
    tone_datatable,
    waveform_plot,
)


def code_version() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        rev = ""
    return f"rotor_core {__version__}" + (f" (git {rev})" if rev else "")


def jsonable(obj):
    """Plain JSON types; floats to 7 significant digits (plenty for plots, half the size); non-finite -> null."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return float(f"{v:.7g}") if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_html(layout, path: str, title: str) -> None:
    from bokeh.embed import file_html
    from bokeh.resources import INLINE

    with atomic_open(path) as fh:  # an interrupted report leaves the old file or none
        fh.write(file_html(layout, resources=INLINE, title=title))


def param_docs() -> dict:
    """Every parameter's doc string, by name (the reports' parameter tables)."""
    return {k: RotorParams.param[k].doc or "" for k in RotorParams().values()}


def studies_report(studies: dict, out_dir: str) -> dict:
    """Write report.html and report_data.json into out_dir; returns their paths."""
    _, _, layouts = _bk()
    os.makedirs(out_dir, exist_ok=True)
    meta = studies.get("meta", {})
    presets = meta.get("presets", {})
    preset_text = "; ".join(
        f"'{name}': {v['ring_model']} ring, B_N = {v['b_n'] if v['b_n'] is not None else 'geometric'}, Rayleigh xi = "
        f"{100 * v['rayleigh_xi1']:.2g}%"
        + (f", ring reference {v['ring_reference_hz']:g} Hz" if ring_law(v["ring_model"]).uses_reference_hz else "")
        + f", imperfection {v.get('imperfection_m', 0.0) * 1e9:g} nm"
        for name, v in presets.items()
    )
    header = div(
        "<h1>Rotor - ball bearings - damping rings under base excitation: the paper's studies</h1>"
        f"<p>{html.escape(code_version())}, generated {_dt.datetime.now().isoformat(timespec='seconds')}, "
        f"{meta.get('n_cases', '?')} time simulations on {html.escape(str(meta.get('backend')))} in "
        f"{meta.get('wall_s', float('nan')):.0f} s{' (QUICK mode: shortened studies)' if meta.get('quick') else ''}."
        f" Every time-domain case runs with each preset: {html.escape(preset_text)}. Each case's parameters are in "
        "its title and in report_data.json; amplitudes at the middle node; spectra: Hann window, amplitude of a "
        "sinusoid (sqrt(2 P)).</p>"
    )
    blocks = [header] + [
        sec.params_block(v, param_docs(), f"Parameters of the '{name}' preset") for name, v in presets.items()
    ]
    modes = studies.get("modes", {})
    if modes:
        blocks.append(sec.modes_section({k: v for k, v in modes.items() if k != "no ring"}))
    if "fig6" in studies:
        blocks.append(sec.fig6_section(studies["fig6"]))
    if "fig7" in studies:
        blocks.append(sec.fig7_section(studies["fig7"], modes))
    if "fig8" in studies:
        blocks.append(sec.fig8_section(studies["fig8"], modes))
    if "fig9" in studies:
        blocks.append(
            sec.orbit_grid_section("Fig. 9: orbits and spectra against f_base", "fig9", studies["fig9"], spectra=True)
        )
        blocks.append(sec.table1_section(studies["fig9"]))
    if "fig10" in studies:
        blocks.append(
            sec.orbit_grid_section("Fig. 10: f_base = f_vc/3, f_vc/2, 2 f_vc, 3 f_vc", "fig10", studies["fig10"])
        )
    curves = studies.get("frc", [])
    if "fig11" in studies:
        blocks.append(sec.fig11_section(studies["fig11"], curves))
        blocks += _agreement(studies["fig11"], curves, "fig11", "base_frequency_hz", "base_amplitude_m")
    if "fig12_13" in studies:
        blocks.append(
            sec.orbit_grid_section(
                "Figs. 12-13: orbits against A at fixed f_base", "fig12_13", studies["fig12_13"], ncols=6
            )
        )
    if "fig14" in studies:
        blocks.append(sec.fig14_section(studies["fig14"], curves))
        blocks += _agreement(studies["fig14"], curves, "fig14", "base_amplitude_m", "base_frequency_hz")
    if "chaos" in studies:
        blocks.append(sec.chaos_section(studies["chaos"]))
    if "stability" in studies:
        blocks.append(sec.stability_section(studies["stability"], studies.get("stability_prediction", {})))
    html_path = os.path.join(out_dir, "report.html")
    write_html(layouts.column(*blocks), html_path, "rotor_core: the paper's studies")
    data_path = os.path.join(out_dir, "report_data.json")
    with atomic_open(data_path) as fh:
        json.dump(jsonable(dict(studies, version=code_version())), fh)
    return dict(html=html_path, data=data_path)


def _agreement(cases, curves, figure, x_key, group_key) -> list:
    """The harmonic balance's distance from a figure's time simulations, as a paragraph (none without curves)."""
    if not curves:
        return []
    return [div("<p>" + html.escape(sec.frc_agreement(cases, curves, figure, x_key, group_key)) + "</p>")]


def _um(v) -> str:
    return "-" if v is None else f"{v * 1e6:.3f}"


def run_report(result, path: str, steady=None, environment: dict | None = None) -> dict:
    """One simulation's report: orbit, waveforms, spectra, combination table, summary and parameters (offline
    HTML, and its data as JSON beside it). ``steady``: its SteadyState (made here if not given);
    ``environment``: a run in a foundation environment's summary (rotor_core.environment.summarise, with its
    spectra), whose figures and measures the report shows too."""
    from ..analysis import steady_state

    _, _, layouts = _bk()
    steady = steady or steady_state(result)
    x, y = result.orbit()
    p = result.params
    blocks = [
        div(
            f"<h1>rotor_core simulation report</h1><p>{html.escape(code_version())}, "
            f"{_dt.datetime.now().isoformat(timespec='seconds')}; assumptions: "
            f"{html.escape(assumption_text(p))}</p>"
        ),
        *run_figures(result, steady, environment),
    ]
    if steady.bearings:
        rows = "".join(
            f"<tr><td>{b['node']}</td><td>{_um(b['pp_x_m'])}</td><td>{_um(b['pp_y_m'])}</td><td>"
            + html.escape(
                ", ".join(f"{pk['freq_hz']:.1f} Hz {pk['amplitude_m'] * 1e6:.3g} um" for pk in b["peaks_x"][:4])
            )
            + "</td><td>"
            + html.escape(
                ", ".join(f"{pk['freq_hz']:.1f} Hz {pk['amplitude_m'] * 1e6:.3g} um" for pk in b["peaks_y"][:4])
            )
            + "</td></tr>"
            for b in steady.bearings
        )
        blocks.append(
            div(
                "<h3>Bearing nodes</h3><table border=1 cellpadding=3><tr><th>node</th><th>p-p X [um]</th>"
                f"<th>p-p Y [um]</th><th>peaks X</th><th>peaks Y</th></tr>{rows}</table>"
            )
        )
    summary = steady.to_dict()
    facts = ""
    for k, v in summary.items():  # motion in um (shown_column); the JSON beside keeps SI
        if isinstance(v, (list, dict)):
            continue
        head, scale = shown_column(k)
        text = cell_text(v * scale) if isinstance(v, float) else str(v)
        facts += f"<tr><td>{html.escape(head)}</td><td>{html.escape(text)}</td></tr>"
    blocks.append(div(f"<h3>Summary</h3><table border=1 cellpadding=3>{facts}</table>"))
    blocks.append(sec.params_block(p, param_docs(), "Parameters"))
    write_html(layouts.column(*blocks), path, "rotor_core simulation")
    data_path = os.path.splitext(path)[0] + ".json"
    with atomic_open(data_path) as fh:
        data = dict(summary=summary, params=p, version=code_version(), t=result.t, x=x, y=y)
        json.dump(jsonable(data if environment is None else dict(data, environment=environment)), fh)
    return dict(html=path, data=data_path)


def run_figures(result, steady, environment: dict | None = None) -> list:
    """One simulation's figures, as its report draws them (Bokeh models): the model's drawing, a divergence's
    cause, the foundation environment's figures, the node's orbit and waveforms, its spectra with the f_vc and
    f_base marks, the combination-resonance table. ``steady``: the run's SteadyState."""
    from ..analysis import peak_preserving

    _, _, layouts = _bk()
    x, y = result.orbit()
    p = result.params
    blocks = []
    if p.get("model", "paper") != "paper":
        from ..model.resolve import resolve_model
        from .figures import rotor_drawing

        blocks.append(rotor_drawing(resolve_model(p["model"])))
    if result.diverged:
        blocks.append(div(f"<p style='color:#d62728'><b>{html.escape(result.divergence_reason or '')}</b></p>"))
    if environment is not None:
        from .environment_figures import environment_blocks

        blocks += [div("<h3>Foundation environment</h3>"), *environment_blocks(environment)]
    if steady.spectrum is not None:
        xm, ym = (x - x.mean()) * 1e6, (y - y.mean()) * 1e6
        orbit = orbit_plot(source(x=xm, y=ym), "orbit at the node (about its mean)", 360, 360)
        wave = waveform_plot(source(t=result.t, x=xm, y=ym), "waveforms at the node", 640, 260)
        marks = [(result.f_vc_hz, "f_vc")]
        if p["base_amplitude_m"] > 0:
            marks.append((p["base_frequency_hz"], "f_base"))
        spec = steady.spectrum
        f_max = max(3 * result.f_vc_hz, 500.0)
        figs = []
        for axis, a in (("x", spec.a_x_m), ("y", spec.a_y_m)):
            f, av = peak_preserving(spec.f_hz, a, f_max, 3000)
            fig = spectrum_plot(
                source(f=f, **{f"a_{axis}": np.maximum(av, 1e-13)}),
                f"{axis.upper()} spectrum",
                axes=(axis,),
                width=560,
                height=260,
            )
            frequency_marks(fig, marks)
            figs.append(fig)
        blocks += [
            layouts.row(orbit, wave),
            layouts.row(*figs),
            div("<h3>Combination-resonance table</h3>"),
            tone_datatable(source(**table_columns(steady.combination_table)), 700, 300),
        ]
    return blocks


def modes_report(p: RotorParams, system, modes, shapes: list, path: str) -> dict:
    """The modes at one speed as an offline report: what they rest on, the machine drawn (a model), each shape
    given (:func:`mode_shape_plot`), then the table (frequency, damping, whirl, growth rate); their data as JSON
    beside it."""
    from .figures import grid, mode_shape_plot, rotor_drawing

    _, _, layouts = _bk()
    blocks = [
        div(
            f"<h1>rotor_core modes at {modes.speed_rpm:g} rpm</h1><p>{html.escape(code_version())}, "
            f"{_dt.datetime.now().isoformat(timespec='seconds')}; assumptions: "
            f"{html.escape(assumption_text(p))}; about the static equilibrium, the bearings' tangent there</p>"
        )
    ]
    if system.model is not None and p.model != "paper":
        blocks.append(rotor_drawing(system.model))
    if shapes:
        z = system.shaft.node_z_m
        stations = [float(z[node]) for _, node in system.stations]
        blocks += [div("<h3>Mode shapes</h3>"), grid([mode_shape_plot(sh, stations) for sh in shapes], 2)]
    rows = "".join(
        f"<tr><td>{k}</td><td>{f:.3f}</td><td>{z:.4f}</td><td>{html.escape(str(w))}</td><td>{lam.real:.4g}</td></tr>"
        for k, (f, z, w, lam) in enumerate(
            zip(modes.frequencies_hz, modes.damping_ratios, modes.whirl, modes.eigenvalues)
        )
    )
    blocks.append(
        div(
            "<h3>Modes</h3><table border=1 cellpadding=3><tr><th>mode</th><th>frequency [Hz]</th><th>zeta</th>"
            f"<th>whirl</th><th>growth rate [1/s]</th></tr>{rows}</table>"
        )
    )
    blocks.append(sec.params_block(p.values(), param_docs(), "Parameters"))
    write_html(layouts.column(*blocks), path, "rotor_core modes")
    data_path = os.path.splitext(path)[0] + ".json"
    with atomic_open(data_path) as fh:
        json.dump(jsonable(dict(modes=modes.to_dict(), shapes=shapes, params=p.values(), version=code_version())), fh)
    return dict(html=path, data=data_path)


#: the motion quantities (SI metres) a report's tables show in um (issue 38 item 7: one unit per kind of value)
MOTION_PREFIXES = ("pp_", "rms_", "peak_", "amp_", "semi_", "response_peak_", "growth_")


def shown_column(name: str) -> tuple[str, float]:
    """A table column's heading and scale as a report shows it: a motion [m] in um, an unbalance [kg m] in g mm;
    any other as it is (the JSON beside the report keeps SI)."""
    if name.endswith("_kgm"):
        return name[:-4] + " [g mm]", 1e6
    if name.endswith("_m") and name.startswith(MOTION_PREFIXES):
        return name[:-2] + " [um]", 1e6
    return name, 1.0


def shown_table(cols: list, rows: list) -> tuple[list, list]:
    """``cols`` and ``rows`` in the units a report shows (:func:`shown_column`)."""
    shown = [shown_column(str(c)) for c in cols]
    scaled = [
        [
            v * k if isinstance(v, (int, float)) and not isinstance(v, bool) and k != 1.0 else v
            for v, (_, k) in zip(r, shown)
        ]
        for r in rows
    ]
    return [h for h, _ in shown], scaled


def cell_text(v) -> str:
    """A table cell: floats to 5 digits, None and non-finite as -."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.5g}" if isinstance(v, float) else str(v)
