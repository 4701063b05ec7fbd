"""The machine's own figures: ``statics`` (static equilibrium) and ``modes`` (modes and stability, of the
parameters or of a model file).
"""

from __future__ import annotations

import math
import sys

from .. import paper
from ..analysis.mode_shapes import vibrating_shapes
from ..model.resolve import speed_text
from ..params import ModelError, RotorParams
from .common import EXIT_OK, MAX_END_STIFFNESS, BadInput, check_output, json_text, params_from


def modes_command(args) -> int:
    from ..modal import modal_summary, shaft_modes

    p = params_from(args)
    if getattr(args, "shapes", 0) and not 1 <= args.shapes <= 50:
        raise BadInput(f"--shapes: {args.shapes} must be in 1..50")
    check_output(getattr(args, "report", None), ".html", "--report")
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
        if getattr(args, "report", None):
            raise BadInput("--report: the modes of the machine as a whole, not with --shaft-only")
        m = shaft_modes(p, args.end_stiffness)
        out = m.to_dict()
        out.update(model="shaft-only", end_stiffness_n_m=args.end_stiffness)
    else:
        from ..assembly import build_system
        from ..modal import critical_rayleigh_xi, linearise

        system = build_system(p)
        lin = linearise(system)
        summary = modal_summary(p, system, lin.static)
        m = summary.modes
        out = summary.to_dict()
        out["paper_first_natural_hz"] = paper.FIRST_NATURAL_HZ
        out["critical_rayleigh_xi"] = critical_rayleigh_xi(p, system, lin)
        shapes = vibrating_shapes(system, lin, m, args.shapes) if getattr(args, "shapes", 0) else []
        if shapes:
            out["shapes"] = shapes
        out.update(write_modes_report(args, p, system, lin, m, shapes))
    if args.json:
        print(json_text(out))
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
    if "report" in out:
        print(f"wrote report {out['report']}")
    return EXIT_OK


def write_modes_report(args, p, system, lin, m, shapes: list) -> dict:
    """``--report``: the modes and their shapes (the --shapes ones, or the first 6) as an offline report."""
    if not getattr(args, "report", None):
        return {}
    from ..report.html import modes_report

    modes_report(p, system, m, shapes or vibrating_shapes(system, lin, m, 6), args.report)
    return {"report": args.report}


def _print_modes(m) -> None:
    """The first 16 vibration modes, a line each: index, damped frequency, damping ratio, whirl; then the
    overdamped roots, rigid-body modes and relaxation poles (listed after them) as counts with their rates."""
    print(f"{'#':>3} {'f [Hz]':>10} {'zeta':>9}  whirl")
    from ..modal import NON_VIBRATING

    vib = [i for i, w in enumerate(m.whirl) if w not in NON_VIBRATING]
    for i in vib[:16]:
        print(f"{i:>3} {m.frequencies_hz[i]:10.2f} {m.damping_ratios[i]:9.4f}  {m.whirl[i]}")
    if len(vib) > 16:
        print(
            f"    ... {len(vib) - 16} more vibration modes up to {m.frequencies_hz[vib[-1]]:.1f} Hz (--json lists all)"
        )
    if not vib:
        print("    no vibration mode")
    for kind, what in (
        ("overdamped", "overdamped roots"),
        ("rigid", "rigid-body modes"),
        ("relaxation", "relaxation poles"),
    ):
        idx = [i for i, w in enumerate(m.whirl) if w == kind]
        if not idx:
            continue
        if kind == "rigid":
            print(f"{len(idx)} {what} (no strain energy: 0 Hz)")
            continue
        rates = sorted(-float(m.eigenvalues[i].real) for i in idx)
        shown = ", ".join(f"{r:.4g}" for r in rates[:6]) + (", ..." if len(rates) > 6 else "")
        print(f"{len(idx)} {what}, decay rates {shown} 1/s")


def ring_stiffnesses(p: RotorParams, system) -> list[dict | None]:
    """Per bearing station (in ``system.stations``' order) the stiffnesses its ring implies (static; storage and
    loss factor at the ring's reference frequency and at the running speed), None where it has no ring."""
    from ..elements.ring_laws import ring_stiffness

    rings = {e.side: e for e in system.elements if hasattr(e, "static_stiffness") and hasattr(e, "side")}
    out = []
    for key, _ in system.stations:
        ring = rings.get(key)
        out.append(None if ring is None else ring_stiffness(ring, [ring.reference_hz, p.f_rot_hz]))
    return out


def _print_ring_stiffnesses(names: list[str], stiffnesses: list[dict | None], p: RotorParams) -> None:
    from ..elements.ring_laws import ring_stiffness_text

    if not any(stiffnesses):
        return
    print(
        f"  rings (stiffness to a steady load; storage and loss at each ring's reference frequency and at the "
        f"running speed, {p.speed_rpm:g} rpm = {p.f_rot_hz:g} Hz"
        + (f", {speed_text(p)}" if speed_text(p) else "")
        + "):"
    )
    for name, st in zip(names, stiffnesses):
        if st is not None:
            print(f"    {name} {ring_stiffness_text(st)}")


def model_facts(p: RotorParams, system_or_result) -> dict:
    """What a result on a model names: the model (name, digest, source), its DOF count and its bearings."""
    from ..model.resolve import resolve_model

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


def stability_line(m, system) -> str:
    """'stable', or the growing modes with their rates and, where the model states rotating damping and a
    growing mode whirls forward slower than the shaft spins, that this is what feeds it (computed, per mode)."""
    if m.stable:
        return "stable"
    from ..model.resolve import rotating_damping_text

    spin_hz = m.speed_rpm / 60.0
    rotating = rotating_damping_text(system.model) if system.model is not None else ""
    parts = []
    for u in m.unstable():
        text = f"{u['freq_hz']:.2f} Hz {u['whirl']} grows at {u['growth_rate_1_s']:+.3g} 1/s"
        if rotating and u["whirl"] == "forward" and u["freq_hz"] < spin_hz:
            text += (
                f" (forward whirl slower than the {spin_hz:.2f} Hz spin: the {rotating} takes energy from the "
                "spin into it)"
            )
        parts.append(text)
    return "UNSTABLE: " + "; ".join(parts)


def _model_modes(p: RotorParams, args) -> int:
    """``modes --model``: the model's modes about its static equilibrium, and with the clearance closed where it
    has ball bearings."""
    from ..assembly import build_system
    from ..modal import closed_clearance_modes, critical_rayleigh_xi, linearise, modes_at, rayleigh_frequencies_hz

    system = build_system(p)
    lin = linearise(system)
    m = modes_at(system, p.speed_rpm, lin)
    out = m.to_dict()
    out.update(model_facts(p, system))
    from ..model.schema import implausible_values

    warnings = implausible_values(system.model) + list(m.warnings)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    if warnings:
        out["warnings"] = warnings
    out["rayleigh"] = dict(system.rayleigh)
    out["ring_stiffness"] = ring_stiffnesses(p, system)
    shapes = []
    if getattr(args, "shapes", 0):
        shapes = vibrating_shapes(system, lin, m, args.shapes)
        out["shapes"] = shapes
    cc = None
    if system.bearings:
        cc, k_b = closed_clearance_modes(p, system=system, lin=lin)
        out["closed_clearance"] = dict(cc.to_dict(), bearing_stiffness_n_m=k_b)
    try:
        at_hz = rayleigh_frequencies_hz(system.model)
        out["critical_rayleigh"] = dict(xi=critical_rayleigh_xi(p, system, lin), at_hz=list(at_hz))
    except ModelError as e:
        out["critical_rayleigh"] = dict(xi=None, at_hz=None, why=str(e))
    out.update(write_modes_report(args, p, system, lin, m, shapes))
    if args.json:
        print(json_text(out))
        return EXIT_OK
    facts = out["rotor_model"]
    print(
        f"modes of model {facts['name']!r} ({facts['digest']}, {facts['source']}) at {p.speed_rpm:g} rpm"
        + (f" ({speed_text(p)})" if speed_text(p) else "")
        + f", {system.n_dof} DOFs, {len(system.stations)} bearings"
    )
    _print_modes(m)
    print(stability_line(m, system))
    if shapes:
        from ..analysis.mode_shapes import shape_text

        for sh in shapes:
            print(f"  mode {sh['index']}: {sh['freq_hz']:.2f} Hz {sh['whirl']}, zeta {sh['damping_ratio']:.4f}")
            print(shape_text(sh))
    _print_ring_stiffnesses([b.name for b in system.model.bearings], out["ring_stiffness"], p)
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
    if "report" in out:
        print(f"wrote report {out['report']}")
    return EXIT_OK


def statics_command(args) -> int:
    from ..assembly import build_system
    from ..statics import static_equilibrium, static_report

    p = params_from(args)
    system = build_system(p)
    out = static_report(system, static_equilibrium(system))
    out.update(b_n=p.b_n_used, ring_model=p.ring_model, gravity_m_s2=p.gravity_m_s2)
    if p.model != "paper":
        out.update(model_facts(p, system))
        del out["ring_model"]
    out["ring_stiffness"] = ring_stiffnesses(p, system)
    if args.json:
        print(json_text(out))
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
    _print_ring_stiffnesses([b.name for b in system.model.bearings], out["ring_stiffness"], p)
    return EXIT_OK
