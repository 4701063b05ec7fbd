"""The study commands, each one kind of the study engine (rotor_core.studies): ``frc``, ``bifurcation``,
``runup`` and ``campbell``; each parses and checks its flags, runs the study and prints its result.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

from ..atomic import atomic_open, atomic_path
from ..model.resolve import machine_text
from ..params import RotorParams
from ..results import divergence_explanation
from ..studies.spec import step_ratio
from . import environment_flags as cli_environment
from .common import (
    CHECK_DURATION_S,
    EXIT_DIVERGED,
    EXIT_INCOMPLETE,
    EXIT_OK,
    LARGE_STEPS,
    MAX_RUNUP_WINDOWS,
    MIN_WINDOW_STEPS,
    RUNUP_FRAME_S,
    SECONDS_PER_STEP,
    BadInput,
    check_duration,
    check_output,
    check_scheduler,
    confirm_cost,
    json_text,
    params_from,
    parse_node,
    progress_bar,
    set_param,
    study_result,
)


def _truncation_said(check: dict) -> str:
    """What a check's verdict rests on, said beside a disagreement (its truncation converged, not, or not raised)."""
    if check["verdict_method"] == "monodromy":
        return "the verdict was the monodromy matrix's (truncated neither in harmonics nor in modes)"
    if check["truncation_converged"] is None:
        return "the verdict's truncation was not raised (--hill-converge checks raises it at the checked points)"
    if check["truncation_converged"]:
        return "the verdict's truncation had converged"
    return "the verdict's truncation did not converge in its ladder"


def _frc_range(text: str, flag: str, lo: float, hi: float) -> tuple[float, float, int]:
    """A:B[:N] (N values, default 200), or one value A (the curve's one point: its state and verdict)."""
    parts = str(text).split(":")
    try:
        if len(parts) not in (1, 2, 3):
            raise ValueError
        a = float(parts[0])
        b = float(parts[1]) if len(parts) > 1 else a
        n = int(parts[2]) if len(parts) == 3 else (200 if len(parts) == 2 else 1)
    except ValueError:
        raise BadInput(f"{flag}: expected A, A:B or A:B:N (numbers; N whole), got {text!r}") from None
    if len(parts) == 1:
        if not (math.isfinite(a) and lo < a <= hi):
            raise BadInput(f"{flag}: need {lo:g} < A <= {hi:g}, got {text!r}")
        return a, a, 1
    if not (math.isfinite(a) and math.isfinite(b)) or not (lo < a < b <= hi):
        raise BadInput(f"{flag}: need {lo:g} < A < B <= {hi:g}, got {text!r}")
    if not 2 <= n <= 5000:
        raise BadInput(f"{flag}: N={n} is outside the allowed range [2, 5000]")
    return a, b, n


def _frc_orders(text: str | None) -> tuple[int | None, dict]:
    """--harmonics: 'H' (one order for all) or 'f_base=16,f_vc=4'; None: the defaults."""
    from ..frequency.harmonic_balance import is_tone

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
    unknown = {k for k in orders if k not in ("f_base", "f_vc", "f_rot") and not is_tone(k)}
    if unknown:
        raise BadInput(
            f"--harmonics: frequencies are f_base, f_t1.. (the --base-tones), f_vc and f_rot, got "
            f"{', '.join(sorted(unknown))}"
        )
    for h in ([order] if order is not None else []) + list(orders.values()):
        if not 1 <= h <= 32:
            raise BadInput(f"--harmonics: {h} is outside the allowed range [1, 32]")
    return order, orders


def frc_command(args) -> int:
    from ..frequency.continuation import JUMP_REFINE_STEPS
    from ..studies import Context, study_spec
    from ..studies.frc import MONODROMY_PERIOD_MAX_S, row_key

    p = params_from(args)
    node = parse_node(args.node, p)
    check_output(args.out, ".npz", "--out")
    order, orders = _frc_orders(args.harmonics)
    if args.check < 0 or args.check > 50:
        raise BadInput(f"--check: {args.check} is outside the allowed range [0, 50]")
    if not 0 < args.monodromy_period <= MONODROMY_PERIOD_MAX_S:  # NaN fails it too
        raise BadInput(
            f"--monodromy-period: {args.monodromy_period:g} s is outside the allowed range "
            f"(0, {MONODROMY_PERIOD_MAX_S:g}]"
        )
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
    if args.hill_converge != "none" and args.stability not in ("hill", "hill+monodromy"):
        raise BadInput(f"--hill-converge {args.hill_converge}: needs --stability hill or hill+monodromy")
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
        monodromy_period_s=args.monodromy_period,
        arclength=bool(args.arclength),
        checks=args.check,
        check_duration_s=CHECK_DURATION_S,
        lyapunov_on_disagreement=not args.no_lyapunov,
        motion={"tones": args.base_tones} if args.base_tones else {},
    )
    try:
        spec.check(p)
        n_harmonics = len(spec.harmonic_balance(p).lattice.ks)
    except ValueError as e:
        raise BadInput(str(e)) from None
    estimate_s = spec.estimated_s(n_harmonics, p)
    if estimate_s > LARGE_STEPS * SECONDS_PER_STEP and not args.yes:
        raise BadInput(
            f"this curve ({n} points, {n_harmonics} harmonics) is estimated at about {estimate_s / 60:.3g} min "
            "on one core; pass --yes to run it"
        )
    print(
        f"frc: {n} points, {n_harmonics} harmonics, estimated at about {estimate_s:.3g} s on one core",
        file=sys.stderr,
    )
    # an arclength curve comes whole: its bar moves with the continuation's own progress
    bar = progress_bar(args, "frc") if args.arclength else None
    out = study_result(args, p, spec, "frc", Context(progress=bar.update_to if bar else None), bar=bar)
    points, meta = out["rows"], out["meta"]
    out["n_points"] = len(points)
    key = row_key(name)
    failed = [pt for pt in points if not pt["converged"]]
    out["n_not_converged"] = len(failed)
    out["not_converged_advice"] = not_converged_advice(failed, key, meta) if failed else None
    code = EXIT_INCOMPLETE if failed else EXIT_OK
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
                meta=np.array(json_text({k: v for k, v in out.items() if k != "rows"})),
            )
        out["out"] = args.out
    if args.json:
        print(json_text(out))
        return code
    orders_text = ", ".join(f"{k} {v}" for k, v in meta["harmonics"]["orders"].items())
    print(f"frc over {name} ({meta['method']}, orders {orders_text}; {out['assumption_text']})")
    if meta.get("motion"):
        from ..environment import motion_text

        print(f"  on top of the sine, fixed along the curve: foundation {motion_text(meta['motion'])}")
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
            f"NOT CONVERGED (residual {pt['residual']:.2g}): no verdict"
            if not pt["converged"]
            else "stability not computed"
            if pt["stable"] is None
            else "stable"
            if pt["stable"]
            else f"UNSTABLE ({pt['growth_rate_1_s']:.3g} 1/s"
            + (f" at {pt['least_stable_mode_hz']:.4g} Hz)" if np.isfinite(pt["least_stable_mode_hz"]) else ")")
        )
        if pt.get("verdict_method") == "monodromy":
            verdict += " by monodromy"  # not Hill's: the point is periodic (its verdict_by says more)
        lead = (
            f"T {pt['transmissibility']:7.3g}  R {pt['amplitude_ratio']:7.3g}  "
            if np.isfinite(pt["transmissibility"])
            else ""
        )
        print(f"  {pt[key]:10.4g}  {lead}p-p x {pt['pp_x_m'] * 1e6:9.3f} um  y {pt['pp_y_m'] * 1e6:9.3f} um  {verdict}")
    why_not = [pt for pt in points if pt["converged"] and pt["stable"] is None and pt.get("verdict_by")]
    if why_not:  # a method that was asked for and could not give a verdict there says why (the first of them)
        print(
            f"no verdict at {len(why_not)} of {len(points)} points; at {why_not[0][key]:.5g}: "
            + why_not[0]["verdict_by"]
        )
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
            + (" (to where it reached the runs' round-off floor)" if c.get("floor_reached") else "")
        )
        predicted = c["predicted_growth_rate_1_s"]
        slowest = c.get("predicted_slowest_rate_1_s")
        rate_said = ""
        if c.get("rate_agrees") is not None:
            off = 100 * (rate - slowest) / abs(slowest)
            rate_said = (
                f"; the verdict's slowest exponent is {slowest:.3g} 1/s"
                + (" (a relaxation pole)" if slowest != predicted else "")
                + f": the runs' rate {'is within' if c['rate_agrees'] else 'is NOT within'} 25 % of it ({off:+.0f} %)"
            )
        print(
            f"check at {c['value']:.5g}: harmonic balance "
            + {True: "stable", False: "unstable", None: "with no verdict"}[c["stable"]]
            + (f" ({predicted:.3g} 1/s)" if predicted is not None and math.isfinite(predicted) else "")
            + f"; a {c['perturbation_m'] * 1e9:g} nm perturbation between twin Newmark runs from its state {seen}"
            + rate_said
            + ("; THE CHECK DISAGREES with the verdict" if c["agrees"] is False else "")
            + (
                f"; they contradicted Hill's verdict, so the orbit's Lyapunov exponent "
                f"({c['lyapunov']['growth_rate_1_s']:.3g} +- {c['lyapunov']['growth_rate_se_1_s']:.2g} 1/s over "
                f"{c['lyapunov']['duration_s']:.3g} s) is the point's verdict now"
                if c.get("lyapunov")
                else ""
            )
            + (f"\n    verdict by {c['verdict_by']}" if c["verdict_by"] else "")
        )
    against = [c for c in meta["checks"] if c["agrees"] is False]
    if against:
        print(
            f"{len(against)} of {len(meta['checks'])} checks disagree with the verdict: "
            + "; ".join(f"at {c['value']:.5g} {_truncation_said(c)}" for c in against)
        )
    if meta["stopped"]:
        print(f"stopped: {meta['stopped']}")
    curve_s, rows_s = meta["curve_s"], meta["stability_s"]
    plural = "s" if len(points) != 1 else ""
    print(
        f"{len(points)} point{plural} in {curve_s + rows_s:.1f} s (curve {curve_s:.1f} s, stability and p-p "
        f"{rows_s:.1f} s)" + (f"; checks {meta['check_s']:.1f} s" if meta["checks"] else "")
    )
    if failed:
        print(out["not_converged_advice"])
    return code


def not_converged_advice(failed: list, key: str, meta: dict) -> str:
    """The points without an answer, in one paragraph: where, their residuals, and what may get them one (from
    what is known of them: a jump or fold near them, the truncation in force)."""
    where = ", ".join(f"{pt[key]:.5g}" for pt in failed[:8]) + (", ..." if len(failed) > 8 else "")
    worst = max(pt["residual"] for pt in failed)
    near = sorted({f["value"] for f in (meta["jumps"] or []) + (meta["folds"] or [])})
    orders = ",".join(f"{k}={min(v + 4, 32)}" for k, v in meta["harmonics"]["orders"].items())
    tips = ["a finer grid there (each point starts from its neighbour's solution)"]
    if near:
        tips.insert(0, "--arclength (jumps or folds near " + ", ".join(f"{v:.5g}" for v in near[:4]) + ")")
    tips.append(f"a higher truncation, e.g. --harmonics {orders}")
    tips.append("or simulate at those points (a time run needs no convergence)")
    return (
        f"NO ANSWER at {len(failed)} point{'s' if len(failed) != 1 else ''} ({where}): the harmonic balance did not "
        f"converge (largest residual {worst:.2g} of the clearance); try " + ", ".join(tips) + " (exit status 4)"
    )


def bifurcation_command(args) -> int:
    from ..studies import Context, study_spec
    from ..sweep import parse_values

    p = params_from(args)
    node = parse_node(args.node, p)
    check_duration(args.duration)
    check_output(args.out, ".json", "--out")
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise BadInput(f"--workers: {args.workers} is outside the allowed range [1, 256]")
    if args.scheduler:
        check_scheduler(args.scheduler)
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
        motion=cli_environment.motion_spec(args) if cli_environment.wanted(args) else {},
    )
    try:
        motion = spec.motion_at(p)
    except ValueError as e:
        raise BadInput(str(e)) from None
    base = p.values()
    steps = sum(
        math.ceil(step_ratio(q, motion) * math.ceil((args.duration + 8.0) / q.time_step()))
        for q in (RotorParams(**dict(base, base_frequency_hz=f)) for f in freqs)
    )
    confirm_cost(args, steps, f"this diagram ({len(freqs)} runs)")
    out = study_result(args, p, spec, "bifurcation", Context(workers=args.workers, scheduler=args.scheduler))
    out["n_points"] = len(out["rows"])
    if args.out:
        with atomic_open(args.out) as fh:
            fh.write(json_text(out))
        out["out"] = args.out
    if args.json:
        print(json_text(out))
        return EXIT_OK
    print(f"bifurcation over f_base at node {out['meta']['node']} ({out['assumption_text']}); {out['meta']['test']}")
    if out["meta"].get("motion"):
        from ..environment import motion_text

        print(f"  on top of the sine: foundation motion {motion_text(out['meta']['motion'])}")
    for pt in out["rows"]:
        what = pt["kind"] + (f", period {pt['period']}" if pt.get("period") else "")
        if pt.get("k_01") is not None:
            what += f", K = {pt['k_01']:.2f}"
        if pt["kind"] == "diverged" and pt.get("growth_rate_1_s") is not None:
            what += f", growth {pt['growth_rate_1_s']:.1f} 1/s"
        print(f"  {pt['f_base_hz']:8.2f} Hz: {what}")
    return EXIT_OK


def runup_command(args) -> int:
    from ..studies import study_spec

    p = params_from(args)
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
    check_output(args.out, ".npz", "--out")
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
        motion=cli_environment.motion_spec(args) if cli_environment.wanted(args) else {},
    )
    try:
        q = spec.ramped(p)
        motion = spec.motion_at(p)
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
    confirm_cost(args, spec.estimated_steps(p), f"this run-up ({duration:.3g} s simulated)")
    result = study_result(args, p, spec, "run-up")
    meta = result["meta"]
    env = meta["envelope"]
    if args.out:
        with atomic_path(args.out) as tmp:
            np.savez_compressed(
                tmp,
                speed_rpm=np.array(env["speed_rpm"]),
                amp_x_m=np.array(env["amp_x_m"]),
                amp_y_m=np.array(env["amp_y_m"]),
                params_json=json_text(result["params"]),
            )
    from ..environment import motion_text

    said = motion_text(motion.to_dict()) if motion is not None else ""
    if args.json:
        print(json_text(result))
    else:
        print(
            f"run-up {args.from_rpm:g} -> {args.to_rpm:g} rpm at {args.alpha:g} rad/s^2 ({duration:.1f} s, "
            f"{meta['n_steps']} steps in {meta['simulation_wall_s']:.1f} s), {machine_text(q)}, "
            f"U {q.unbalance_kgm:g} kg m" + (f"; foundation motion: {said}" if said else "")
        )
        if meta["diverged"]:
            print(
                f"DIVERGED at t = {meta['diverged_at_s']:.3f} s ({meta['divergence_speed_rpm']:.0f} rpm). "
                + divergence_explanation(q, said or None)
            )
        for pk in meta["peaks"][:5]:
            print(
                f"  peak: Y single amplitude {pk['amplitude_m'] * 1e6:.2f} um at {pk['speed_rpm']:.0f} rpm "
                f"(from {meta['relative_to']})"
            )
        one_x = [c for c in meta["crossings"] if c["line"] == "1X"]
        print(
            "  1X critical speeds (Campbell, about static equilibrium): "
            + (", ".join(f"{c['speed_rpm']:.0f} rpm ({c['whirl']})" for c in one_x) or "none in range")
        )
    return EXIT_DIVERGED if meta["diverged"] else EXIT_OK


def campbell_command(args) -> int:
    from ..studies import study_spec

    p = params_from(args)
    if not 2 <= args.points <= 1000:
        raise BadInput(f"--points: {args.points} is outside the allowed range [2, 1000]")
    if not 1 <= args.modes <= 100:
        raise BadInput(f"--modes: {args.modes} is outside the allowed range [1, 100]")
    if not (math.isfinite(args.to_rpm) and 0 < args.to_rpm <= 60000):
        raise BadInput(f"--to-rpm: {args.to_rpm:g} is outside the allowed range (0, 60000] rpm")
    spec = study_spec("campbell", 0.0, args.to_rpm, args.points, n_modes=args.modes)
    result = study_result(args, p, spec, "Campbell")
    if args.json:
        print(json_text(result))
        return EXIT_OK
    rows, meta = result["rows"], result["meta"]
    b_n = meta["b_n"]
    print(
        f"Campbell diagram, 0 -> {args.to_rpm:g} rpm, {machine_text(p)}, "
        + (f"B_N {b_n:g}" if b_n is not None else "no ball bearing (no VC line)")
    )
    cross = meta["crossings"]
    print(f"  critical speeds (the mode lines' crossings with 1X{'' if b_n is None else f' and VC ({b_n:g}X)'}):")
    if cross:
        heads = f"{'speed [rpm]':>11s} {'f [Hz]':>8s} {'whirl there':>12s} {'mode (tracked)':>15s} {'zeta':>8s}"
        print(f"    {'line':4s} {heads}")
        for c in cross:
            print(
                f"    {c['line']:4s} {c['speed_rpm']:11.0f} {c['freq_hz']:8.1f} {c['whirl']:>12s} "
                f"{c.get('line_whirl', c['whirl']):>15s} {c['damping_ratio']:8.4f}"
            )
    else:
        print("    none in range")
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


def criticals_command(args) -> int:
    """``criticals``: each forward 1X critical up to --to-rpm with its amplification factor (half-power, from the
    unbalance response at its mode's antinode to --unbalance, or the standard's), its separation margin from
    --band and the margin API 617 requires (rotor_core.analysis.margins); exit 0 whether or not they pass (the
    table says)."""
    from ..analysis.margins import STANDARD
    from ..assembly import build_system
    from ..frequency.unbalance_response import critical_speeds

    p = params_from(args)
    if args.band is None:
        from ..model.resolve import PAPER, resolve_model

        band = resolve_model(p.model).operating.band_rpm if p.model != PAPER else None
        if band is None:
            raise BadInput("--band: give the operating band MIN:MAX [rpm] (or band_rpm in the model's [operating])")
        args.band = f"{band[0]!r}:{band[1]!r}"
    try:
        lo, hi = (float(v) for v in str(args.band).split(":"))
    except ValueError:
        raise BadInput(f"--band: write MIN:MAX in rpm, got {str(args.band)[:40]!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi <= 60000):
        raise BadInput(f"--band: {lo:g}:{hi:g} must satisfy 0 < MIN < MAX <= 60000 rpm")
    to_rpm = 1.5 * hi if args.to_rpm is None else args.to_rpm
    if not (math.isfinite(to_rpm) and hi <= to_rpm <= 60000):
        raise BadInput(f"--to-rpm: {to_rpm:g} must lie between the band's top ({hi:g}) and 60000 rpm")
    u = args.unbalance_kgm  # --unbalance, checked with the parameters; none given: the standard's
    if u is not None and not u > 0:
        raise BadInput(f"--unbalance: {u:g} kg m; the criticals need one above 0 (or none: the standard's)")
    grade = _balance_grade(args.grade)
    if grade is not None and u is not None:
        raise BadInput("--grade and --unbalance both give the unbalance: give one")
    system = build_system(p)
    out = critical_speeds(p, system, (lo, hi), to_rpm, u, grade)
    out.update(standard=STANDARD, machine=machine_text(p), to_rpm=to_rpm)
    if args.json:
        print(json_text(out))
        return EXIT_OK
    print(
        f"critical speeds (1X, forward or planar modes) up to {to_rpm:g} rpm against the band {lo:g}-{hi:g} rpm, "
        f"{machine_text(p)}"
    )
    amount = f"{out['unbalance_kgm'] * 1e6:.4g} g mm"
    print(f"  rules: {STANDARD}; unbalance {amount} at each mode's antinode ({out['unbalance_rule']})")
    print(f"  {'rpm':>7} {'mode Hz':>8} {'zeta':>7} {'AF':>6} {'margin %':>9} {'required %':>10}  verdict")
    for r in out["criticals"]:
        af = "-" if r["amplification_factor"] is None else f"{r['amplification_factor']:.2f}"
        where = "inside the band" if r["separation_margin_pct"] < 0 else ""
        verdict = "passes" if r["passes"] else "FAILS"
        note = "" if r["af_method"] == "half-power" else f" (AF: {r['af_method']})"
        shared = (
            f"; AF read on the response peak at {r['response_peak_rpm']:.0f} rpm (node {r['node']})"
            if r["response_peak_rpm"] is not None
            and abs(r["response_peak_rpm"] - r["speed_rpm"]) > 0.03 * r["speed_rpm"]
            else ""
        )
        print(
            f"  {r['speed_rpm']:7.0f} {r['mode_hz']:8.2f} {r['damping_ratio']:7.4f} {af:>6} "
            f"{r['separation_margin_pct']:9.1f} {r['required_margin_pct']:10.1f}  "
            f"{verdict} {where}{note}{shared}".rstrip()
        )
    if not out["criticals"]:
        print("  none: no forward mode meets 1X below --to-rpm")
    for r in out["criticals"]:  # the worst ball bearing round each critical, and whether every one passes
        if not r["clearance"]:
            continue
        c = max(r["clearance"], key=lambda b: b["used_pct"])
        failing = [b["station"] for b in r["clearance"] if not b["passes"]]
        print(
            f"  clearance round {r['speed_rpm']:.0f} rpm: the largest at {c['station']}, p-p "
            f"{c['peak_pp_m'] * 1e6:.3g} um = {c['used_pct']:.3g} % of its diametral clearance (limit 75 %): "
            + (f"FAILS at {', '.join(failing)}" if failing else f"all {len(r['clearance'])} ball bearings pass")
        )
    return EXIT_OK


def _balance_grade(text: str | None) -> float | None:
    """--grade: "G2.5", "g6.3" or "2.5" -> 2.5 [mm/s]; None when not given; BadInput when not a grade."""
    if text is None:
        return None
    body = str(text)[:20].strip()
    body = body[1:] if body[:1] in "Gg" else body
    try:
        grade = float(body)
    except ValueError:
        raise BadInput(
            f"--grade: write an ISO 21940-11 grade such as G2.5 or 6.3 [mm/s], got {str(text)[:20]!r}"
        ) from None
    if not (math.isfinite(grade) and 0.01 <= grade <= 4000):
        raise BadInput(f"--grade: G{grade:g} is outside ISO 21940-11's grades (G0.4 to G4000; at least 0.01 here)")
    return grade


def _bounds(text: str, flag: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in str(text).split(":"))
    except ValueError:
        raise BadInput(f"{flag}: write MIN:MAX, got {str(text)[:40]!r}") from None
    return lo, hi


def design_rings_command(args) -> int:
    """``design-rings``: the ring designer (rotor_core.studies.ring_design) on a model; the best design written
    as a model file that extends it (--out), the search as a report (--report)."""
    from ..studies import Context, study_report, study_spec
    from ..studies.frc import FrcSpec

    p = params_from(args)
    check_output(args.out, ".toml", "--out")
    check_output(args.report, ".html", "--report")
    start, stop, n = _frc_range(args.f_base, "--f-base", 0.1, 5000.0)
    k_lo, k_hi = _bounds(args.stiffness, "--stiffness")
    e_lo, e_hi = _bounds(args.loss, "--loss")
    try:
        n_k, n_e = (int(v) for v in str(args.grid).lower().split("x"))
    except ValueError:
        raise BadInput(
            f"--grid: write KxE (stiffnesses x loss factors), e.g. 5x4, got {str(args.grid)[:20]!r}"
        ) from None
    fields = dict(stiffness_min_n_m=k_lo, stiffness_max_n_m=k_hi, loss_min=e_lo, loss_max=e_hi, n_stiffness=n_k)
    fields.update(n_loss=n_e, refine_evaluations=args.refine, objective=args.objective, law=args.law)
    fields.update(motion={"tones": args.base_tones} if args.base_tones else {})
    spec = study_spec("ring-design", start, stop, n, **fields)
    try:
        spec.check(p)
    except ValueError as e:
        raise BadInput(str(e)) from None
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise BadInput(f"--workers: {workers} must be at least 1")
    # a candidate costs a harmonic-balance curve over the band, measured on this machine by one probe point
    curve_s = FrcSpec(start=start, stop=stop, n=n, stability="hill").estimated_s(0, p)
    grid_n = n_k * n_e
    estimate_s = curve_s * (1 + math.ceil(grid_n / workers) + args.refine)
    if estimate_s > 600 and not args.yes:
        raise BadInput(
            f"this search ({1 + grid_n + args.refine} curves of {n} points) is estimated at about "
            f"{estimate_s / 60:.3g} min; pass --yes to run it"
        )
    print(
        f"design-rings: {1 + grid_n} curves ({workers} processes for the grid) and at most {args.refine} more, "
        f"estimated at about {estimate_s:.3g} s",
        file=sys.stderr,
    )
    result = study_result(args, p, spec, "design-rings", Context(workers=None if workers > 1 else 1))
    meta = result["meta"]
    if args.out and meta["design_text"]:
        from ..atomic import atomic_open

        with atomic_open(args.out, "w", encoding="utf-8") as fh:
            fh.write(meta["design_text"])
        result["design_file"] = args.out
    if args.report:
        study_report(result, args.report)
        result["report"] = args.report
    if args.json:
        print(json_text(result))
        return EXIT_OK
    from ..studies import kind_of

    print(f"ring design, {machine_text(p)}: {kind_of('ring-design').summary(result)}")
    print(f"  not searched: {'; '.join(meta['not_searched'])}")
    for r in meta["front"]:
        print(
            f"  front: k1 {r['stiffness_n_m']:.4g} N/m, loss {r['loss_factor']:.3g}: {r['objective']:.4g} at "
            f"{r['at_hz']:.4g} Hz"
        )
    if "design_file" in result:
        print(f"wrote design {args.out} (extends the model; rotor-core frc --model {args.out} ... reproduces it)")
    elif args.out:
        print(f"no feasible design: {args.out} not written")
    if "report" in result:
        print(f"wrote report {args.report}")
    return EXIT_OK
