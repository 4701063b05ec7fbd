"""The argument parser: every subcommand and its flags (the parameter flags from rotor_core.param_fields)."""

from __future__ import annotations

import argparse

from ..params import RotorParams, flag_params
from . import environment_flags as cli_environment
from .any_study import add_compare_flags
from .common import SWEEP_ALIASES, Parser, add_common, add_flag, add_model


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="rotor-core", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)

    m = sub.add_parser("modes", help="natural frequencies, damping, whirl and stability")
    add_common(m)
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
    m.add_argument(
        "--shapes",
        type=int,
        default=0,
        metavar="N",
        help="the first N vibration modes' shapes along the shaft (orbit size, whirl per node, strain "
        "energy by element; --json: the normalised complex shapes)",
    )
    m.add_argument(
        "--report",
        metavar="FILE.html",
        help="write an offline report: the modes table and the first vibrating modes' shapes (--shapes N of "
        "them, default 6), with the machine drawn (a model)",
    )

    st = sub.add_parser(
        "statics", help="the static equilibrium under gravity: sag, ring and support offsets, ball loads"
    )
    add_common(st, speed=False)

    s = sub.add_parser("simulate", help="one time simulation to steady state, with its spectrum")
    add_common(s)
    for name in ("base_frequency_hz", "base_amplitude_m", "base_direction", "unbalance_kgm"):
        add_flag(s, name)
    s.add_argument("--duration", type=float, default=1.0, help="steady-state window to record [s] (default 1)")
    s.add_argument(
        "--discard", default="auto", help="transient to drop [s], or 'auto' (default): until two windows agree"
    )
    s.add_argument("--node", default="mid", help="shaft node to report: 'mid' or an index 0..NE")
    add_flag(s, "dt_s")
    s.add_argument("--out", help="save every DOF's time history, the DOF map and parameters to FILE.npz")
    s.add_argument("--report", help="write a static offline HTML report of this run to FILE.html (+ FILE.json)")
    s.add_argument("--pdf", help="also print the report to FILE.pdf (headless Chromium; the HTML beside it)")
    s.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")
    add_compare_flags(s)
    cli_environment.add_flags(s)

    ru = sub.add_parser("runup", help="speed ramp with unbalance: amplitude envelope vs speed and its peaks")
    add_common(ru, speed=False)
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
    cli_environment.add_flags(ru, spectra=False)  # a foundation motion during the ramp (a shock at t = 0)

    ca = sub.add_parser("campbell", help="Campbell diagram: modes vs speed, critical speeds, stability vs speed")
    add_common(ca, speed=False)
    ca.add_argument("--to-rpm", type=float, default=20000.0, help="highest speed [rpm] (default 20000)")
    ca.add_argument("--points", type=int, default=41, help="number of speeds from 0 (default 41)")
    ca.add_argument("--modes", type=int, default=8, help="modes per speed (default 8)")

    cr = sub.add_parser(
        "criticals", help="critical speeds against the operating band: amplification factors and API 617 margins"
    )
    add_common(cr, speed=False)
    add_flag(
        cr, "unbalance_kgm", help="the unbalance at each mode's antinode [kg m] (default: the standard 6350 W / N g mm)"
    )
    cr.add_argument(
        "--band",
        metavar="MIN:MAX",
        help="the operating speed band [rpm], e.g. 4000:5000 (default: the model file's [operating] band_rpm)",
    )
    cr.add_argument(
        "--to-rpm", type=float, help="highest speed searched for criticals [rpm] (default 1.5 x the band top)"
    )
    cr.add_argument(
        "--grade",
        metavar="G",
        help="an ISO 21940-11 balance quality grade, e.g. G2.5 or 6.3 [mm/s]: the unbalance is its permissible "
        "residual 9549 G m / n g mm (instead of --unbalance or the API 617 standard's)",
    )

    dr = sub.add_parser(
        "design-rings",
        help="search the damping rings' stiffness and loss factor for the least worst response over a band, "
        "stable throughout (harmonic balance), and write the design as a model file",
    )
    add_common(dr)
    add_flag(dr, "base_amplitude_m")
    add_flag(dr, "unbalance_kgm")
    dr.add_argument("--f-base", default="10:300:30", metavar="A:B[:N]", help="the band [Hz] (default 10:300:30)")
    dr.add_argument("--stiffness", default="3e5:3e6", metavar="MIN:MAX", help="k1 bounds [N/m] (default 3e5:3e6)")
    dr.add_argument("--loss", default="0.05:0.5", metavar="MIN:MAX", help="loss-factor bounds (default 0.05:0.5)")
    dr.add_argument("--grid", default="5x4", metavar="KxE", help="stiffnesses x loss factors searched first (5x4)")
    dr.add_argument("--refine", type=int, default=12, help="Nelder-Mead evaluations after the grid (default 12)")
    dr.add_argument("--objective", default="transmissibility", choices=("transmissibility", "response"))
    dr.add_argument("--law", help="the rings' law for the design (default: each ring's own)")
    dr.add_argument(
        "--base-tones",
        metavar="TONES",
        help="foundation tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],... on top of the band's sine, in every "
        "candidate's curve (as frc --base-tones)",
    )
    dr.add_argument("--out", metavar="FILE.toml", help="write the best design as a model file extending the model")
    dr.add_argument("--report", metavar="FILE.html", help="write the search as an offline report")
    dr.add_argument("--workers", type=int, help="local processes for the grid (default: every core)")
    dr.add_argument("--yes", action="store_true", help="run a search estimated above 10 minutes")
    dr.add_argument("--no-progress", action="store_true", help="no progress on stderr")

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
    add_common(bf)
    add_flag(bf, "base_amplitude_m")
    add_flag(bf, "base_direction")
    bf.add_argument("--f-base", dest="f_base_range", required=True, metavar="VALUES", help="a:b:n or a,b,c [Hz]")
    bf.add_argument("--duration", type=float, default=3.0, help="steady record per run [s] (default 3)")
    bf.add_argument("--node", default="mid", help="shaft node: 'mid' or an index 0..NE")
    bf.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    bf.add_argument("--scheduler", help="Dask scheduler address")
    bf.add_argument("--out", help="save the points to FILE.json")
    bf.add_argument("--no-progress", action="store_true", help="no progress bar")
    bf.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")
    cli_environment.add_flags(bf, spectra=False)  # tones or random motion on top of the swept sine

    fr = sub.add_parser(
        "frc", help="frequency-response curve by multi-frequency harmonic balance (f_base, A or speed), with stability"
    )
    add_common(fr, speed=False)
    add_flag(fr, "base_amplitude_m")
    add_flag(fr, "base_direction")
    add_flag(fr, "unbalance_kgm")
    fr.add_argument(
        "--speed-rpm",
        dest="speed_text",
        metavar="RPM|A:B[:N]",
        help="shaft speed [rpm]; a range A:B[:N] gives the curve over speed (with --unbalance, or base excitation)",
    )
    fr.add_argument(
        "--f-base",
        dest="f_base_range",
        metavar="A:B[:N]|F",
        help="f_base range [Hz] (N values, default 200), or one value",
    )
    fr.add_argument("--amplitude-range", metavar="A:B[:N]|A", help="base amplitude range [m], or one value")
    fr.add_argument("--speed-range", metavar="A:B[:N]", help=argparse.SUPPRESS)  # 0.4's spelling of --speed-rpm A:B
    fr.add_argument(
        "--harmonics",
        default=None,
        metavar="H|NAME=H,...",
        help="lattice orders: one H for every frequency (|k|_1 <= H) or per frequency, e.g. f_base=16,f_vc=4 "
        "(default: rotor_core.frequency.default_orders, f_base=16,f_vc=4 for the base-excitation curves)",
    )
    fr.add_argument(
        "--base-tones",
        metavar="TONES",
        help="foundation tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],... on top of the sine (along --direction "
        "unless named), fixed along the curve: each a base frequency of the lattice (f_t1, f_t2, ...; orders by "
        "--harmonics f_t1=H)",
    )
    fr.add_argument("--node", default="mid", help="shaft node for p-p and tones: 'mid' or an index 0..NE")
    fr.add_argument("--arclength", action="store_true", help="pseudo-arclength continuation (follows folds)")
    fr.add_argument(
        "--stability",
        default="hill+monodromy",
        choices=("hill+monodromy", "hill", "averaged", "monodromy", "none"),
        help="each point's stability: hill+monodromy (default): Hill's method, and at points whose frequencies "
        "have a common period up to 0.25 s (at most 48000 monodromy steps) the monodromy matrix's verdict instead, "
        "Hill's beside it (seconds a point there); hill: Hill's method alone; the averaged linearisation; the "
        "monodromy matrix along the integrated orbit (points with such a period; the others get none); or none",
    )
    fr.add_argument(
        "--monodromy-period",
        type=float,
        default=0.25,
        metavar="S",
        help="the longest common period of the frequencies a monodromy verdict is taken over [s] (default 0.25; "
        "up to 10). A longer one takes minutes a point: with --stability monodromy for a point such as the drive "
        "line's 60 Hz (1.93 s); the default stability's 48000-step cap still applies",
    )
    fr.add_argument(
        "--check",
        type=int,
        default=3,
        metavar="N",
        help="at N points (the peak, the least stable, the ends) start twin Newmark runs from the harmonic-balance "
        "state, one with a 1 nm random perturbation, and report the growth rate of their distance beside Hill's "
        "(default 3; 0: none); where their sign contradicts Hill's verdict, the orbit's leading Lyapunov exponent "
        "(the linearisation carried along the integrated orbit for 2 s) becomes that point's verdict",
    )
    fr.add_argument(
        "--no-lyapunov",
        action="store_true",
        help="keep Hill's verdict where a check contradicts it (no Lyapunov exponent: it takes seconds to a "
        "minute a point)",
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

    sy = sub.add_parser(
        "study",
        help="any study of the engine by its kind (frc, response, runup, campbell, bifurcation, environment, "
        "ring-design) with its fields, as the page's study views run them; --compare: a configuration B beside it",
    )
    sy.add_argument(
        "kind", help="the study's kind: frc, response, runup, campbell, bifurcation, environment, ring-design"
    )
    add_common(sy)
    for flag, name in flag_params().items():
        if flag not in sy._option_string_actions:
            add_flag(sy, name)
    sy.add_argument(
        "--field",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="one of the study spec's fields (SI units), e.g. --field start=10 --field stop=300 --field n=20; "
        "VALUE is JSON (numbers, true, null, lists, objects) or plain text (repeatable)",
    )
    sy.add_argument("--out", metavar="FILE.csv", help="write the study's rows as CSV")
    sy.add_argument("--report", metavar="FILE.html", help="write an offline report (with --compare: of both)")
    sy.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    sy.add_argument("--scheduler", help="Dask scheduler address")
    sy.add_argument("--no-progress", action="store_true", help="no progress on stderr")
    sy.add_argument("--yes", action="store_true", help="run even when the cost estimate is large")
    add_compare_flags(sy)

    w = sub.add_parser("sweep", help="every combination of parameter values, in parallel, as one table")
    w.add_argument("--preset", default="paper", choices=sorted(RotorParams.PRESETS))
    add_model(w)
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
