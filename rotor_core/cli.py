"""Command line: ``python -m rotor_core {modes,simulate,...}`` (also the ``rotor-core`` console script).

A thin layer over the Python API. Exit status: 0 ran, 2 bad input (one line on stderr naming the parameter and
its allowed range), 3 the simulation diverged (its JSON is still printed), 1 an internal error.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import threading
import time
from typing import Never

import numpy as np
import param

from . import cli_environment, paper
from .atomic import atomic_open, atomic_path
from .model.resolve import machine_text
from .params import (
    FIELDS,
    MAX_PARAMS_TEXT,
    ModelError,
    RotorParams,
    assumption_text,
    flag_params,
    time_step_of,
)
from .results import divergence_explanation

#: sweep flags: the parameter flags of every command, but the time step (a sweep sets it per case)
SWEEP_ALIASES = {flag: name for flag, name in flag_params().items() if flag != "--dt"}
EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_DIVERGED = 0, 1, 2, 3


class BadInput(Exception):
    """A user input error: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message) -> Never:  # one line, no usage dump
        raise BadInput(f"{self.prog}: {message}")


def _range_text(p: RotorParams, name: str) -> str:
    lo, hi = p.param[name].bounds
    return f"[{lo:g}, {hi:g}]"


def set_param(p: RotorParams, name: str, value, flag: str) -> None:
    """Set one parameter, turning any rejection into a one-line BadInput naming the flag and its range."""
    par = p.param[name]
    if isinstance(value, float) and not math.isfinite(value):
        raise BadInput(f"{flag}: must be a finite number, got {value}")
    bounds = getattr(par, "bounds", None)
    if bounds is not None and value is not None:
        lo, hi = bounds
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise BadInput(
                f"{flag}: {value:g} is outside the allowed range {_range_text(p, name)} ({par.doc.split('.')[0]})"
            )
    try:
        setattr(p, name, value)
    except ValueError as e:
        raise BadInput(f"{flag}: {e}") from None


def _flag(sp, name: str, **kw) -> None:
    """An argparse option for parameter ``name``, its flag, help and type from its one declaration."""
    f = FIELDS[name]
    par = RotorParams.param[name]
    if hasattr(par, "objects") and not isinstance(par.objects, dict) and par.objects:
        kw.setdefault("choices", list(par.objects))
    elif name == "n_elements":
        kw.setdefault("type", int)
    else:
        kw.setdefault("type", float)
    kw.setdefault("help", f.help(RotorParams, name))
    sp.add_argument(f.flag, dest=name, **kw)


def _add_common(sp, speed=True) -> None:
    sp.add_argument(
        "--preset", default="paper", choices=sorted(RotorParams.PRESETS), help="parameter preset (default: paper)"
    )
    _add_model(sp)
    if speed:
        _flag(sp, "speed_rpm")
    _flag(sp, "n_elements")
    _flag(sp, "ring_model")
    _flag(sp, "loss_factor")
    sp.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other RotorParams parameter, e.g. --set rayleigh_xi1=0.02 (repeatable; 'none' for a "
        "derived default such as b_n)",
    )
    sp.add_argument(
        "--params", metavar="FILE.json", help="start from parameters saved as JSON (the dashboard's download)"
    )
    sp.add_argument("--json", action="store_true", help="print JSON instead of text")


def _add_model(sp) -> None:
    from .model.builtin import NAMES

    sp.add_argument(
        "--model",
        metavar="NAME|FILE",
        help=f"the machine: {', '.join(NAMES)} (built in), or a model file or ROSS Rotor.save() file (TOML); "
        "default: paper, from the preset and its knobs",
    )


def _bind_model(p: RotorParams, args) -> None:
    """Set the machine --model names; a paper knob given beside another model is refused (the file gives it)."""
    from .model.resolve import MODEL_KNOBS

    spec = getattr(args, "model", None)
    if spec is None:
        return
    given = [f for f, name in flag_params().items() if name in MODEL_KNOBS and getattr(args, name, None) is not None]
    given += [
        f"--set {item.split('=', 1)[0].strip()}"
        for item in getattr(args, "set", None) or []
        if item.split("=", 1)[0].strip() in MODEL_KNOBS
    ]
    _bind_to(p, spec, given)


def _bind_to(p: RotorParams, spec: str, paper_knobs: list[str]) -> RotorParams:
    """``p`` bound to the machine ``spec`` (a built-in name or a file, checked here); ``paper_knobs``: the paper's
    knobs the command line also gave, refused beside any other machine."""
    from .model.builtin import NAMES
    from .model.resolve import PAPER, bind_model

    if spec == "":
        raise BadInput("--model: empty; give a built-in name or a file")
    if spec != PAPER:
        if paper_knobs:
            raise BadInput(
                f"{paper_knobs[0]}: describes the paper's machine; with --model {spec} the model file gives it (edit "
                "the file, or write one that extends it)"
            )
        if spec not in NAMES:
            _check_input_file(spec, "--model")
    try:
        return bind_model(p, spec)
    except ValueError as e:
        raise BadInput(f"--model: {e}") from None


def parse_setting(item: str):
    """'NAME=VALUE' for --set: (name, value typed as the parameter takes it; 'none' for a derived default)."""
    if "=" not in item:
        raise BadInput(f"--set: expected NAME=VALUE, got {item!r}")
    name, text = (part.strip() for part in item.split("=", 1))
    if name not in RotorParams.param or name == "name":
        raise BadInput(f"--set: unknown parameter {name!r}")
    par = RotorParams.param[name]
    if text.lower() == "none" and getattr(par, "allow_None", False):
        return name, None
    if isinstance(par, param.Selector):
        return name, text
    try:
        value = float(text)
    except ValueError:
        raise BadInput(f"--set {name}: must be a number, got {text!r}") from None
    if isinstance(par, param.Integer):
        if not value.is_integer():
            raise BadInput(f"--set {name}: takes whole numbers, got {text!r}")
        return name, int(value)
    return name, value


def _params_from(args) -> RotorParams:
    p = RotorParams.preset(args.preset)
    if getattr(args, "params", None):
        _check_input_file(args.params, "--params")
        try:
            with open(args.params, encoding="utf-8", errors="replace") as fh:
                p = RotorParams.from_json(fh.read(MAX_PARAMS_TEXT + 1))
        except OSError as e:
            raise BadInput(f"--params: cannot read {args.params!r}: {e.strerror}") from None
        except ValueError as e:
            raise BadInput(f"--params: {e}") from None
    _bind_model(p, args)
    for flag, name in flag_params().items():
        value = getattr(args, name, None)
        if value is not None:
            set_param(p, name, value, flag)
    for item in getattr(args, "set", None) or []:
        name, value = parse_setting(item)
        set_param(p, name, value, f"--set {name}")
    try:
        p.check()
    except ValueError as e:
        raise BadInput(str(e)) from None
    return p


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="rotor-core", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    m = sub.add_parser("modes", help="natural frequencies, damping, whirl and stability")
    _add_common(m)
    m.add_argument(
        "--shaft-only",
        action="store_true",
        help="the bare shaft (no rings, supports, gravity, damping) on springs at its end nodes",
    )
    m.add_argument(
        "--end-stiffness",
        type=float,
        default=0.0,
        help="with --shaft-only: isotropic spring at each end node [N/m] (0: free-free)",
    )

    st = sub.add_parser(
        "statics", help="the static equilibrium under gravity: sag, ring and support offsets, ball loads"
    )
    _add_common(st, speed=False)

    s = sub.add_parser("simulate", help="one time simulation to steady state, with its spectrum")
    _add_common(s)
    for name in ("base_frequency_hz", "base_amplitude_m", "base_direction", "unbalance_kgm"):
        _flag(s, name)
    s.add_argument("--duration", type=float, default=1.0, help="steady-state window to record [s] (default 1)")
    s.add_argument(
        "--discard", default="auto", help="transient to drop [s], or 'auto' (default): until two windows agree"
    )
    s.add_argument("--node", default="mid", help="shaft node to report: 'mid' or an index 0..NE")
    _flag(s, "dt_s")
    s.add_argument("--out", help="save every DOF's time history, the DOF map and parameters to FILE.npz")
    s.add_argument("--report", help="write a static offline HTML report of this run to FILE.html (+ FILE.json)")
    s.add_argument("--pdf", help="also print the report to FILE.pdf (headless Chromium; the HTML beside it)")
    s.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")
    cli_environment.add_flags(s)

    ru = sub.add_parser("runup", help="speed ramp with unbalance: amplitude envelope vs speed and its peaks")
    _add_common(ru, speed=False)
    ru.add_argument("--from-rpm", type=float, default=0.0, help="start speed [rpm] (default 0)")
    ru.add_argument("--to-rpm", type=float, default=20000.0, help="final speed [rpm] (default 20000)")
    ru.add_argument("--alpha", type=float, default=105.0, help="angular acceleration [rad/s^2] (default 105)")
    ru.add_argument(
        "--unbalance",
        type=float,
        help="unbalance U [kg m] (default: the model file's; for the paper's machine 1e-5 = 10 g mm)",
    )
    ru.add_argument("--window", type=float, default=0.05, help="envelope window [s] (default 0.05)")
    ru.add_argument("--out", help="save the envelope (speed, amplitudes) to FILE.npz")
    ru.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")

    ca = sub.add_parser("campbell", help="Campbell diagram: modes vs speed, critical speeds, stability vs speed")
    _add_common(ca, speed=False)
    ca.add_argument("--to-rpm", type=float, default=20000.0, help="highest speed [rpm] (default 20000)")
    ca.add_argument("--points", type=int, default=41, help="number of speeds from 0 (default 41)")
    ca.add_argument("--modes", type=int, default=8, help="modes per speed (default 8)")

    rp = sub.add_parser("reproduce", help="run the paper's Figs. 6-14 and Table 1 and write an offline HTML report")
    rp.add_argument("--out", required=True, help="output directory (report.html, report_data.json)")
    rp.add_argument("--quick", action="store_true", help="shortened studies (fewer cases, shorter runs)")
    rp.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    rp.add_argument("--scheduler", help="Dask scheduler address to run the cases on a cluster")
    rp.add_argument("--only", help="comma-separated subset: fig6,fig7,fig8,fig9,fig10,fig11,fig12_13,fig14")
    rp.add_argument("--no-progress", action="store_true", help="no progress bar")
    rp.add_argument("--pdf", action="store_true", help="also print the report to OUT/report.pdf (headless Chromium)")

    bf = sub.add_parser(
        "bifurcation", help="Poincare sections over f_base, each run classified (periodic, quasi-periodic, chaotic)"
    )
    _add_common(bf)
    _flag(bf, "base_amplitude_m")
    _flag(bf, "base_direction")
    bf.add_argument("--f-base", dest="f_base_range", required=True, metavar="VALUES", help="a:b:n or a,b,c [Hz]")
    bf.add_argument("--duration", type=float, default=3.0, help="steady record per run [s] (default 3)")
    bf.add_argument("--node", default="mid", help="shaft node: 'mid' or an index 0..NE")
    bf.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    bf.add_argument("--scheduler", help="Dask scheduler address")
    bf.add_argument("--out", help="save the points to FILE.json")
    bf.add_argument("--no-progress", action="store_true", help="no progress bar")
    bf.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")

    fr = sub.add_parser(
        "frc", help="frequency-response curve by multi-frequency harmonic balance (f_base, A or speed), with stability"
    )
    _add_common(fr, speed=False)
    _flag(fr, "base_amplitude_m")
    _flag(fr, "base_direction")
    _flag(fr, "unbalance_kgm")
    fr.add_argument(
        "--speed-rpm",
        dest="speed_text",
        metavar="RPM|A:B[:N]",
        help="shaft speed [rpm]; a range A:B[:N] gives the curve over speed (with --unbalance, or base excitation)",
    )
    fr.add_argument(
        "--f-base", dest="f_base_range", metavar="A:B[:N]", help="f_base range [Hz] (N values, default 200)"
    )
    fr.add_argument("--amplitude-range", metavar="A:B[:N]", help="base amplitude range [m]")
    fr.add_argument("--speed-range", metavar="A:B[:N]", help=argparse.SUPPRESS)  # 0.4's spelling of --speed-rpm A:B
    fr.add_argument(
        "--harmonics",
        default=None,
        metavar="H|NAME=H,...",
        help="lattice orders: one H for every frequency (|k|_1 <= H) or per frequency, e.g. f_base=16,f_vc=4 "
        "(default: rotor_core.frequency.default_orders, f_base=16,f_vc=4 for the base-excitation curves)",
    )
    fr.add_argument("--node", default="mid", help="shaft node for p-p and tones: 'mid' or an index 0..NE")
    fr.add_argument("--arclength", action="store_true", help="pseudo-arclength continuation (follows folds)")
    fr.add_argument(
        "--stability",
        default="hill",
        choices=("hill", "averaged", "monodromy", "none"),
        help="each point's stability: Hill's method (default), the averaged linearisation, the monodromy matrix "
        "along the integrated orbit (points whose f_base and f_vc have a common period up to 0.25 s; the others "
        "get none), or none",
    )
    fr.add_argument(
        "--check",
        type=int,
        default=3,
        metavar="N",
        help="at N points (the peak, the least stable, the ends) start twin Newmark runs from the harmonic-balance "
        "state, one with a 1 nm random perturbation, and report the growth rate of their distance beside Hill's "
        "(default 3; 0: none)",
    )
    fr.add_argument(
        "--hill-converge",
        default="none",
        choices=("none", "checks", "all"),
        help="raise Hill's truncation (every order + 1 a rung) until the leading exponent stops moving, at the "
        "--check points or at every point, and state the rungs (default none: each point at the default orders; "
        "a rung can take tens of seconds)",
    )
    fr.add_argument("--out", help="save the curve to FILE.npz")
    fr.add_argument("--no-progress", action="store_true", help="no progress bar")
    fr.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")

    w = sub.add_parser("sweep", help="every combination of parameter values, in parallel, as one table")
    w.add_argument("--preset", default="paper", choices=sorted(RotorParams.PRESETS))
    _add_model(w)
    for flag, name in SWEEP_ALIASES.items():
        w.add_argument(
            flag, dest=name, metavar="VALUES", help=f"{name}: a:b:n (n values from a to b), a,b,c, or one value"
        )
    w.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUES",
        help="any other RotorParams parameter, e.g. --set support_stiffness_y=1e8,5e8 (repeatable)",
    )
    w.add_argument("--duration", type=float, default=0.5, help="steady window per case [s] (default 0.5)")
    w.add_argument("--discard", default="auto", help="transient per case [s] or 'auto' (default)")
    w.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    w.add_argument("--scheduler", help="Dask scheduler address (tcp://host:port) to run the cases on a cluster")
    w.add_argument("--out", help="save the table to FILE.npz (and FILE.csv beside it)")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.add_argument("--json", action="store_true", help="print the rows as JSON")
    w.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")
    cli_environment.add_flags(w, spectra=False)  # each case in that foundation motion instead of the base sine
    return ap


def _modes_command(args) -> int:
    from .modal import modal_summary, shaft_modes

    p = _params_from(args)
    if args.end_stiffness < 0 or not math.isfinite(args.end_stiffness):
        raise BadInput(f"--end-stiffness: must be a finite number >= 0 [N/m], got {args.end_stiffness}")
    if args.end_stiffness > MAX_END_STIFFNESS:
        raise BadInput(
            f"--end-stiffness: {args.end_stiffness:g} N/m is above {MAX_END_STIFFNESS:g} N/m, where the eigenproblem "
            "loses the shaft's own frequencies to round-off (they all print as 0 Hz); the ends are pinned well below"
        )
    if p.model != "paper":
        if args.shaft_only:
            raise BadInput("--shaft-only: the paper's bare tube; with --model the modes are the model's as a whole")
        return _model_modes(p, args)
    if args.shaft_only:
        m = shaft_modes(p, args.end_stiffness)
        out = m.to_dict()
        out.update(model="shaft-only", end_stiffness_n_m=args.end_stiffness)
    else:
        from .assembly import build_system
        from .modal import critical_rayleigh_xi, linearise

        system = build_system(p)
        lin = linearise(system)
        summary = modal_summary(p, system, lin.static)
        m = summary.modes
        out = summary.to_dict()
        out["paper_first_natural_hz"] = paper.FIRST_NATURAL_HZ
        out["critical_rayleigh_xi"] = critical_rayleigh_xi(p, system, lin)
    if args.json:
        print(json.dumps(out))
        return EXIT_OK
    print(f"modes of the {out['model']} at {p.speed_rpm:g} rpm")
    _print_modes(m)
    print("stable" if out["stable"] else "UNSTABLE: modes with negative damping")
    if not args.shaft_only:
        print(f"first natural frequency: {out['first_natural_hz']:.1f} Hz (paper: {paper.FIRST_NATURAL_HZ:g} Hz)")
        cc = out["closed_clearance"]
        xi_c = out["critical_rayleigh_xi"]
        print(
            f"rotor Rayleigh damping assumed: xi = {100 * p.rayleigh_xi1:.3g}% / {100 * p.rayleigh_xi2:.3g}%; with "
            "the clearance closed every mode is stable from xi = "
            + ("0 (any)" if xi_c == 0 else "above 50%" if xi_c is None else f"{100 * xi_c:.2f}%")
        )
        print(
            f"with the clearance closed (bearings isotropic, {cc['bearing_stiffness_n_m']:.3g} N/m): "
            + (
                "stable"
                if cc["stable"]
                else "UNSTABLE: "
                + ", ".join(
                    f"{u['whirl']} {u['freq_hz']:.1f} Hz zeta {u['damping_ratio']:.4f}" for u in cc["unstable_modes"]
                )
            )
        )
    return EXIT_OK


def _print_modes(m) -> None:
    """The first 16 modes, a line each: index, damped frequency, damping ratio, whirl."""
    print(f"{'#':>3} {'f [Hz]':>10} {'zeta':>9}  whirl")
    for i, (f, z, w) in enumerate(zip(m.frequencies_hz[:16], m.damping_ratios[:16], m.whirl[:16])):
        print(f"{i:>3} {f:10.2f} {z:9.4f}  {w}")


def _model_facts(p: RotorParams, system_or_result) -> dict:
    """What a result on a model names: the model (name, digest, source), its DOF count and its bearings."""
    from .model.resolve import resolve_model

    m = resolve_model(p.model)
    names = getattr(system_or_result, "all_dof_names", None)
    return dict(
        rotor_model=dict(name=m.name, digest=m.digest(), source=m.source, notes=m.notes),
        n_dof=len(names) if names is not None else system_or_result.n_dof,
        bearings=[
            dict(name=st.name, node=st.node, law=st.law.kind, ring=st.ring.law if st.ring else None)
            for st in m.bearings
        ],
    )


def _model_modes(p: RotorParams, args) -> int:
    """``modes --model``: the model's modes about its static equilibrium, and with the clearance closed where it
    has ball bearings."""
    from .assembly import build_system
    from .modal import closed_clearance_modes, critical_rayleigh_xi, linearise, modes_at, rayleigh_frequencies_hz

    system = build_system(p)
    lin = linearise(system)
    m = modes_at(system, p.speed_rpm, lin)
    out = m.to_dict()
    out.update(_model_facts(p, system))
    out["rayleigh"] = dict(system.rayleigh)
    cc = None
    if system.bearings:
        cc, k_b = closed_clearance_modes(p, system=system, lin=lin)
        out["closed_clearance"] = dict(cc.to_dict(), bearing_stiffness_n_m=k_b)
    try:
        at_hz = rayleigh_frequencies_hz(system.model)
        out["critical_rayleigh"] = dict(xi=critical_rayleigh_xi(p, system, lin), at_hz=list(at_hz))
    except ModelError as e:
        out["critical_rayleigh"] = dict(xi=None, at_hz=None, why=str(e))
    if args.json:
        print(json.dumps(out))
        return EXIT_OK
    facts = out["rotor_model"]
    print(
        f"modes of model {facts['name']!r} ({facts['digest']}, {facts['source']}) at {p.speed_rpm:g} rpm, "
        f"{system.n_dof} DOFs, {len(system.stations)} bearings"
    )
    _print_modes(m)
    print("stable" if m.stable else "UNSTABLE: modes with negative damping")
    if cc is not None:
        print(
            "with the clearance closed (ball bearings isotropic, "
            f"{out['closed_clearance']['bearing_stiffness_n_m']:.3g} N/m): "
            + (
                "stable"
                if cc.stable
                else "UNSTABLE: "
                + ", ".join(
                    f"{cc.whirl[i]} {cc.frequencies_hz[i]:.1f} Hz zeta {cc.damping_ratios[i]:.4f}"
                    for i in cc.unstable_modes()
                )
            )
        )
    crit = out["critical_rayleigh"]
    if crit["at_hz"] is None:
        print(crit["why"])
    else:
        xi_c = crit["xi"]
        print(
            "with the clearance closed every mode is stable from a rotor Rayleigh ratio of "
            + ("0 (any)" if xi_c == 0 else "above 50%" if xi_c is None else f"{100 * xi_c:.2f}%")
            + f" at {crit['at_hz'][0]:g} and {crit['at_hz'][1]:g} Hz (the model states "
            + ", ".join(f"{100 * x:.3g}%" for x in system.model.damping.xi)
            + ")"
        )
    return EXIT_OK


def _statics_command(args) -> int:
    from .assembly import build_system
    from .statics import static_equilibrium, static_report

    p = _params_from(args)
    system = build_system(p)
    out = static_report(system, static_equilibrium(system))
    out.update(b_n=p.b_n_used, ring_model=p.ring_model, gravity_m_s2=p.gravity_m_s2)
    if p.model != "paper":
        out.update(_model_facts(p, system))
        del out["ring_model"]
    if args.json:
        print(json.dumps(out))
        return EXIT_OK
    mid = p.middle_node
    what = f"{p.ring_model} ring" if p.model == "paper" else f"model {system.model.name!r}"
    print(f"static equilibrium ({what}, g = {p.gravity_m_s2:g} m/s^2), residual {out['residual_n']:.2g} N")
    print(
        f"  shaft y at the ends {out['shaft_y_m'][0] * 1e6:.2f} and {out['shaft_y_m'][-1] * 1e6:.2f} um, at node "
        f"{mid} (midspan) {out['shaft_y_m'][mid] * 1e6:.2f} um"
    )

    def um(v):
        return "-" if v is None else f"{v * 1e6:.2f}"

    for k in range(len(out["stations"])):
        rel = out["bearing_relative_m"][k]
        where = f"  {system.model.bearings[k].name} bearing (node {system.stations[k][1]}): "
        if rel is not None:
            loads = ", ".join(f"{f:.1f}" for f in out["ball_loads_n"][k] if f > 0)
            where += f"shaft - outer ring ({rel[0] * 1e6:.3f}, {rel[1] * 1e6:.3f}) um; loaded balls {loads} N; "
        print(
            where + f"outer ring ({um(out['ring_x_m'][k])}, {um(out['ring_y_m'][k])}) um, "
            f"support y {um(out['support_y_m'][k])} um"
        )
    return EXIT_OK


def _parse_node(text: str, p: RotorParams) -> int:
    if text == "mid":
        return p.middle_node
    try:
        node = int(text)
    except ValueError:
        raise BadInput(f"--node: must be 'mid' or an integer in [0, {p.n_elements}], got {text!r}") from None
    if not 0 <= node <= p.n_elements:
        raise BadInput(f"--node: {node} is outside the allowed range [0, {p.n_elements}]")
    return node


def _simulate_command(args) -> int:
    from .analysis import steady_state
    from .simulate import Simulation

    p = _params_from(args)
    node = _parse_node(args.node, p)
    _check_duration(args.duration)
    if cli_environment.wanted(args):
        return _environment_command(args, p)
    discard = args.discard if args.discard == "auto" else _float_or_bad(args.discard, "--discard")
    _check_output(args.out, ".npz", "--out")
    _check_output(args.report, ".html", "--report")
    if args.pdf:
        _check_output(args.pdf, ".pdf", "--pdf")
        _check_pdf_printer()
        args.report = args.report or args.pdf[:-4] + ".html"
    dt = p.time_step()
    if args.duration < MIN_WINDOW_STEPS * dt:
        raise BadInput(
            f"--duration: {args.duration:g} s is under {MIN_WINDOW_STEPS} time steps (dt {dt:.3g} s): nothing to "
            "measure a steady state on"
        )
    _confirm_cost(args, p.estimated_steps(args.duration, 8.0 if discard == "auto" else discard), "this run")
    nodes = dict.fromkeys([node, 0, p.n_elements])  # the chosen node and both bearing nodes
    record = "all" if args.out else [f"shaft[{j}].{c}" for j in nodes for c in "xy"]
    sim = Simulation(p, record=record, node=node)
    bar = _progress_bar(args, "simulate")
    result = sim.run(duration_s=args.duration, discard_s=discard, progress=bar.update_to if bar else None)
    if bar:
        bar.close()
    steady = steady_state(result)
    out = steady.to_dict()
    out["rayleigh_xi"] = [p.rayleigh_xi1, p.rayleigh_xi2]
    out["divergence_bound_m"] = p.divergence_bound_m
    out["predicted_growth_rate_1_s"] = out["predicted_growth_mode"] = None
    if result.diverged:  # the linearised mode that should be growing, beside the measured growth
        from .modal import modal_summary

        mode = modal_summary(p, sim.system, sim.static).predicted_growth(steady.growth_frequency_hz)
        if mode:
            out.update(predicted_growth_rate_1_s=mode["growth_rate_1_s"], predicted_growth_mode=mode)
    if args.out:
        result.save(args.out)
        out["out"] = args.out
    if args.report:
        from .report import run_report

        run_report(result, args.report, steady)
        out["report"] = args.report
        if args.pdf:
            from .report.pdf import html_to_pdf

            out["pdf"] = html_to_pdf(args.report, args.pdf)
    if p.model != "paper":
        facts = _model_facts(p, result)
        responses = {b["node"]: b for b in out.get("bearings", [])}  # each bearing's response, where recorded
        for b in facts["bearings"]:
            b.update({k: v for k, v in responses.get(b["node"], {}).items() if k != "node"})
        out.update(facts)
    if args.json:
        print(json.dumps(out))
    else:
        geometric = f", geometric {out['b_n_geometric']:.3f}" if p.model == "paper" else ""
        print(
            f"{p.speed_rpm:g} rpm (f_rot {out['f_rot_hz']:.2f} Hz, f_vc {out['f_vc_hz']:.1f} Hz, "
            f"B_N {out['b_n']:g}{geometric}), {machine_text(p)}, "
            f"base {p.base_amplitude_m:g} m at {p.base_frequency_hz:g} Hz in {p.base_direction}"
        )
        print(f"assumptions: {assumption_text(p)}")
        if result.diverged:
            print(result.divergence_reason)
            g, pred = out["growth_rate_1_s"], out["predicted_growth_mode"]
            if g is not None:
                print(
                    f"growth rate {g:.1f} 1/s at {out['growth_frequency_hz']:.1f} Hz"
                    + (
                        f"; the linearised closed-clearance {pred['whirl']} mode at {pred['freq_hz']:.1f} Hz grows at "
                        f"{pred['growth_rate_1_s']:.1f} 1/s (Rayleigh xi {100 * p.rayleigh_xi1:.3g}%)"
                        if pred
                        else ""
                    )
                )
        else:
            print(
                f"node {node}: p-p x {out['pp_x_m'] * 1e6:.3f} um, y {out['pp_y_m'] * 1e6:.3f} um; "
                f"{'settled' if out['settled'] else 'NOT settled'} after {out['discard_s']:.2f} s "
                f"(last windows differ by {100 * result.settle_change:.2g}%)"
            )
            for axis in "xy":
                tones = ", ".join(
                    f"{pk['freq_hz']:.1f} Hz {pk['amplitude_m'] * 1e6:.3g} um" for pk in out[f"peaks_{axis}"][:8]
                )
                print(f"  peaks {axis}: {tones}")
        print(f"{out['n_steps']} steps of {out['dt_s'] * 1e6:.2f} us in {out['solver_wall_s']:.2f} s")
    return EXIT_DIVERGED if result.diverged else EXIT_OK


def _environment_command(args, p: RotorParams) -> int:
    """simulate with --base-tones/--base-motion/--base-psd/--base-shock (rotor_core.cli_environment)."""
    from .base_motion import MotionError
    from .environment import run_environment, summarise

    _check_output(args.spectra, ".json", "--spectra")
    discard = cli_environment.lead_in_s(args)
    discard = discard if isinstance(discard, float) else _float_or_bad(discard, "--discard")
    try:
        sim, table, duration = cli_environment.prepare(args, p, discard)
    except (MotionError, ValueError) as e:
        raise BadInput(str(e)) from None
    _confirm_cost(args, (duration + discard) / sim.dt, "this run")
    bar = _progress_bar(args, "simulate")
    try:
        result = run_environment(sim, duration, discard, progress=bar.update_to if bar else None)
    except MotionError as e:
        raise BadInput(str(e)) from None
    finally:
        if bar:
            bar.close()
    out = summarise(result, sim, table)
    out.update(assumptions=assumption_text(p), machine=machine_text(p))
    if args.spectra:
        cli_environment.write_spectra(args.spectra, out)
        out["spectra_file"] = args.spectra
    print(cli_environment.printed(out, p, args.json))
    return EXIT_DIVERGED if out["diverged"] else EXIT_OK


def _sweep_command(args) -> int:
    from .sweep import CasesInterrupted, build_cases, parse_values, run_sweep, summary_text, validate_case

    grid = {}
    try:
        for flag, name in SWEEP_ALIASES.items():
            text = getattr(args, name)
            if text is not None:
                grid[name] = parse_values(text, flag)
        for item in args.set:
            if "=" not in item:
                raise ValueError(f"--set: expected NAME=VALUES, got {item!r}")
            name, text = item.split("=", 1)
            if name not in RotorParams.param or name == "name":
                raise ValueError(f"--set: unknown parameter {name!r}")
            grid[name] = parse_values(text, name)
    except ValueError as e:
        raise BadInput(str(e)) from None
    if not grid:
        raise BadInput("sweep: give at least one parameter to sweep, e.g. --f-base 10:300:30")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise BadInput(f"--workers: {args.workers} is outside the allowed range [1, 256]")
    _check_duration(args.duration)
    discard = args.discard if args.discard == "auto" else _float_or_bad(args.discard, "--discard")
    _check_output(args.out, ".npz", "--out")
    if args.out:
        _check_output(args.out[:-4] + ".csv", ".csv", "--out (its .csv)")
    if args.scheduler:
        _check_scheduler(args.scheduler)
    fixed = {k: v[0] for k, v in grid.items() if len(v) == 1}
    swept = {k: v for k, v in grid.items() if len(v) > 1} or {k: v for k, v in list(grid.items())[:1]}
    for k in swept:
        fixed.pop(k, None)
    if args.model is not None and args.model != "paper":
        from .model.resolve import MIRRORED, MODEL_KNOBS

        bound = _bind_to(RotorParams.preset(args.preset), args.model, sorted(set(grid) & MODEL_KNOBS))
        carried = ("model", *MIRRORED, "unbalance_kgm", "unbalance_node")  # what a case's parameters need of it
        fixed = {k: getattr(bound, k) for k in carried if k not in swept} | fixed
    motion = None
    if cli_environment.wanted(args):
        if {"base_amplitude_m", "base_frequency_hz"} & (set(grid) | set(fixed)):
            raise BadInput("--base-* flags give the foundation's motion: sweep no --amplitude or --f-base with them")
        from .base_motion import MotionError

        try:
            first = RotorParams.preset(args.preset, **{k: v[0] for k, v in grid.items()})
            motion, motion_dt = cli_environment.check_sweep_motion(args, first)
        except (MotionError, ValueError) as e:
            raise BadInput(str(e)) from None
        discard = float(args.discard)
    try:
        cases = build_cases(swept, fixed, False if motion else None)
        base = RotorParams.preset(args.preset).values()
        window = args.duration + (8.0 if discard == "auto" else discard)
        steps = sum(math.ceil(window / time_step_of(dict(base, **c["overrides"]))) for c in cases)
        if motion:  # the motion's own step (a PSD table's top), at the first case's parameters
            steps = len(cases) * math.ceil(window / motion_dt)
    except (ValueError, TypeError, KeyError) as e:
        raise BadInput(str(e)) from None
    _confirm_cost(args, steps, f"this sweep ({len(cases)} cases)")
    try:
        for c in cases:
            validate_case(args.preset, c["overrides"])
    except ValueError as e:
        raise BadInput(str(e)) from None
    try:
        res = run_sweep(
            swept,
            preset=args.preset,
            fixed=fixed,
            duration_s=args.duration,
            discard_s=discard,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
            motion=motion,
        )
        status = EXIT_OK
    except ValueError as e:
        raise BadInput(str(e)) from None
    except CasesInterrupted as e:  # Ctrl-C: the finished cases are kept (saved, printed), marked partial
        res, status = e.table, 130
        print(
            f"interrupted: {res.meta['finished']} of {res.meta['total']} cases finished (kept, partial)",
            file=sys.stderr,
        )
    if args.out:
        res.save(args.out)
    if args.json:
        print(json.dumps(res.rows() if status == EXIT_OK else dict(partial=True, rows=res.rows()), default=str))
    else:
        print(summary_text(res))
        if args.out:
            print(f"saved {args.out} (and {args.out[:-4]}.csv)" + (" (partial)" if status else ""))
    return status


def _reproduce_command(args) -> int:
    from .report import studies_report
    from .studies.paper import run_studies, study_cases

    only = None
    if args.only:
        only = [s.strip() for s in args.only.split(",") if s.strip()]
        known = set(study_cases(True))
        bad = [s for s in only if s not in known]
        if bad:
            raise BadInput(f"--only: unknown studies {bad}; choose from {sorted(known)}")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise BadInput(f"--workers: {args.workers} is outside the allowed range [1, 256]")
    if args.scheduler:
        _check_scheduler(args.scheduler)
    if args.pdf:
        _check_pdf_printer()
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out: cannot create {args.out!r}: {e.strerror}") from None
    _check_writable(args.out, "--out")
    studies = run_studies(
        quick=args.quick, workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress, only=only
    )
    paths = studies_report(studies, args.out)
    if args.pdf:
        from .report.pdf import html_to_pdf

        paths["pdf"] = html_to_pdf(paths["html"], os.path.join(args.out, "report.pdf"))
    n = studies["meta"]["n_cases"]
    div = sum(1 for k, v in studies.items() if isinstance(v, list) for c in v if c.get("diverged"))
    print(
        f"{n} cases in {studies['meta']['wall_s']:.0f} s ({div} diverged, shown as such); "
        f"report: {paths['html']}, data: {paths['data']}" + (f", pdf: {paths['pdf']}" if "pdf" in paths else "")
    )
    return EXIT_OK


def _frc_range(text: str, flag: str, lo: float, hi: float) -> tuple[float, float, int]:
    parts = str(text).split(":")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        a, b = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else 200
    except ValueError:
        raise BadInput(f"{flag}: expected A:B or A:B:N (numbers; N whole), got {text!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)) or not (lo < a < b <= hi):
        raise BadInput(f"{flag}: need {lo:g} < A < B <= {hi:g}, got {text!r}")
    if not 2 <= n <= 5000:
        raise BadInput(f"{flag}: N={n} is outside the allowed range [2, 5000]")
    return a, b, n


def _frc_orders(text: str | None) -> tuple[int | None, dict]:
    """--harmonics: 'H' (one order for all) or 'f_base=16,f_vc=4'; None: the defaults."""
    if text is None:
        return None, {}
    text = str(text).strip()
    try:
        if "=" not in text:
            order, orders = int(text), {}
        else:
            order = None
            orders = {k.strip(): int(v) for k, v in (item.split("=") for item in text.split(","))}
    except ValueError:
        raise BadInput(f"--harmonics: expected H or NAME=H,... (whole numbers), got {text!r}") from None
    unknown = set(orders) - {"f_base", "f_vc", "f_rot"}
    if unknown:
        raise BadInput(f"--harmonics: frequencies are f_base, f_vc and f_rot, got {', '.join(sorted(unknown))}")
    for h in ([order] if order is not None else []) + list(orders.values()):
        if not 1 <= h <= 32:
            raise BadInput(f"--harmonics: {h} is outside the allowed range [1, 32]")
    return order, orders


def _frc_command(args) -> int:
    from .frequency.continuation import JUMP_REFINE_STEPS
    from .studies import Context, study_spec
    from .studies.frc import row_key

    p = _params_from(args)
    node = _parse_node(args.node, p)
    _check_output(args.out, ".npz", "--out")
    order, orders = _frc_orders(args.harmonics)
    if args.check < 0 or args.check > 50:
        raise BadInput(f"--check: {args.check} is outside the allowed range [0, 50]")
    speed_text = args.speed_text if args.speed_text is not None else args.speed_range
    speed_range = speed_text is not None and ":" in str(speed_text)
    if speed_text is not None and not speed_range:
        try:
            set_param(p, "speed_rpm", float(speed_text), "--speed-rpm")
        except ValueError:
            raise BadInput(f"--speed-rpm: expected a number or A:B[:N], got {speed_text!r}") from None
    chosen = [f for f, v in (("--f-base", args.f_base_range), ("--amplitude-range", args.amplitude_range)) if v]
    chosen += ["--speed-rpm A:B"] if speed_range else []
    if len(chosen) != 1:
        raise BadInput(
            "frc: give exactly one range, --f-base A:B[:N], --amplitude-range A:B[:N] or --speed-rpm A:B[:N]"
            + (f" (got {', '.join(chosen)})" if chosen else "")
        )
    if args.f_base_range:
        name = "base_frequency_hz"
        a, b, n = _frc_range(args.f_base_range, "--f-base", 0.0, RotorParams.param[name].bounds[1])
        if p.base_amplitude_m <= 0:
            raise BadInput("--amplitude: must be > 0 for a curve over f_base")
    elif args.amplitude_range:
        name = "base_amplitude_m"
        a, b, n = _frc_range(args.amplitude_range, "--amplitude-range", 0.0, RotorParams.param[name].bounds[1])
        if p.base_frequency_hz <= 0:
            raise BadInput(
                "--f-base: a curve over A needs a base frequency > 0 (set it with --set base_frequency_hz=F)"
            )
    else:
        name = "speed_rpm"
        a, b, n = _frc_range(speed_text, "--speed-rpm", 0.0, RotorParams.param[name].bounds[1])
        if p.unbalance_kgm <= 0 and p.base_amplitude_m <= 0:
            raise BadInput("--unbalance: a curve over speed needs unbalance (or base excitation) > 0")
    if args.hill_converge != "none" and args.stability != "hill":
        raise BadInput(f"--hill-converge {args.hill_converge}: needs --stability hill")
    spec = study_spec(
        "frc",
        a,
        b,
        n,
        variable=name,
        order=order,
        orders=orders,
        node=node,
        stability=args.stability,
        hill_converge=args.hill_converge,
        arclength=bool(args.arclength),
        checks=args.check,
        check_duration_s=CHECK_DURATION_S,
    )
    try:
        spec.check(p)
        n_harmonics = len(spec.harmonic_balance(p).lattice.ks)
    except ValueError as e:
        raise BadInput(str(e)) from None
    estimate_s = spec.estimated_s(n_harmonics)
    if estimate_s > LARGE_STEPS * SECONDS_PER_STEP and not args.yes:
        raise BadInput(
            f"this curve ({n} points, {n_harmonics} harmonics) is estimated at about {estimate_s / 60:.3g} min "
            "on one core; pass --yes to run it"
        )
    if estimate_s > 30 and not args.json:
        print(f"frc: {n} points, estimated at about {estimate_s:.0f} s on one core", file=sys.stderr)
    # an arclength curve comes whole: its bar moves with the continuation's own progress
    bar = _progress_bar(args, "frc") if args.arclength else None
    out = _run_study(args, p, spec, "frc", Context(progress=bar.update_to if bar else None), bar=bar)
    points, meta = out["rows"], out["meta"]
    out["n_points"] = len(points)
    key = row_key(name)
    if args.out:
        with atomic_path(args.out) as tmp:
            np.savez_compressed(
                tmp,
                **{
                    k: np.array([pt[k] if pt[k] is not None else np.nan for pt in points], float)
                    for k in points[0]
                    if all(isinstance(pt.get(k, ""), (int, float, type(None))) for pt in points) and k != "stable"
                },
                stable=np.array([bool(pt["stable"]) for pt in points]),
                meta=np.array(json.dumps({k: v for k, v in out.items() if k != "rows"}, default=float)),
            )
        out["out"] = args.out
    if args.json:
        print(json.dumps(out, default=float))
        return EXIT_OK
    orders_text = ", ".join(f"{k} {v}" for k, v in meta["harmonics"]["orders"].items())
    print(f"frc over {name} ({meta['method']}, orders {orders_text}; {out['assumption_text']})")
    shaken, ref = meta["axis"], meta["reference_pp_m"]
    axis = "xy".index(shaken)
    has_base = any(np.isfinite(pt["transmissibility"]) for pt in points)
    if has_base:
        print(
            f"  transmissibility T = p-p {shaken} / 2A (base motion along {shaken}); the paper's amplitude ratio R = "
            f"p-p {shaken} / the fixed-foundation p-p {shaken}, "
            + (f"{ref[axis] * 1e6:.4g} um (the VC vibration alone)" if ref else "not available (did not converge)")
        )
    for pt in points[:: max(1, len(points) // 25)]:
        verdict = (
            "stability not computed"
            if pt["stable"] is None
            else "stable"
            if pt["stable"]
            else f"UNSTABLE ({pt['growth_rate_1_s']:.3g} 1/s"
            + (f" at {pt['least_stable_mode_hz']:.4g} Hz)" if np.isfinite(pt["least_stable_mode_hz"]) else ")")
        )
        lead = (
            f"T {pt['transmissibility']:7.3g}  R {pt['amplitude_ratio']:7.3g}  "
            if np.isfinite(pt["transmissibility"])
            else ""
        )
        print(f"  {pt[key]:10.4g}  {lead}p-p x {pt['pp_x_m'] * 1e6:9.3f} um  y {pt['pp_y_m'] * 1e6:9.3f} um  {verdict}")
    if meta["folds"]:
        print("folds at " + ", ".join(f"{f['value']:.5g}" for f in meta["folds"]))
    if meta["jumps"]:
        print(
            "jumps (the solution moved by more than half its size from the secant prediction, and still did with "
            f"{JUMP_REFINE_STEPS} steps between: a fold or another branch; --arclength follows it) near "
            + ", ".join(f"{f['value']:.5g}" for f in meta["jumps"])
        )
    if meta["coarse"]:
        print(
            "grid too coarse near "
            + ", ".join(f"{f['value']:.5g}" for f in meta["coarse"])
            + f" (the secant prediction missed by more than half the solution's size; {JUMP_REFINE_STEPS} "
            "steps between follow the branch without a jump)"
        )
    for c in meta["checks"]:
        rate = c["newmark_growth_rate_1_s"]
        seen = (
            "no fit (too short a linear range)"
            if rate is None
            else f"{'grows' if rate > 0 else 'decays'} at {rate:.3g} 1/s"
            + (f" ({c['newmark_freq_hz']:.4g} Hz)" if c["newmark_freq_hz"] else "")
            + f", fitted {c['fit_from_s']:.2f}-{c['fit_to_s']:.2f} s"
        )
        predicted = c["predicted_growth_rate_1_s"]
        print(
            f"check at {c['value']:.5g}: harmonic balance "
            + ("stable" if c["stable"] else "unstable")
            + (f" ({predicted:.3g} 1/s)" if predicted is not None else "")
            + f"; a {c['perturbation_m'] * 1e9:g} nm perturbation between twin Newmark runs from its state {seen}"
            + (f"\n    verdict by {c['verdict_by']}" if c["verdict_by"] else "")
        )
    if meta["stopped"]:
        print(f"stopped: {meta['stopped']}")
    curve_s, rows_s = meta["curve_s"], meta["stability_s"]
    print(
        f"{len(points)} points in {curve_s + rows_s:.1f} s (curve {curve_s:.1f} s, stability and p-p "
        f"{rows_s:.1f} s)" + (f"; checks {meta['check_s']:.1f} s" if meta["checks"] else "")
    )
    return EXIT_OK


def _bifurcation_command(args) -> int:
    from .studies import Context, study_spec
    from .sweep import parse_values

    p = _params_from(args)
    node = _parse_node(args.node, p)
    _check_duration(args.duration)
    if cli_environment.wanted(args):
        return _environment_command(args, p)
    _check_output(args.out, ".json", "--out")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise BadInput(f"--workers: {args.workers} is outside the allowed range [1, 256]")
    if args.scheduler:
        _check_scheduler(args.scheduler)
    if p.base_amplitude_m <= 0:
        raise BadInput("--amplitude: must be > 0 for a bifurcation diagram (the section samples the base period)")
    try:
        freqs = parse_values(args.f_base_range, "--f-base")
        if any(isinstance(f, str) for f in freqs):
            raise ValueError(f"--f-base: numbers only, got {args.f_base_range!r}")
        hi = RotorParams.param["base_frequency_hz"].bounds[1]
        for f in freqs:
            if not 0 < f <= hi:
                raise ValueError(f"--f-base: {f:g} is outside the allowed range (0, {hi:g}] Hz")
    except ValueError as e:
        raise BadInput(str(e)) from None
    base = p.values()
    steps = sum(math.ceil((args.duration + 8.0) / time_step_of(dict(base, base_frequency_hz=f))) for f in freqs)
    _confirm_cost(args, steps, f"this diagram ({len(freqs)} runs)")
    # the values as given (a list or a range), each its run; 8 s at most to settle, as the paper's studies
    spec = study_spec(
        "bifurcation",
        min(freqs),
        max(freqs),
        len(freqs),
        values_hz=[float(f) for f in freqs],
        duration_s=args.duration,
        max_discard_s=8.0,
        node=node,
    )
    out = _run_study(args, p, spec, "bifurcation", Context(workers=args.workers, scheduler=args.scheduler))
    out["n_points"] = len(out["rows"])
    if args.out:
        with atomic_open(args.out) as fh:
            json.dump(out, fh)
        out["out"] = args.out
    if args.json:
        print(json.dumps(out))
        return EXIT_OK
    print(f"bifurcation over f_base at node {out['meta']['node']} ({out['assumption_text']}); {out['meta']['test']}")
    for pt in out["rows"]:
        what = pt["kind"] + (f", period {pt['period']}" if pt.get("period") else "")
        if pt.get("k_01") is not None:
            what += f", K = {pt['k_01']:.2f}"
        if pt["kind"] == "diverged" and pt.get("growth_rate_1_s") is not None:
            what += f", growth {pt['growth_rate_1_s']:.1f} 1/s"
        print(f"  {pt['f_base_hz']:8.2f} Hz: {what}")
    return EXIT_OK


def _runup_command(args) -> int:
    from .studies import study_spec

    p = _params_from(args)
    set_param(p, "speed_rpm", args.from_rpm, "--from-rpm")
    set_param(p, "final_speed_rpm", args.to_rpm, "--to-rpm")
    set_param(p, "angular_accel_rad_s2", args.alpha, "--alpha")
    if args.unbalance is not None or p.model == "paper":
        set_param(p, "unbalance_kgm", 1e-5 if args.unbalance is None else args.unbalance, "--unbalance")
    if p.unbalance_kgm <= 0 and args.unbalance is None:
        raise BadInput("--unbalance: the model file has no unbalance; give one for the run-up [kg m]")
    if args.alpha <= 0:
        raise BadInput(f"--alpha: must be > 0 rad/s^2, got {args.alpha:g}")
    if args.to_rpm <= args.from_rpm:
        raise BadInput(f"--to-rpm: must be above --from-rpm ({args.from_rpm:g}), got {args.to_rpm:g}")
    if not (math.isfinite(args.window) and 0 < args.window <= 10):
        raise BadInput(f"--window: {args.window:g} is outside the allowed range (0, 10] s")
    _check_output(args.out, ".npz", "--out")
    spec = study_spec(
        "runup",
        args.from_rpm,
        args.to_rpm,
        1,
        frame_s=RUNUP_FRAME_S,
        accel_rad_s2=args.alpha,
        unbalance_kgm=p.unbalance_kgm,
        with_base_excitation=True,  # the CLI's run-up keeps what the flags give (--amplitude 0 by default)
        window_s=args.window,
    )
    try:
        q = spec.ramped(p)
    except ValueError as e:
        raise BadInput(str(e)) from None
    duration = spec.duration_s()
    dt = q.time_step()
    if args.window < MIN_WINDOW_STEPS * dt or duration / args.window > MAX_RUNUP_WINDOWS:
        raise BadInput(
            f"--window: {args.window:g} s gives {duration / args.window:.3g} windows of "
            f"{args.window / dt:.3g} time steps over the {duration:.3g} s run-up; a window needs at least "
            f"{MIN_WINDOW_STEPS} steps (dt {dt:.3g} s) and a run-up at most {MAX_RUNUP_WINDOWS:g} windows"
        )
    _confirm_cost(args, spec.estimated_steps(p), f"this run-up ({duration:.3g} s simulated)")
    result = _run_study(args, p, spec, "run-up")
    meta = result["meta"]
    env = meta["envelope"]
    if args.out:
        with atomic_path(args.out) as tmp:
            np.savez_compressed(
                tmp,
                speed_rpm=np.array(env["speed_rpm"]),
                amp_x_m=np.array(env["amp_x_m"]),
                amp_y_m=np.array(env["amp_y_m"]),
                params_json=json.dumps(result["params"]),
            )
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"run-up {args.from_rpm:g} -> {args.to_rpm:g} rpm at {args.alpha:g} rad/s^2 ({duration:.1f} s, "
            f"{meta['n_steps']} steps in {meta['simulation_wall_s']:.1f} s), {machine_text(q)}, "
            f"U {q.unbalance_kgm:g} kg m"
        )
        if meta["diverged"]:
            print(
                f"DIVERGED at t = {meta['diverged_at_s']:.3f} s ({meta['divergence_speed_rpm']:.0f} rpm). "
                + divergence_explanation(q)
            )
        for pk in meta["peaks"][:5]:
            print(f"  peak: Y single amplitude {pk['amplitude_m'] * 1e6:.2f} um at {pk['speed_rpm']:.0f} rpm")
        one_x = [c for c in meta["crossings"] if c["line"] == "1X"]
        print(
            "  1X critical speeds (Campbell, about static equilibrium): "
            + (", ".join(f"{c['speed_rpm']:.0f} rpm ({c['whirl']})" for c in one_x) or "none in range")
        )
    return EXIT_DIVERGED if meta["diverged"] else EXIT_OK


def _campbell_command(args) -> int:
    from .studies import study_spec

    p = _params_from(args)
    if not 2 <= args.points <= 1000:
        raise BadInput(f"--points: {args.points} is outside the allowed range [2, 1000]")
    if not 1 <= args.modes <= 100:
        raise BadInput(f"--modes: {args.modes} is outside the allowed range [1, 100]")
    if not (math.isfinite(args.to_rpm) and 0 < args.to_rpm <= 60000):
        raise BadInput(f"--to-rpm: {args.to_rpm:g} is outside the allowed range (0, 60000] rpm")
    spec = study_spec("campbell", 0.0, args.to_rpm, args.points, n_modes=args.modes)
    result = _run_study(args, p, spec, "Campbell")
    if args.json:
        print(json.dumps(result))
        return EXIT_OK
    rows, meta = result["rows"], result["meta"]
    print(f"Campbell diagram, 0 -> {args.to_rpm:g} rpm, {machine_text(p)}, B_N {meta['b_n']:g}")
    for line, name in (("1X", "1X"), ("VC", f"VC ({meta['b_n']:g}X)")):
        cr = [c for c in meta["crossings"] if c["line"] == line]
        print(
            f"  critical speeds, {name}: "
            + (", ".join(f"{c['speed_rpm']:.0f} rpm ({c['freq_hz']:.1f} Hz, {c['whirl']})" for c in cr) or "none")
        )
    bad = [r["speed_rpm"] for r in rows if not r["stable"]]
    bad_cc = [r["speed_rpm"] for r in rows if not r["closed_clearance_stable"]]
    print(
        "  about static equilibrium: " + ("stable at every speed" if not bad else f"UNSTABLE from {min(bad):.0f} rpm")
    )
    print(
        "  clearance closed: "
        + (
            "stable at every speed"
            if not bad_cc
            else f"UNSTABLE at {len(bad_cc)} of {len(rows)} speeds ({min(bad_cc):.0f}-{max(bad_cc):.0f} rpm)"
        )
    )
    return EXIT_OK


def _run_study(args, p: RotorParams, spec, desc: str, ctx=None, bar=None) -> dict:
    """Run one study of the engine (rotor_core.studies) to its end, its progress on a bar on a terminal (``bar``,
    or a new one); its result. A ValueError from its checks is refused as bad input (one line)."""
    from .studies import StudyPoint, run_to_end

    try:
        spec.check(p)
    except ValueError as e:
        raise BadInput(str(e)) from None
    bar = bar or _progress_bar(args, desc)

    def seen(e) -> None:
        if bar and isinstance(e, StudyPoint):
            bar.update_to(e.done / max(e.total, 1))

    try:
        return run_to_end(p, spec, ctx, on_event=seen)
    finally:
        if bar:
            bar.close()


def _progress_bar(args, desc):
    """A tqdm bar on stderr when it is a terminal and JSON is not asked for."""
    if getattr(args, "json", False) or getattr(args, "no_progress", False) or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=100, desc=desc, unit="%")
    bar.update_to = lambda fraction: bar.update(round(100 * fraction) - bar.n)
    return bar


#: a run or sweep estimated above this many time steps asks for --yes (about 10 min on one core at 3 us a step)
LARGE_STEPS = 2e8
SECONDS_PER_STEP = 3e-6  # the paper model's cost per step on one core (benchmarks/bench_solver.py)


def _confirm_cost(args, steps: float, what: str) -> None:
    """Refuse large work unless --yes: print the estimate (steps and time on one core) and exit 2."""
    if steps > LARGE_STEPS and not getattr(args, "yes", False):
        minutes = steps * SECONDS_PER_STEP / 60
        raise BadInput(
            f"{what} is estimated at {steps:.3g} time steps, about {minutes:.3g} min on one core; pass --yes to run it"
        )


#: springs at the shaft's ends above this [N/m] leave the shaft's stiffness (~1e8 N/m) below double precision's
#: resolution of the matrix: the first mode came out 0 Hz at 1e20 (fine at 1e18), every one at 1e25
MAX_END_STIFFNESS = 1e16
#: a steady window or a run-up window must span at least this many time steps
MIN_WINDOW_STEPS = 20
CHECK_DURATION_S = 1.0  # frc --check: the twin runs' length (a rate of 2 1/s changes the distance e^2 in it)
#: a run-up's envelope has at most this many windows
MAX_RUNUP_WINDOWS = 1e5
#: the run-up study's frames on the command line [s]: its progress steps, each simulated second (the envelope
#: is the whole run's)
RUNUP_FRAME_S = 1.0


def _check_output(path: str | None, ext: str, flag: str) -> None:
    """An output file's name and folder, checked before any work: the folder exists and is writable, and the name
    is not a link, a pipe or a device (the file is written beside it and renamed over it when complete)."""
    if path is None:
        return
    if not path.strip():
        raise BadInput(f"{flag}: an empty file name")
    if os.path.islink(path):
        raise BadInput(f"{flag}: {path!r} is a symbolic link; name the file itself")
    if os.path.exists(path) and not os.path.isdir(path) and not os.path.isfile(path):
        raise BadInput(f"{flag}: {path!r} is not a regular file (a pipe or a device)")
    if not path.endswith(ext):
        raise BadInput(f"{flag}: must name a {ext} file, got {path!r}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BadInput(f"{flag}: the folder {folder!r} does not exist")
    if os.path.isdir(path):
        raise BadInput(f"{flag}: {path!r} is a folder")
    _check_writable(folder, flag)


def _check_input_file(path: str, flag: str) -> None:
    """An input file that exists and is a regular file: a pipe or a device would block or never end."""
    if not os.path.exists(path):
        raise BadInput(f"{flag}: {path!r} does not exist")
    if not os.path.isfile(path):
        raise BadInput(f"{flag}: {path!r} is not a regular file")


def _check_writable(folder: str, flag: str) -> None:
    """Create and remove a file there: permissions alone do not tell (root passes os.access on /proc)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".rotor-core-write-test-"):
            pass
    except OSError as e:
        raise BadInput(f"{flag}: cannot write in {folder!r} ({e.strerror})") from None


def _check_pdf_printer() -> None:
    from .report.pdf import find_chromium

    if find_chromium() is None:
        raise BadInput("--pdf: needs Chromium (apt-get install chromium, or set ROTOR_CHROMIUM to its path)")


def _check_scheduler(address: str) -> None:
    from .sweep import check_scheduler

    try:
        check_scheduler(address)
    except ValueError as e:
        raise BadInput(f"--{e}") from None


def _check_duration(duration: float) -> None:
    if not (math.isfinite(duration) and 0 < duration <= 100):
        raise BadInput(f"--duration: {duration:g} is outside the allowed range (0, 100] s")


def _float_or_bad(text: str, flag: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise BadInput(f"{flag}: must be 'auto' or seconds in [0, 100], got {text!r}") from None
    if not (math.isfinite(v) and 0 <= v <= 100):
        raise BadInput(f"{flag}: {v:g} is outside the allowed range [0, 100] s")
    return v


COMMANDS = {
    "bifurcation": _bifurcation_command,
    "frc": _frc_command,
    "statics": _statics_command,
    "modes": _modes_command,
    "simulate": _simulate_command,
    "sweep": _sweep_command,
    "runup": _runup_command,
    "campbell": _campbell_command,
    "reproduce": _reproduce_command,
}


def main(argv=None) -> int:
    from .interrupts import interrupted
    from .threads import single_blas_thread

    parser = build_parser()
    try:
        try:
            single_blas_thread()
        except ValueError as e:
            raise BadInput(str(e)) from None
        args = parser.parse_args(argv)
        return COMMANDS[args.command](args)
    except (BadInput, ModelError) as e:  # ModelError: in range one by one, not runnable together
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `rotor-core ... | head`: the reader has gone; end quietly
        _quiet_stdout()
        return 141
    except Exception as e:  # an internal error: one line, not a traceback, unless asked for
        # Ctrl-C inside the compiled kernel comes back as a SystemError around it; inside other C code it can come
        # back as any exception without that context (seen once, under load): after Ctrl-C, every one is its end
        if interrupted(e) or _SIGINT.is_set():
            print("interrupted", file=sys.stderr)
            return 130
        if os.environ.get("ROTOR_CORE_DEBUG"):
            raise
        print(f"internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_INTERNAL


def _quiet_stdout() -> None:
    """After a closed pipe: point stdout at /dev/null so the interpreter's final flush does not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


#: after Ctrl-C a command has this long to end by itself (keep what finished, say so) before it is ended
INTERRUPT_GRACE_S = 1.0
_SIGINT = threading.Event()  # set by the console's Ctrl-C handler (_honour_ctrl_c)


def _honour_ctrl_c() -> None:
    """Ctrl-C raises KeyboardInterrupt as usual, and the process ends with exit 130 at most INTERRUPT_GRACE_S later
    whatever it was doing: a KeyboardInterrupt raised inside compiled or C code can be swallowed there (seen once in
    a harmonic-balance curve that then kept running), and the outputs are written whole or not at all
    (rotor_core.atomic), so ending then leaves no half-written file."""
    import signal

    def end_later() -> None:
        time.sleep(INTERRUPT_GRACE_S)
        print("interrupted", file=sys.stderr)
        os._exit(130)

    def handler(signum, frame):
        if not _SIGINT.is_set():
            _SIGINT.set()
            threading.Thread(target=end_later, daemon=True).start()
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    default_hook = sys.unraisablehook

    def unraisable(u) -> None:
        # Ctrl-C inside a C callback (numba compiling: llvmlite's object-cache notifier) cannot propagate and
        # would print a traceback; the command still ends, by the KeyboardInterrupt that follows or the timer
        if not (isinstance(u.exc_value, KeyboardInterrupt) and _SIGINT.is_set()):
            default_hook(u)

    sys.unraisablehook = unraisable


def console() -> None:
    _honour_ctrl_c()
    sys.exit(main())
