"""``simulate`` with a foundation environment (``--base-tones``, ``--base-motion``, ``--base-psd``,
``--base-shock``): the flags, the run they describe and what is printed; ``cli._environment_command`` calls
these. The physics is in :mod:`rotor_core.base_motion` and :mod:`rotor_core.environment`."""

from __future__ import annotations

import math

from .common import json_text

FLAGS = ("base_tones", "base_motion", "base_psd", "base_shock")


def add_flags(s, spectra: bool = True) -> None:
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
    if spectra:
        s.add_argument("--spectra", metavar="FILE", help="environment runs: save the spectra and H1 to FILE.json")
        s.add_argument(
            "--base-rate",
            metavar="P,Q[,R]",
            help="the base turning at a steady angular velocity about X and Y (pitch and yaw of a boom along the "
            "shaft) and optionally R about the shaft's own axis (roll) [rad/s], e.g. 0.5,0 (docs/base_motion.md, "
            "'A turning base')",
        )
        s.add_argument(
            "--base-rate-tones",
            metavar="TONES",
            help="angular-rate tones f_hz:amplitude_rad_s[:phase_deg[:x|y]],... of the base (about X unless named)",
        )
        s.add_argument(
            "--base-rate-record",
            metavar="FILE",
            help="a recorded angular rate of the base: CSV with time_s and rate_x_rad_s and/or rate_y_rad_s",
        )
        s.add_argument(
            "--base-pivot-m",
            type=float,
            default=0.0,
            metavar="Z",
            help="where on the shaft's axis the base turns about, z [m] in the model's coordinate (default 0)",
        )


def rotation_from(args, system):
    """The base rotation the flags give (None without --base-rate or --base-rate-tones), its facts with the
    size of the terms the first-order model leaves out against the system's first mode; RotationError (one line)."""
    from ..base_rotation import BaseRotation, RotationError, neglected_ratio, parse_rate_tones, read_rate_record

    rate, tones = getattr(args, "base_rate", None), getattr(args, "base_rate_tones", None)
    record_path = getattr(args, "base_rate_record", None)
    if not rate and not tones and not record_path:
        return None
    values = (0.0, 0.0)
    if rate:
        try:
            values = tuple(float(v) for v in rate[:200].split(","))
        except ValueError:
            raise RotationError(f"--base-rate: write P,Q[,R] in rad/s, got {rate[:40]!r}") from None
        if len(values) not in (2, 3):
            raise RotationError(f"--base-rate: write P,Q[,R] in rad/s (two or three numbers), got {rate[:40]!r}")
    rotation = BaseRotation(
        values[:2],
        parse_rate_tones(tones) if tones else (),
        float(args.base_pivot_m),
        roll_rad_s=values[2] if len(values) == 3 else 0.0,
        record=read_rate_record(record_path) if record_path else None,
    ).check()
    first_hz = float("nan")
    if system.n_dof <= 600:  # the first mode, for the neglected terms' size (a bigger model is not solved for it)
        from ..modal import NON_VIBRATING, modes_at

        m = modes_at(system, float(system.speed.omega0) * 60 / (2 * math.pi))
        vib = [f for f, w in zip(m.frequencies_hz, m.whirl) if w not in NON_VIBRATING]
        first_hz = min(vib) if vib else first_hz
    rotation.facts.update(neglected_ratio=neglected_ratio(rotation, first_hz), first_mode_hz=first_hz)
    return rotation


def wanted(args) -> bool:
    return any(getattr(args, f, None) for f in FLAGS)


def motion_spec(args) -> dict:
    """The flags as a motion description (:func:`rotor_core.environment.motion_from_spec`)."""
    spec = {"tones": args.base_tones, "psd_path": args.base_psd, "record_path": args.base_motion}
    spec = {k: v for k, v in spec.items() if v}
    if args.base_shock:
        spec["shock"] = args.base_shock
    if args.base_psd:
        spec["seed"] = args.seed
    return spec


def check_sweep_motion(args, p) -> tuple[dict, float]:
    """A sweep's motion description and its time step [s], made once for its first case's parameters (so a
    bad file or table is refused before any case runs); MotionError or ValueError (one line)."""
    from ..environment import motion_from_spec

    if args.discard == "auto":
        args.discard = str(lead_in_s(args))
    from ..base_motion import time_step_for

    spec = motion_spec(args)
    motion, _ = motion_from_spec(spec, p, args.duration, 0.0 if args.discard == "auto" else float(args.discard))
    dt = motion.sampled.dt_s if motion.sampled is not None else time_step_for(p, motion)
    return spec, dt


def lead_in_s(args) -> float | str:
    """The lead-in from rest [s]: ``--discard``, or by default 0.5 s for random motion, the whole record or
    shock analysed, and "auto" for tones alone (a sine run's settling: the knobs' sine given as a tone is the
    same run); the text of a --discard that is not a number is returned for the caller to refuse."""
    if args.discard != "auto":
        return args.discard
    if args.base_shock or args.base_motion:
        return 0.0
    return 0.5 if args.base_psd else "auto"


def prepare(args, p, discard: float):
    """(Simulation, PSD table or None, record length [s]) of the flags; MotionError or ValueError (one line)."""
    from ..assembly import build_system
    from ..environment import environment_simulation
    from ..params import RotorParams
    from .common import parse_node

    if p.base_amplitude_m > 0:
        given = any(getattr(args, k, None) is not None for k in ("base_amplitude_m", "base_frequency_hz"))
        if given or p.model == "paper":
            raise ValueError(
                "--amplitude/--f-base give the single sine; the --base-* flags replace it: give one or the other"
            )
        # the model file's [operating] sine is a default: the motion the flags give replaces it (the output's
        # foundation motion says which ran)
        p = RotorParams(**dict(p.values(), base_amplitude_m=0.0))
    system = build_system(p)
    rotation = rotation_from(args, system)
    return environment_simulation(
        p,
        motion_spec(args),
        args.duration,
        discard,
        parse_node(args.node, p),
        system=system,
        rotation=rotation,
        record_all=bool(getattr(args, "out", None)),  # --out saves every DOF, as a sine run's does
    )


def write_spectra(path: str, out: dict) -> None:
    from ..atomic import atomic_open

    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(json_text(out))


def printed(out: dict, p, as_json: bool) -> str:
    """What the command prints: the JSON without the spectra's arrays, or the text."""
    return json_text(compact(out)) if as_json else _text(out, p)


def compact(out: dict) -> dict:
    """The summary without its spectra's arrays (those go to --spectra FILE.json)."""
    if isinstance(out, dict):  # a block left empty without its arrays (the node's PSDs) goes too
        kept = {
            k: compact(v) for k, v in out.items() if not (isinstance(v, dict) and "frequency_hz" in v and "value" in v)
        }
        return {k: v for k, v in kept.items() if not (isinstance(v, dict) and v and all(x == {} for x in v.values()))}
    if isinstance(out, list):
        return [compact(v) for v in out]
    return out


def _text(out: dict, p) -> str:
    from ..environment import motion_text, summary_text

    head = [
        f"{p.speed_rpm:g} rpm, {out['machine']}; foundation motion: {motion_text(out['base_motion'])}",
        f"assumptions: {out['assumptions']}",
    ]
    return "\n".join(head) + "\n" + summary_text(out)
