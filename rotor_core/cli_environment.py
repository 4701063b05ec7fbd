"""``simulate`` with a foundation environment (``--base-tones``, ``--base-motion``, ``--base-psd``,
``--base-shock``): parse and check the flags, build the motion, run, print. The physics is in
:mod:`rotor_core.base_motion` and :mod:`rotor_core.environment`."""

from __future__ import annotations

import json

FLAGS = ("base_tones", "base_motion", "base_psd", "base_shock")


def add_flags(s) -> None:
    s.add_argument(
        "--base-tones",
        metavar="TONES",
        help="foundation tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],... (along --direction unless named); alone "
        "or on top of --base-psd",
    )
    s.add_argument(
        "--base-motion",
        metavar="FILE",
        help="a recorded foundation acceleration: CSV (header time_s,accel_y_g or accel_x_m_s2,...) or NPZ",
    )
    s.add_argument(
        "--base-psd",
        metavar="FILE",
        help="random foundation motion from an acceleration PSD table (CSV: frequency_hz,psd_g2_hz)",
    )
    s.add_argument("--seed", type=int, default=1, help="random motion's seed (default 1)")
    s.add_argument(
        "--base-shock",
        metavar="SHAPE:PEAK_G:MS",
        help="a shock pulse: half-sine or haversine, peak acceleration [g], duration [ms], e.g. half-sine:20:11",
    )
    s.add_argument("--spectra", metavar="FILE", help="environment runs: save the spectra and H1 to FILE.json")


def wanted(args) -> bool:
    return any(getattr(args, f, None) for f in FLAGS)


def _motion_spec(args) -> dict:
    """The flags as a motion description (:func:`rotor_core.environment.motion_from_spec`)."""
    spec = {"tones": args.base_tones, "psd_path": args.base_psd, "record_path": args.base_motion}
    spec = {k: v for k, v in spec.items() if v}
    if args.base_shock:
        spec["shock"] = args.base_shock
    if args.base_psd:
        spec["seed"] = args.seed
    return spec


def run(args, p) -> int:
    from . import cli
    from .assembly import build_system
    from .base_motion import MotionError
    from .environment import motion_from_spec, record_names, run_environment, summarise
    from .simulate import Simulation

    if p.base_amplitude_m > 0:
        raise cli.BadInput(
            "--amplitude/--f-base give the single sine; the --base-* flags replace it: give one or the other"
        )
    cli._check_output(args.spectra, ".json", "--spectra")
    discard = 0.0 if args.discard == "auto" else cli._float_or_bad(args.discard, "--discard")
    if args.discard == "auto" and not args.base_shock and not args.base_motion:
        discard = 0.5  # a stated lead-in from rest (a record or a shock is analysed whole)
    try:
        motion, table = motion_from_spec(_motion_spec(args), p, args.duration, discard)
        if args.base_motion:
            lasts = motion.lasts_s()
            if args.duration + discard > lasts:
                args.duration = lasts - discard - 2 * motion.sampled.dt_s
                if args.duration <= 0:
                    raise MotionError(f"the record lasts {lasts:.6g} s, under the --discard of {discard:g} s")
    except (MotionError, ValueError) as e:
        raise cli.BadInput(str(e)) from None
    system = build_system(p)
    sim = Simulation(
        p,
        record=record_names(system, cli._parse_node(args.node, p)),
        node=cli._parse_node(args.node, p),
        system=system,
        base_motion=motion,
    )
    cli._confirm_cost(args, (args.duration + discard) / sim.dt, "this run")
    bar = cli._progress_bar(args, "simulate")
    try:
        result = run_environment(sim, args.duration, discard, progress=bar.update_to if bar else None)
    except MotionError as e:
        raise cli.BadInput(str(e)) from None
    finally:
        if bar:
            bar.close()
    out = summarise(result, sim, table)
    out["assumptions"] = cli.assumption_text(p)
    out["machine"] = cli.machine_text(p)
    if args.spectra:
        from .atomic import atomic_open

        with atomic_open(args.spectra, "w", encoding="utf-8") as fh:
            json.dump(out, fh)
        out["spectra_file"] = args.spectra
    if args.json:
        print(json.dumps(_compact(out)))
    else:
        print(_text(out, p))
    return cli.EXIT_DIVERGED if out["diverged"] else cli.EXIT_OK


def _compact(out: dict) -> dict:
    """The summary without its spectra's arrays (those go to --spectra FILE.json)."""
    if isinstance(out, dict):
        return {
            k: _compact(v) for k, v in out.items() if not (isinstance(v, dict) and "frequency_hz" in v and "value" in v)
        }
    if isinstance(out, list):
        return [_compact(v) for v in out]
    return out


def _text(out: dict, p) -> str:
    from .environment import motion_text, summary_text

    head = [
        f"{p.speed_rpm:g} rpm, {out['machine']}; foundation motion: {motion_text(out['base_motion'])}",
        f"assumptions: {out['assumptions']}",
    ]
    return "\n".join(head) + "\n" + summary_text(out)
