"""Time simulations: ``simulate`` (one run, or one in a foundation environment), ``sweep`` (cases over a
grid) and ``reproduce`` (the paper's figures as studies).
"""

from __future__ import annotations

import math
import os
import sys

from ..model.resolve import machine_text
from ..params import RotorParams, assumption_text, time_step_of
from . import environment_flags as cli_environment
from .any_study import compared_params
from .common import (
    EXIT_DIVERGED,
    EXIT_OK,
    MIN_WINDOW_STEPS,
    SWEEP_ALIASES,
    BadInput,
    bind_to,
    check_duration,
    check_output,
    check_pdf_printer,
    check_scheduler,
    check_writable,
    confirm_cost,
    float_or_bad,
    json_text,
    params_from,
    parse_node,
    progress_bar,
)
from .machine import model_facts


def simulate_command(args) -> int:
    p = params_from(args)
    node = parse_node(args.node, p)
    check_duration(args.duration)
    q = compared_params(args)
    if cli_environment.wanted(args):
        if q is not None:
            raise BadInput("--compare: compares runs under the foundation's single sine (not a foundation environment)")
        return environment_command(args, p)
    discard = args.discard if args.discard == "auto" else float_or_bad(args.discard, "--discard")
    check_run_outputs(args)
    if q is not None:
        return _compare_command(args, p, q, node, discard)
    out, result, rotation = _simulate(args, p, node, discard)
    out.update(write_run_outputs(args, result, out.pop("_steady")))
    if args.json:
        print(json_text(out))
    else:
        from ..model.resolve import vc_ratio
        from ..simulate import bound_text

        geometric = f", geometric {out['b_n_geometric']:.3f}" if p.model == "paper" else ""
        vc = (
            f"f_vc {out['f_vc_hz']:.1f} Hz, B_N {out['b_n']:g}{geometric}"
            if vc_ratio(p) is not None
            else "no ball bearing, no VC"
        )
        print(
            f"{p.speed_rpm:g} rpm (f_rot {out['f_rot_hz']:.2f} Hz, {vc}), {machine_text(p)}, "
            f"base {p.base_amplitude_m:g} m at {p.base_frequency_hz:g} Hz in {p.base_direction}"
        )
        print(f"assumptions: {assumption_text(p)}")
        if rotation is not None:
            from ..base_rotation import rotation_text

            print(rotation_text(rotation))
        if result.bearing_bound is not None:
            print(bound_text(result.bearing_bound, p.divergence_clearances))
        if result.diverged:
            print(result.divergence_reason)
            g, pred = out["growth_rate_1_s"], out["predicted_growth_mode"]
            if g is not None:
                phase = out["growth_phase"]
                print(
                    f"growth rate {g:.1f} 1/s at {out['growth_frequency_hz']:.1f} Hz (fitted on the exponential phase "
                    f"{phase['from_s']:.3g}-{phase['to_s']:.3g} s, where the envelope grew {phase['factor']:.3g} times"
                    + (
                        f", before it levelled off at {phase['saturation'] * 1e6:.3g} um)"
                        if phase["saturation"] is not None
                        else ")"
                    )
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
        if written_text(out):
            print(written_text(out))
    return EXIT_DIVERGED if result.diverged else EXIT_OK


def _simulate(args, p: RotorParams, node: int, discard, desc: str = "simulate"):
    """One run of ``simulate``'s flags on ``p`` at ``node``: its JSON (``_steady``: the SteadyState, for the
    outputs), the result and the base rotation."""
    from ..analysis import steady_state
    from ..simulate import Simulation

    dt = p.time_step()
    if args.duration < MIN_WINDOW_STEPS * dt:
        raise BadInput(
            f"--duration: {args.duration:g} s is under {MIN_WINDOW_STEPS} time steps (dt {dt:.3g} s): nothing to "
            "measure a steady state on"
        )
    confirm_cost(args, p.estimated_steps(args.duration, 8.0 if discard == "auto" else discard), "this run")
    from ..assembly import build_system
    from ..base_rotation import RotationError
    from ..environment import record_names
    from ..model.resolve import bearing_nodes

    system = build_system(p)
    # the node, its bearings' nodes and every link coordinate: what an environment run records, so a tone and
    # the knobs' sine settle on the same signals and give one run
    record = "all" if args.out else record_names(system, node, bearing_nodes(p.values()))
    try:
        rotation = cli_environment.rotation_from(args, system)
        sim = Simulation(p, record=record, node=node, system=system, base_rotation=rotation)
    except RotationError as e:
        raise BadInput(str(e)) from None
    duration = args.duration
    if rotation is not None and rotation.record is not None:  # a record is run from its start to at most its end
        discard = 0.0 if discard == "auto" else discard
        room = rotation.record.duration_s - discard - 2 * sim.dt
        if room <= 0:
            raise BadInput(
                f"--base-rate-record: the record lasts {rotation.record.duration_s:g} s, under the --discard of "
                f"{discard:g} s"
            )
        duration = min(duration, room)
    bar = progress_bar(args, desc)
    result = sim.run(duration_s=duration, discard_s=discard, progress=bar.update_to if bar else None)
    if bar:
        bar.close()
    steady = steady_state(result)
    out = steady.to_dict()
    out["rayleigh_xi"] = [p.rayleigh_xi1, p.rayleigh_xi2]
    out["divergence_bound_m"] = p.divergence_bound_m
    out["bearing_bound"] = result.bearing_bound
    out["base_rotation"] = result.base_rotation
    out["predicted_growth_rate_1_s"] = out["predicted_growth_mode"] = None
    if result.diverged:  # the linearised mode that should be growing, beside the measured growth
        from ..modal import modal_summary

        mode = modal_summary(p, sim.system, sim.static).predicted_growth(steady.growth_frequency_hz)
        if mode:
            out.update(predicted_growth_rate_1_s=mode["growth_rate_1_s"], predicted_growth_mode=mode)
    if p.model != "paper":
        facts = model_facts(p, result)
        responses = {b["node"]: b for b in out.get("bearings", [])}  # each bearing's response, where recorded
        for b in facts["bearings"]:
            b.update({k: v for k, v in responses.get(b["node"], {}).items() if k != "node"})
        out.update(facts)
    out["_steady"] = steady
    return out, result, rotation


def _compare_command(args, p: RotorParams, q: RotorParams, node: int, discard) -> int:
    """simulate --compare: A's run and B's, then what differs and their measures as A, B and B - A."""
    from ..analysis.compare import measure_rows
    from ..analysis.measures import measure_keys
    from ..model.diff import configuration_differences
    from .any_study import compare_labels, differences_text

    if args.out:
        raise BadInput("--out: with --compare, write --report (both runs and B - A) or --json")
    confirm_cost(args, q.estimated_steps(args.duration, 8.0 if discard == "auto" else discard), "run B")
    if not 0 <= node <= q.n_elements:
        raise BadInput(f"--node: {node} is outside B's nodes [0, {q.n_elements}]")
    runs = [_simulate(args, r, node, discard, desc) for r, desc in ((p, "simulate A"), (q, "simulate B"))]
    (out_a, res_a, _), (out_b, res_b, _) = runs
    steady_a, steady_b = out_a.pop("_steady"), out_b.pop("_steady")
    keys = [*measure_keys(), "settled", "growth_rate_1_s", "f_rot_hz", "f_vc_hz"]
    measures = measure_rows(out_a, out_b, keys)
    differences = configuration_differences(p.values(), q.values())
    labels = compare_labels(args)
    written = {}
    if args.report:
        from ..report.compare import run_comparison_report

        run_comparison_report(args.report, res_a, steady_a, res_b, steady_b, measures, differences, labels)
        written["report"] = args.report
        if args.pdf:
            from ..report.pdf import html_to_pdf

            written["pdf"] = html_to_pdf(args.report, args.pdf)
    if args.json:
        print(json_text(dict(a=out_a, b=out_b, differences=differences, measures=measures, **written)))
    else:
        print(f"node {node}, A: {labels[0]}; B: {labels[1]}")
        print("what differs:")
        print("\n".join(differences_text(differences)))
        for run, name in ((res_a, "A"), (res_b, "B")):
            if run.diverged:
                print(f"{name} DIVERGED: {run.divergence_reason}")
        print(f"  {'measure':34s} {'A':>12s} {'B':>12s} {'B - A':>12s}")
        for m in measures:
            um = m["name"].endswith("_m")
            f = (lambda v: f"{v * 1e6:12.4g}") if um else (lambda v: f"{v:12.4g}")
            name = m["name"][:-2] + " [um]" if um else m["name"]
            print(f"  {name:34s} {f(m['a'])} {f(m['b'])} {f(m['difference'])}")
        if written_text(written):
            print(written_text(written))
    return EXIT_DIVERGED if res_a.diverged or res_b.diverged else EXIT_OK


def written_text(out: dict) -> str:
    """The files a run wrote, one line (empty when none)."""
    kinds = (("out", "record"), ("report", "report"), ("pdf", "PDF"))
    files = [f"{what} {out[key]}" for key, what in kinds if key in out]
    return ("wrote " + ", ".join(files)) if files else ""


def check_run_outputs(args) -> None:
    """--out, --report and --pdf checked before a run (a report is written beside a PDF)."""
    check_output(args.out, ".npz", "--out")
    check_output(args.report, ".html", "--report")
    if args.pdf:
        check_output(args.pdf, ".pdf", "--pdf")
        check_pdf_printer()
        args.report = args.report or args.pdf[:-4] + ".html"


def write_run_outputs(args, result, steady, environment: dict | None = None) -> dict:
    """What --out, --report and --pdf asked for, written; their paths for the JSON."""
    written = {}
    if args.out:
        result.save(args.out)
        written["out"] = args.out
    if args.report:
        from ..report import run_report

        run_report(result, args.report, steady, environment=environment)
        written["report"] = args.report
        if args.pdf:
            from ..report.pdf import html_to_pdf

            written["pdf"] = html_to_pdf(args.report, args.pdf)
    return written


def environment_command(args, p: RotorParams) -> int:
    """simulate with --base-tones/--base-motion/--base-psd/--base-shock (rotor_core.cli_environment)."""
    from ..base_motion import MotionError
    from ..environment import run_environment, summarise

    check_output(args.spectra, ".json", "--spectra")
    check_run_outputs(args)
    discard = cli_environment.lead_in_s(args)
    if discard != "auto":
        discard = discard if isinstance(discard, float) else float_or_bad(discard, "--discard")
    lead_in = 8.0 if discard == "auto" else discard  # at most, settling window by window
    try:
        sim, table, duration = cli_environment.prepare(args, p, 0.0 if discard == "auto" else discard)
    except (MotionError, ValueError) as e:  # a RotationError is a ValueError
        raise BadInput(str(e)) from None
    confirm_cost(args, (duration + lead_in) / sim.dt, "this run")
    bar = progress_bar(args, "simulate")
    try:
        result = run_environment(sim, duration, discard, progress=bar.update_to if bar else None)
    except MotionError as e:
        raise BadInput(str(e)) from None
    finally:
        if bar:
            bar.close()
    out = summarise(result, sim, table)
    out.update(assumptions=assumption_text(p), machine=machine_text(p))
    if args.out or args.report:
        from ..analysis import steady_state

        run = result.to_result(sim)
        out.update(write_run_outputs(args, run, steady_state(run), environment=out))
    if sim.base_rotation is not None:
        from ..base_rotation import rotation_text

        out.update(
            base_rotation=sim.base_rotation.to_dict(),
            assumptions=f"{out['assumptions']}; {rotation_text(sim.base_rotation)}",
        )
    if args.spectra:
        cli_environment.write_spectra(args.spectra, out)
        out["spectra_file"] = args.spectra
    print(cli_environment.printed(out, p, args.json))
    if not args.json and written_text(out):
        print(written_text(out))
    return EXIT_DIVERGED if out["diverged"] else EXIT_OK


def sweep_command(args) -> int:
    from ..sweep import CasesInterrupted, build_cases, parse_values, run_sweep, summary_text, validate_case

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
    check_duration(args.duration)
    discard = args.discard if args.discard == "auto" else float_or_bad(args.discard, "--discard")
    check_output(args.out, ".npz", "--out")
    if args.out:
        check_output(args.out[:-4] + ".csv", ".csv", "--out (its .csv)")
    if args.scheduler:
        check_scheduler(args.scheduler)
    fixed = {k: v[0] for k, v in grid.items() if len(v) == 1}
    swept = {k: v for k, v in grid.items() if len(v) > 1} or {k: v for k, v in list(grid.items())[:1]}
    for k in swept:
        fixed.pop(k, None)
    if args.model is not None and args.model != "paper":
        from ..model.resolve import MIRRORED, MODEL_KNOBS, resolve_model

        bound = bind_to(RotorParams.preset(args.preset), args.model, sorted(set(grid) & MODEL_KNOBS))
        # what a case's parameters need of it: its mirrors, its unbalance, its [operating] point unless swept
        # (an environment's motion replaces the table's sine)
        operating = [
            k
            for k in resolve_model(bound.model).operating.knobs()
            if not (cli_environment.wanted(args) and k.startswith("base_"))
        ]
        carried = ("model", *MIRRORED, "unbalance_kgm", "unbalance_node", *operating)
        fixed = {k: getattr(bound, k) for k in carried if k not in swept} | fixed
    motion = None
    if cli_environment.wanted(args):
        if {"base_amplitude_m", "base_frequency_hz"} & (set(grid) | set(fixed)):
            raise BadInput("--base-* flags give the foundation's motion: sweep no --amplitude or --f-base with them")
        from ..base_motion import MotionError

        try:
            first = RotorParams.preset(args.preset, **{k: v[0] for k, v in grid.items()})
            motion, motion_dt = cli_environment.check_sweep_motion(args, first)
        except (MotionError, ValueError) as e:
            raise BadInput(str(e)) from None
        discard = args.discard if args.discard == "auto" else float(args.discard)  # "auto": tones settle
    try:
        cases = build_cases(swept, fixed, False if motion else None)
        base = RotorParams.preset(args.preset).values()
        window = args.duration + (8.0 if discard == "auto" else discard)
        steps = sum(math.ceil(window / time_step_of(dict(base, **c["overrides"]))) for c in cases)
        if motion:  # the motion's own step (a PSD table's top), at the first case's parameters
            steps = len(cases) * math.ceil(window / motion_dt)
    except (ValueError, TypeError, KeyError) as e:
        raise BadInput(str(e)) from None
    confirm_cost(args, steps, f"this sweep ({len(cases)} cases)")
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
        print(json_text(res.rows() if status == EXIT_OK else dict(partial=True, rows=res.rows()), default=str))
    else:
        print(summary_text(res))
        if args.out:
            print(f"saved {args.out} (and {args.out[:-4]}.csv)" + (" (partial)" if status else ""))
    return status


def reproduce_command(args) -> int:
    from ..report import studies_report
    from ..studies.paper import run_studies, study_cases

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
        check_scheduler(args.scheduler)
    if args.pdf:
        check_pdf_printer()
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out: cannot create {args.out!r}: {e.strerror}") from None
    check_writable(args.out, "--out")
    studies = run_studies(
        quick=args.quick, workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress, only=only
    )
    paths = studies_report(studies, args.out)
    if args.pdf:
        from ..report.pdf import html_to_pdf

        paths["pdf"] = html_to_pdf(paths["html"], os.path.join(args.out, "report.pdf"))
    n = studies["meta"]["n_cases"]
    div = sum(1 for k, v in studies.items() if isinstance(v, list) for c in v if c.get("diverged"))
    print(
        f"{n} cases in {studies['meta']['wall_s']:.0f} s ({div} diverged, shown as such); "
        f"report: {paths['html']}, data: {paths['data']}" + (f", pdf: {paths['pdf']}" if "pdf" in paths else "")
    )
    return EXIT_OK
