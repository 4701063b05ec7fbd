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


def _motion(args, p, duration_s: float, discard_s: float):
    from .base_motion import (
        G_M_S2,
        parse_tones,
        random_motion,
        read_psd,
        read_record,
        shock_motion,
        time_step_for,
        tones_motion,
    )

    direction = p.base_direction
    tones = parse_tones(args.base_tones, direction) if args.base_tones else ()
    exclusive = [f for f in ("base_motion", "base_psd", "base_shock") if getattr(args, f, None)]
    if len(exclusive) > 1:
        raise ValueError(f"give one of --base-motion, --base-psd, --base-shock (got {len(exclusive)})")
    if tones and exclusive and exclusive[0] != "base_psd":
        raise ValueError("--base-tones combine with --base-psd only (sine on random)")
    table = None
    if args.base_psd:
        table = read_psd(args.base_psd)
        # the step resolves the table's top (the paper's rule with it among the excitations)
        probe = tones_motion(tones)
        dt = min(time_step_for(p, probe), 1.0 / (p.steps_per_period * float(table.frequency_hz[-1])))
        if p.dt_s is not None:
            dt = p.dt_s
        return random_motion(table, duration_s, dt, args.seed, direction, tones), table
    if args.base_motion:
        return read_record(args.base_motion, p.time_step() if p.dt_s is None else p.dt_s, direction), None
    if args.base_shock:
        parts = args.base_shock.split(":")
        if len(parts) != 3:
            raise ValueError("--base-shock: write SHAPE:PEAK_G:MS, e.g. half-sine:20:11")
        try:
            peak_g, ms = float(parts[1]), float(parts[2])
        except ValueError:
            raise ValueError("--base-shock: the peak [g] and the duration [ms] must be numbers") from None
        pulse = ms * 1e-3
        probe = shock_motion(parts[0], peak_g * G_M_S2, pulse, pulse, pulse / 20, direction) if pulse > 0 else None
        dt = time_step_for(p, probe) if probe else p.time_step()
        return shock_motion(parts[0], peak_g * G_M_S2, pulse, discard_s + duration_s + 2 * dt, dt, direction), None
    return tones_motion(tones), None


def run(args, p) -> int:
    from . import cli
    from .assembly import build_system
    from .base_motion import MotionError
    from .environment import record_names, run_environment, summarise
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
        motion, table = _motion(args, p, args.duration, discard)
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
    m = out["base_motion"]
    lines = [f"{p.speed_rpm:g} rpm, {out['machine']}; foundation motion: {_motion_text(m)}"]
    lines.append(f"assumptions: {out['assumptions']}")
    if out["diverged"]:
        g = out["growth_rate_1_s"]
        mode = out["predicted_growth_mode"]
        lines.append(
            f"diverged at t = {out['diverged_at_s']:.4f} s (a bearing passed {out['divergence_bound_m'] * 1e6:.4g} um)"
            + (f"; growth {g:.1f} 1/s at {out['growth_frequency_hz']:.1f} Hz" if g is not None else "")
            + (
                f"; the linearised closed-clearance {mode['whirl']} mode at {mode['freq_hz']:.1f} Hz grows at "
                f"{mode['growth_rate_1_s']:.1f} 1/s"
                if mode
                else ""
            )
        )
        lines.append(out["explanation"])
        return "\n".join(lines)
    sp = out["spectra"]
    lines.append(
        f"analysed {out['duration_s']:.3g} s after {out['discard_s']:.3g} s of lead-in from rest; spectra: "
        f"{sp['method']}, {sp['resolution_hz']:.3g} Hz resolution, {sp['averages']} averages"
    )
    for axis, item in out["input"].items():
        text = (
            f"input {axis}: RMS {item['rms_accel_g']:.3g} g ({item['rms_accel_m_s2']:.3g} m/s^2), peak "
            f"{item['peak_accel_m_s2']:.3g} m/s^2, RMS displacement {item['rms_displacement_m'] * 1e6:.3g} um"
        )
        r = item.get("realised_vs_table")
        if r and r["integral_ratio"] is not None:
            text += (
                f"; realised PSD / table over {r['band_hz'][0]:.0f}-{r['band_hz'][1]:.0f} Hz: integral "
                f"{r['integral_ratio']:.3f}, mean line {r['mean_ratio']:.3f} +/- {r['ratio_std']:.2f}"
            )
        lines.append(text)
    for axis, item in out["midspan"].items():
        lines.append(
            f"node {out['node']} {axis}: RMS {item['rms_m'] * 1e6:.3g} um; relative to the foundation RMS "
            f"{item['rms_relative_to_base_m'] * 1e6:.3g} um, peak {item['peak_relative_to_base_m'] * 1e6:.3g} um"
        )
    for b in out["bearings"]:
        text = (
            f"bearing {b['station']}: relative RMS x {b['x']['rms_m'] * 1e6:.3g} um, y {b['y']['rms_m'] * 1e6:.3g} um"
        )
        if b.get("clearance_open_fraction") is not None:
            text += (
                f"; clearance open {100 * b['clearance_open_fraction']:.3g} % of the time, peak ball load "
                f"{b['peak_ball_load_n']:.4g} N"
            )
        lines.append(text)
    for axis, h in out["transfer"].items():
        if h["peak_magnitude"] is not None:
            lines.append(
                f"H1 foundation {axis} -> node {out['node']} {axis}: peak |H| {h['peak_magnitude']:.3g} at "
                f"{h['peak_frequency_hz']:.1f} Hz (lines with coherence >= 0.5 in the input's band), mean coherence "
                f"{h['mean_coherence']:.2f}"
            )
    if "shock" in out:
        sh = out["shock"]
        lines.append(
            f"shock: peak node {out['node']} displacement relative to the foundation "
            f"{sh['peak_midspan_relative_m'] * 1e6:.3g} um; "
            + ("a bearing lost contact" if sh["any_bearing_lost_contact"] else "no bearing lost contact")
        )
    lines.append(
        f"{out['samples']} samples at {out['time_step_s'] * 1e6:.3g} us steps; solver {out['solver_wall_s']:.2f} s"
    )
    return "\n".join(lines)


def _motion_text(m: dict) -> str:
    tones = ", ".join(f"{t['frequency_hz']:g} Hz {t['amplitude_m']:.3g} m along {t['direction']}" for t in m["tones"])
    if m["kind"] == "tones":
        return "tones " + tones
    if m["kind"] == "random":
        return (
            f"random from {m['psd_source']} ({m['psd_table_rms_m_s2'] / 9.80665:.3g} g RMS by the table), seed "
            f"{m['seed']}, record {m['record_length_s']:g} s along {m['axes']}"
            + (f", plus tones {tones}" if tones else "")
        )
    if m["kind"] == "record":
        return f"record {m['source']} (sha256 {m['source_sha256']}), {m['resampling']}; drift: {m['drift_removal']}"
    return f"{m['shape']} shock, {m['peak_m_s2'] / 9.80665:.3g} g for {m['pulse_s'] * 1e3:.3g} ms along {m['axes']}"
