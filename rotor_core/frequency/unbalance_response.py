"""The steady synchronous response to an unbalance, from the linearised equations (a Bode plot's data).

Linearised about static equilibrium (:func:`rotor_core.modal.linearise`: ball bearings by their tangent
averaged over a ball pass; speed-tabulated linear bearings at each speed's coefficients), an unbalance U [kg m]
at a shaft node, turning with the shaft, is ``U Omega^2 (cos, sin)``: in complex amplitudes
``Z(Omega) X = U Omega^2 (e_x - i e_y)``, ``Z = K + Omega N - Omega^2 M + i Omega (C + Omega G)``, with
``x(t) = Re(X_x e^{i Omega t})``. Each node's orbit is an ellipse; its semi-major axis is
``|X_x + i X_y| / 2 + |X_x - i X_y| / 2`` (forward plus backward circle), the amplitude a probe pair would read
at its worst angle.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg


def _systems(system, speeds_rpm, lin=None):
    """(speed, system, linearisation) per speed: one linearisation (``lin``, or made here), or one per speed where
    bearings are tabulated against speed (their coefficients change with it)."""
    from ..assembly import build_model_system
    from ..modal import _speed_tabulated, linearise

    if not _speed_tabulated(system):
        lin = lin or linearise(system)
        for rpm in speeds_rpm:
            yield rpm, system, lin
        return
    for rpm in speeds_rpm:
        s = build_model_system(system.model, coefficient_speed_rad_s=rpm * 2 * np.pi / 60)
        yield rpm, s, linearise(s)


def unbalance_response(system, speeds_rpm, node: int, amount_kgm: float, lin=None) -> dict:
    """The response at every shaft node to ``amount_kgm`` at shaft node ``node``, per speed [rpm]:
    ``{speeds_rpm, x, y (complex, speeds x nodes) [m], semi_major_m (speeds x nodes), node, amount_kgm}``
    (``lin``: the system's linearisation, where the caller has it)."""
    speeds = np.asarray(speeds_rpm, float)
    d = system.dofs
    xi, yi = d.shaft_indices("x"), d.shaft_indices("y")
    X = np.empty((len(speeds), len(xi)), complex)
    Y = np.empty_like(X)
    balls = _ball_bearings(system)
    rel = np.empty((len(speeds), len(balls), 2), complex)  # each ball bearing's shaft minus outer ring (x, y)
    for k, (rpm, s, at) in enumerate(_systems(system, speeds, lin)):
        w = rpm * 2 * np.pi / 60
        Z = at.stiffness_at(w) - w * w * at.mass + 1j * w * (at.damping + w * at.gyroscopic)
        F = np.zeros(s.n_dof, complex)
        F[s.dofs.shaft(node, "x")] = amount_kgm * w * w
        F[s.dofs.shaft(node, "y")] = -1j * amount_kgm * w * w
        sol = scipy.linalg.solve(Z, F, check_finite=False)
        X[k], Y[k] = sol[xi], sol[yi]
        for j, (_, _, rows) in enumerate(balls):
            rel[k, j] = system.selection[rows] @ sol
    semi = 0.5 * (np.abs(X + 1j * Y) + np.abs(X - 1j * Y))
    rx, ry = rel[..., 0], rel[..., 1]
    return dict(
        speeds_rpm=speeds,
        x=X,
        y=Y,
        semi_major_m=semi,
        node=int(node),
        amount_kgm=float(amount_kgm),
        # each ball bearing's relative orbit's semi-major axis (speeds x bearings) [m]: what its clearance holds
        bearing_semi_major_m=0.5 * (np.abs(rx + 1j * ry) + np.abs(rx - 1j * ry)),
        bearings=[dict(station=key, radial_clearance_m=c) for key, c, _ in balls],
    )


def _ball_bearings(system) -> list[tuple[str, float, slice]]:
    """(station, radial clearance [m], its rows of the selection) of each ball bearing in the system."""
    from ..elements import BallBearing

    keys = {n: k for k, n in system.stations}
    return [
        (str(keys.get(link.node, f"node {link.node}")), float(link.clearance_m), sl)
        for link, sl in zip(system.links.links, system.links.slices)
        if isinstance(link, BallBearing)
    ]


def antinode(modes, index: int, system) -> int:
    """The shaft node where mode ``index`` moves most (its largest translation)."""
    d = system.dofs
    v = modes.shapes[:, index]
    amp = np.abs(v[d.shaft_indices("x")]) ** 2 + np.abs(v[d.shaft_indices("y")]) ** 2
    return int(np.argmax(amp))


def critical_speeds(
    p,
    system,
    band_rpm: tuple[float, float],
    to_rpm: float,
    amount_kgm: float | None = None,
    grade_mm_s: float | None = None,
):
    """The 1X critical speeds up to ``to_rpm`` judged against the operating band (analysis.margins): each
    crossing of a forward or planar mode (a split critical of anisotropic bearings) with 1X (Campbell, 81
    speeds) is a critical speed (its margin is counted from it); its mode's antinode carries the unbalance
    (``amount_kgm``, default the standard 6350 W / N g mm), and the response there, refined round its peak
    nearest the crossing, gives the AF by the half-power method (two modes whose peaks merge share one hump:
    each row says which peak it read). Returns ``{criticals: [rows], unbalance_kgm, unbalance_rule, band_rpm}``;
    each row's ``clearance`` holds each ball bearing's largest relative p-p round the critical against 75 % of
    its diametral clearance (analysis.margins.clearance_check). ``grade_mm_s``: the unbalance is ISO
    21940-11's for that grade instead."""
    from ..analysis import campbell_crossings
    from ..analysis.margins import clearance_check, grade_unbalance_kgm, half_power, judge, standard_unbalance_kgm
    from ..modal import NON_VIBRATING, campbell, linearise, modes_at

    lo, hi = band_rpm
    rule = "given"
    if grade_mm_s is not None:  # ISO 21940-11's permissible residual unbalance for the grade
        rotor = system.elements[0]
        amount_kgm = grade_unbalance_kgm(grade_mm_s, rotor.mass_kg, hi)
        rule = (
            f"ISO 21940-11 grade G{grade_mm_s:g}: 9549 G m / n g mm, m = rotor mass {rotor.mass_kg:.4g} kg, "
            f"n = {hi:g} rpm"
        )
    elif amount_kgm is None:
        rotor = system.elements[0]
        amount_kgm = standard_unbalance_kgm(rotor.mass_kg, max(len(system.stations), 1), hi)
        rule = (
            f"6350 W / N g mm, W = rotor mass {rotor.mass_kg:.4g} kg over {len(system.stations)} bearings, "
            f"N = {hi:g} rpm"
        )
    lin = linearise(system)
    speeds = np.linspace(0.0, to_rpm, 81)
    camp = campbell(p, speeds, 12, system, lin)
    crossings = [
        c
        for c in campbell_crossings(camp.speeds_rpm, camp.frequencies_hz, 1.0, camp.whirl)
        # a rotating unbalance drives forward whirl, and a planar mode (anisotropic bearings or supports: the
        # split criticals) through its forward half; a backward mode it barely excites
        if c.get("whirl") in ("forward", "planar")
    ]
    rows = []
    for c in crossings:
        n0 = float(c["speed_rpm"])
        if n0 <= 0:
            continue
        m = modes_at(system, n0, lin)
        vib = [i for i, w in enumerate(m.whirl) if w not in NON_VIBRATING]
        if not vib:
            continue
        # the mode that meets 1X there (its frequency is the speed's): its whirl is the crossing's, from Campbell
        i = min(vib, key=lambda j: abs(m.frequencies_hz[j] - n0 / 60.0))
        node = antinode(m, i, system)
        coarse = np.linspace(0.6 * n0, 1.4 * n0, 161)
        r = unbalance_response(system, coarse, node, amount_kgm, lin)
        first = half_power(coarse, r["semi_major_m"][:, node], near_rpm=n0)
        width = (first["n2_rpm"] - first["n1_rpm"]) if first["amplification_factor"] else 0.1 * n0
        centre = first["peak_rpm"]
        fine = np.linspace(max(centre - 2 * width, 1.0), centre + 2 * width, 241)
        rf = unbalance_response(system, fine, node, amount_kgm, lin)
        hp = half_power(fine, rf["semi_major_m"][:, node], near_rpm=centre)
        # each ball bearing's largest relative p-p over both sweeps round this critical, against its clearance
        worst = np.maximum(r["bearing_semi_major_m"].max(axis=0), rf["bearing_semi_major_m"].max(axis=0))
        clearances = [
            dict(station=b["station"], **clearance_check(2.0 * float(w), b["radial_clearance_m"]))
            for b, w in zip(r["bearings"], worst)
        ]
        if hp["amplification_factor"] is None:  # the fine window cut a half-power point: the coarse sweep's
            hp = dict(first, peak_rpm=hp["peak_rpm"], peak_m=hp["peak_m"])
        method = "half-power"
        if not first["interior"]:  # no peak of its own near the critical: the unbalance barely excites it
            hp = dict(first, peak_rpm=None, peak_m=None, n1_rpm=None, n2_rpm=None, amplification_factor=None)
            method = "1 / (2 zeta) of the mode (no response peak of its own within 0.6-1.4 x the critical)"
        elif hp["amplification_factor"] is None:  # merged with a neighbour's peak
            method = "1 / (2 zeta) of the mode (no half-power point before the next peak)"
        if hp["amplification_factor"] is None:  # the mode's own damping
            zeta = float(m.damping_ratios[i])
            hp["amplification_factor"] = 1.0 / (2.0 * zeta) if zeta > 0 else None
        row = judge(
            dict(
                speed_rpm=n0,
                response_peak_rpm=hp["peak_rpm"],
                response_peak_m=hp["peak_m"],
                n1_rpm=hp["n1_rpm"],
                n2_rpm=hp["n2_rpm"],
                amplification_factor=hp["amplification_factor"],
                af_method=method,
                mode_hz=float(m.frequencies_hz[i]),
                damping_ratio=float(m.damping_ratios[i]),
                whirl=c["whirl"],
                node=node,
            ),
            band_rpm,
        )
        row["clearance"] = clearances
        row["clearance_passes"] = all(c["passes"] for c in clearances)
        rows.append(row)
    rows.sort(key=lambda q: q["speed_rpm"])
    return dict(criticals=rows, unbalance_kgm=float(amount_kgm), unbalance_rule=rule, band_rpm=list(band_rpm))
