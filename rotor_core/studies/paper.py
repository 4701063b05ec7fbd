"""The paper's figures and table as named studies (MODEL-NOTES section 5), run in parallel.

Every time-domain case is run twice: with the paper's preset (skew ring, eq. 10) and with the causal, passive
hysteretic ring, so that where the paper's ring diverges the report still has a bounded answer beside it. The
``stability`` study maps where the paper's own model stays bounded: f_base against the Rayleigh ratio.
``quick=True`` shrinks every study (fewer cases, shorter windows, a faster run-up) for tests.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from ..analysis import amplitude_ratio, every_kth, peak_preserving, steady_state, transmissibility
from ..cases import map_cases
from ..interrupts import reraise_interrupt
from ..params import RotorParams, assumption_text

RINGS = {"paper": "skew ring (paper, eq. 10)", "passive": "hysteretic ring (causal, passive)"}  # preset -> what
STABILITY_XI = (0.005, 0.01, 0.02, 0.03, 0.05)  # Rayleigh ratios of the stability map (xi1 = xi2)
ORBIT_POINTS = 3000
SPECTRUM_POINTS = 1500


def run_trace_case(payload: dict) -> dict:
    """One steady-state case with what the report draws: orbit, waveform, spectrum, combination table."""
    from ..simulate import Simulation
    from ..threads import single_blas_thread

    single_blas_thread()
    t0 = time.perf_counter()
    out = dict(key=payload["key"], preset=payload["preset"], overrides=payload["overrides"])
    try:
        p = RotorParams.preset(payload["preset"], **payload["overrides"])
        nodes = dict.fromkeys([p.middle_node, 0, p.n_elements])  # midspan and both bearing nodes
        motion = None
        if payload.get("motion"):  # a foundation motion on top of the case's sine (rotor_core.environment)
            from ..environment import study_motion

            motion = study_motion(payload["motion"], p, payload["duration_s"], "frequency response", steady=True)
        r = Simulation(p, record=[f"shaft[{j}].{c}" for j in nodes for c in "xy"], base_motion=motion).run(
            duration_s=payload["duration_s"],
            discard_s=payload.get("discard_s", "auto"),
            max_discard_s=payload.get("max_discard_s", 8.0),
        )
        st = steady_state(r, n_peaks=16)
        out.update(
            status=st.status,
            diverged=st.diverged,
            diverged_at_s=st.diverged_at_s,
            reason=st.divergence_reason,
            settled=st.settled,
            settle_change=math.inf if st.settle_change is None else st.settle_change,
            discard_s=st.discard_s,
            f_vc_hz=st.f_vc_hz,
            f_rot_hz=st.f_rot_hz,
            dt_s=st.dt_s,
            ring_model=st.ring_model,
            rayleigh_xi=(p.rayleigh_xi1, p.rayleigh_xi2),
            assumptions=assumption_text(p),
            growth_rate_1_s=st.growth_rate_1_s,
            growth_frequency_hz=st.growth_frequency_hz,
            b_n=st.b_n,
            pp_x_m=_nan(st.pp_x_m),
            pp_y_m=_nan(st.pp_y_m),
            combination_table=st.combination_table,
            peaks_x=[dict(freq_hz=pk["freq_hz"], amplitude=pk["amplitude_m"]) for pk in st.peaks_x],
            peaks_y=[dict(freq_hz=pk["freq_hz"], amplitude=pk["amplitude_m"]) for pk in st.peaks_y],
            bearings=[dict(b, peaks_x=b["peaks_x"][:3], peaks_y=b["peaks_y"][:3]) for b in st.bearings],
        )
        # a diverged run has no steady state: no amplitudes, spectra or tones are drawn from its growth
        if st.spectrum is not None:
            x, y = r.orbit()
            out.update(x_mean=float(np.mean(x)), y_mean=float(np.mean(y)))
            for axis in "xy":
                line = getattr(st, f"base_line_{axis}_m")
                if line is not None:
                    out[f"base_line_{axis}_m"] = line
            if payload.get("traces", True):  # curves for plots; scalar studies keep numbers only
                span = min(payload.get("orbit_s", 0.25), r.t[-1] - r.t[0])
                sel = r.t >= r.t[-1] - span
                out["t"], out["x"], out["y"] = every_kth(ORBIT_POINTS, r.t[sel], x[sel], y[sel])
                f_max = payload.get("f_max_hz", 1000.0)
                spec = st.spectrum
                out["spec_f_x"], out["spec_a_x"] = peak_preserving(spec.f_hz, spec.a_x_m, f_max, SPECTRUM_POINTS)
                out["spec_f_y"], out["spec_a_y"] = peak_preserving(spec.f_hz, spec.a_y_m, f_max, SPECTRUM_POINTS)
        if payload.get("harmonic_balance"):
            out.update(_hb_orbit(p, out.get("t")))
    except Exception as e:  # recorded; the study goes on
        reraise_interrupt(e)  # Ctrl-C is not a failed case
        out.update(
            status="failed",
            diverged=False,
            reason=f"{type(e).__name__}: {e}",
            combination_table=[],
            pp_x_m=math.nan,
            pp_y_m=math.nan,
        )
    out["wall_s"] = time.perf_counter() - t0
    return out


def _hb_orbit(p: RotorParams, t) -> dict:
    """The harmonic-balance steady state at the case's operating point (default orders), its midspan orbit at
    the time simulation's own orbit instants ``t`` (both start with every torus angle at 0, so a settled run
    lies on it), else over a quarter second, and its p-p and Hill's-method stability."""
    from ..frequency import HarmonicBalance, hill_stability
    from ..frequency.continuation import solve_from_rest

    hb = HarmonicBalance(p)
    sol = solve_from_rest(hb, hb.linear_parts())
    out = dict(hb_converged=bool(sol.converged), hb_orders=hb.orders)
    if not sol.converged:
        return out
    t = np.asarray(t) if t is not None and len(t) else np.linspace(0.0, 0.25, ORBIT_POINTS)
    j = p.middle_node
    xy = sol.signals([f"shaft[{j}].x", f"shaft[{j}].y"], t)
    st = hill_stability(sol)
    pp = sol.pp()
    out.update(
        hb_x=xy[:, 0],
        hb_y=xy[:, 1],
        hb_pp_x_m=pp[0],
        hb_pp_y_m=pp[1],
        hb_stable=bool(st["stable"]),
        hb_growth_rate_1_s=float(st["growth_rate_1_s"]),
    )
    return out


def _nan(v) -> float:
    return math.nan if v is None else float(v)


def run_runup_case(payload: dict) -> dict:
    """:func:`~rotor_core.simulate.run_up` for one study payload (picklable, for the worker pool)."""
    from ..simulate import run_up
    from ..threads import single_blas_thread

    single_blas_thread()
    out = dict(key=payload["key"], preset=payload["preset"], overrides=payload["overrides"])
    p = RotorParams.preset(payload["preset"], **payload["overrides"])
    res = run_up(p, payload["duration_s"], payload.get("record_every", 10), payload.get("window_s", 0.05))
    out.update(
        res.to_dict(),
        speed_rpm=res.speed_rpm,
        amp_x_m=res.amp_x_m,
        amp_y_m=res.amp_y_m,
        ring_model=p.ring_model,
        rayleigh_xi=(p.rayleigh_xi1, p.rayleigh_xi2),
        assumptions=assumption_text(p),
    )
    return out


def _both(key, overrides, **kw):
    return [dict(key=key, preset=pr, overrides=dict(overrides), **kw) for pr in RINGS]


def _limit(cases: dict, **kw) -> dict:
    return {name: [dict(c, **kw) if c.get("runner") != "runup" else c for c in lst] for name, lst in cases.items()}


def study_cases(quick: bool = False) -> dict:
    """Payloads per study: {study: [payload, ...]} (runner chosen by the 'runner' field)."""
    dur = 0.3 if quick else 1.0
    A = 2e-4
    settle_max = dict(max_discard_s=1.5 if quick else 8.0)
    f_vc = RotorParams.preset("paper").f_vc_hz
    cases = {}
    cases["fig6"] = _both(
        "300 rpm",
        dict(speed_rpm=300.0),
        duration_s=2.0 if not quick else 1.0,
        discard_s=2.0 if not quick else 1.0,
        orbit_s=1.0,
        f_max_hz=120.0,
    )
    f9 = [0, 10, 20, 40, 80, 100, 128, 224] if not quick else [0, 80, 100, 224]
    cases["fig9"] = [
        c
        for fb in f9
        for c in _both(
            f"f_base {fb} Hz", dict(base_amplitude_m=A if fb else 0.0, base_frequency_hz=float(fb)), duration_s=dur
        )
    ]
    cases["fig10"] = [
        c
        for lab, ratio in (("f_vc/3", 1 / 3), ("f_vc/2", 0.5), ("2 f_vc", 2.0), ("3 f_vc", 3.0))
        for c in _both(lab, dict(base_amplitude_m=A, base_frequency_hz=f_vc * ratio), duration_s=dur, f_max_hz=1500.0)
    ]
    f11 = list(np.linspace(10, 300, 30 if not quick else 5))
    amps = [2e-4, 4e-4, 8e-4] if not quick else [2e-4, 8e-4]
    cases["fig11"] = [
        c
        for a in amps
        for fb in f11
        for c in _both(
            f"A {a:g} f {fb:.0f}",
            dict(base_amplitude_m=a, base_frequency_hz=float(fb)),
            duration_s=0.5 if not quick else 0.3,
            traces=False,
        )
    ]
    cases["fig11"] += _both(
        "fixed foundation", dict(base_amplitude_m=0.0), duration_s=0.5 if not quick else 0.3, traces=False
    )
    f12 = [10.0, 112.0, 224.0, 672.0] if not quick else [10.0, 224.0]
    cases["fig12_13"] = [
        c
        for fb in f12
        for a in amps
        for c in _both(
            f"f_base {fb:g} Hz A {a:g}",
            dict(base_amplitude_m=a, base_frequency_hz=fb),
            duration_s=dur,
            f_max_hz=1500.0,
            harmonic_balance=True,  # Fig. 13's orbits by both methods
        )
    ]
    f14 = [10.0, 40.0, 100.0, 112.0, 140.0, 224.0] if not quick else [10.0, 224.0]
    a14 = [1e-4, 2e-4, 4e-4, 6e-4, 8e-4] if not quick else [2e-4, 8e-4]
    cases["fig14"] = [
        c
        for fb in f14
        for a in a14
        for c in _both(
            f"f {fb:g} A {a:g}",
            dict(base_amplitude_m=a, base_frequency_hz=fb),
            duration_s=0.5 if not quick else 0.3,
            traces=False,
        )
    ]
    speeds = np.arange(600, 9001, 200) if not quick else np.array([900, 1500, 3000, 4500, 6000])
    cases["fig8"] = [
        c
        for s in speeds
        for c in _both(
            f"{s:.0f} rpm",
            dict(speed_rpm=float(s), unbalance_kgm=1e-5),
            duration_s=0.5 if not quick else 0.3,
            traces=False,
        )
    ]
    f_map = list(np.arange(10.0, 301.0, 20.0)) if not quick else [40.0, 80.0, 200.0]
    xi_map = STABILITY_XI if not quick else (0.01, 0.03)
    cases["stability"] = [
        dict(
            key=f"xi {xi:g} f {fb:g}",
            preset="paper",
            overrides=dict(base_amplitude_m=A, base_frequency_hz=float(fb), rayleigh_xi1=xi, rayleigh_xi2=xi),
            duration_s=0.5 if not quick else 0.3,
            traces=False,
        )
        for xi in xi_map
        for fb in f_map
    ]
    # which of the paper's orbits are periodic, quasi-periodic or chaotic (it calls Fig. 9e-g "chaotic" by eye):
    # Fig. 9b-h and Fig. 10 with each ring, classified by the stated Poincare test
    panels = (
        [(f"Fig. 9{'bcdefgh'[i]}", float(fb)) for i, fb in enumerate(f9[1:])]
        if not quick
        else [
            ("Fig. 9f", 100.0),
            ("Fig. 9h", 224.0),
        ]
    )
    if not quick:
        panels += [(f"Fig. 10 ({lab})", f_vc * r) for lab, r in (("f_vc/3", 1 / 3), ("f_vc/2", 0.5), ("2 f_vc", 2.0))]
    cases["chaos"] = [
        dict(c, runner="poincare", panel=panel)
        for panel, fb in panels
        for c in _both(panel, dict(base_amplitude_m=A, base_frequency_hz=fb), duration_s=dur)
    ]
    # the same curves by harmonic balance, drawn under the time simulations' points (Figs. 11 and 14)
    hb_n = 60 if not quick else 12
    cases["frc"] = [
        dict(
            key=f"fig11 A {a:g}",
            preset=pr,
            overrides=dict(base_amplitude_m=a, base_frequency_hz=10.0),
            runner="frc",
            figure="fig11",
            group=a,
            parameter="f_base",
            start=10.0,
            stop=300.0,
            n=hb_n,
        )
        for pr in RINGS
        for a in amps
    ] + [
        dict(
            key=f"fig14 f {fb:g}",
            preset=pr,
            overrides=dict(base_amplitude_m=a14[0], base_frequency_hz=fb),
            runner="frc",
            figure="fig14",
            group=fb,
            parameter="amplitude",
            start=a14[0],
            stop=a14[-1],
            n=10 if not quick else 3,
        )
        for pr in RINGS
        for fb in f14
    ]
    ramp_s = 20.0 if not quick else 2.0
    alpha = 105.0 if not quick else 2 * math.pi * 20000 / 60 / ramp_s
    runup = dict(speed_rpm=0.0, angular_accel_rad_s2=alpha, final_speed_rpm=20000.0, unbalance_kgm=1e-5)
    cases["fig7"] = [
        dict(key="no ring", preset="paper", overrides=dict(runup, ring_model="none"), duration_s=ramp_s, runner="runup")
    ]
    for eta in (0.1, 0.2, 0.3, 0.4):
        cases["fig7"] += [
            dict(c, runner="runup") for c in _both(f"eta {eta}", dict(runup, loss_factor=eta), duration_s=ramp_s)
        ]
    return _limit(cases, **settle_max)


def run_chaos_case(payload: dict) -> dict:
    """:func:`~rotor_core.bifurcation.run_poincare_case` for one study payload: the run's kind by the Poincare
    test, with the case's key, panel and preset."""
    from ..bifurcation import run_poincare_case

    p = RotorParams.preset(payload["preset"], **payload["overrides"])
    out = run_poincare_case(
        dict(values=p.values(), duration_s=payload["duration_s"], max_discard_s=payload.get("max_discard_s", 8.0))
    )
    out.pop("poincare_x_m", None)  # the report states the kind; the samples stay out of report_data.json
    out.pop("poincare_y_m", None)
    return dict(
        out,
        key=payload["key"],
        panel=payload.get("panel"),
        preset=payload["preset"],
        overrides=payload["overrides"],
        ring_model=p.ring_model,
        assumptions=assumption_text(p),
    )


def run_frc_case(payload: dict) -> dict:
    """One harmonic-balance curve (the :mod:`.frc` study: natural continuation, the default lattice orders) with
    each point's stability (the study's default: the monodromy's verdict where the orbit is periodic, Hill's
    method elsewhere), for the report's overlay."""
    from ..threads import single_blas_thread
    from .engine import run_to_end, study_spec
    from .frc import PARAMETERS, row_key

    single_blas_thread()
    t0 = time.perf_counter()
    p = RotorParams.preset(payload["preset"], **payload["overrides"])
    out = {k: payload[k] for k in ("key", "preset", "overrides", "figure", "group", "parameter")}
    variable = {v: k for k, v in PARAMETERS.items()}[payload["parameter"]]
    key = row_key(variable)
    result = run_to_end(p, study_spec("frc", payload["start"], payload["stop"], payload["n"], variable=variable))
    orders = ", ".join(f"{k} {v}" for k, v in result["meta"]["harmonics"]["orders"].items())
    out.update(
        ring_model=p.ring_model,
        assumptions=assumption_text(p),
        method=f"harmonic balance (orders {orders}); stability: {result['meta']['stability']}",
    )
    rows = []
    for r in result["rows"]:  # the report's names: the swept value, and the y-axis quantities
        r = dict(r, value=r.pop(key))
        r["transmissibility_y"], r["amplitude_ratio_y"] = r.pop("transmissibility"), r.pop("amplitude_ratio")
        rows.append(r)
    jumps = [f["value"] for f in result["meta"]["jumps"]]
    out.update(rows=rows, jumps=jumps, wall_s=time.perf_counter() - t0)
    return out


def _runner(payload):
    runner = payload.get("runner")
    if runner == "frc":
        return run_frc_case(payload)
    if runner == "runup":
        return run_runup_case(payload)
    if runner == "poincare":
        return run_chaos_case(payload)
    return run_trace_case(payload)


def modal_study(quick: bool = False) -> dict:
    """Modes, closed-clearance stability and the Campbell diagram of each preset the studies run."""
    from ..assembly import build_system
    from ..modal import campbell_analysis, linearise, modal_summary

    out = {}
    for preset, overrides in ((name, {}) for name in RINGS):
        p = RotorParams.preset(preset, **overrides)
        out[preset] = _modal_entry(p, quick, build_system, linearise, modal_summary, campbell_analysis)
    out["no ring"] = _modal_entry(
        RotorParams.preset("paper", ring_model="none"), quick, build_system, linearise, modal_summary, campbell_analysis
    )
    return out


def stability_prediction(xis: list[float]) -> dict:
    """The paper's model linearised with the clearance closed, per Rayleigh ratio: its growing modes
    (frequency, whirl, growth rate) and the critical ratio above which none grows."""
    from ..modal import critical_rayleigh_xi, modal_summary

    rows = []
    for xi in xis:
        s = modal_summary(RotorParams.preset("paper", rayleigh_xi1=xi, rayleigh_xi2=xi))
        rows.append(dict(rayleigh_xi=xi, unstable=s.closed_clearance_unstable))
    return dict(rows=rows, critical_rayleigh_xi=critical_rayleigh_xi(RotorParams.preset("paper")))


def _modal_entry(p: RotorParams, quick, build_system, linearise, modal_summary, campbell_analysis) -> dict:
    system = build_system(p)
    lin = linearise(system)
    summary = modal_summary(p, system, lin.static)
    camp = campbell_analysis(p, np.linspace(0, 20000, 11 if quick else 41), 8, system, lin)
    rotor_kg = system.shaft.mass_kg + 2 * p.inner_ring_mass_kg
    f_rigid = np.sqrt(2 * p.ring_stiffness / rotor_kg) / (2 * np.pi)
    f_bend = summary.rayleigh["f1_hz"]
    return dict(
        summary=summary.to_dict(12),
        campbell=camp.to_dict(),
        rotor_mass_kg=rotor_kg,
        two_spring_estimate_hz=float(1 / np.sqrt(1 / f_rigid**2 + 1 / f_bend**2)),
    )


def _add_amplitude_ratios(out: dict) -> None:
    """amplitude_ratio_y (p-p with base excitation / p-p on a fixed foundation, same preset and speed) and
    transmissibility_y (p-p / 2A) on every base-excitation case at 4200 rpm."""
    refs = {}
    for c in out.get("fig11", []) + out.get("fig9", []):
        if c["overrides"].get("base_amplitude_m", 0) == 0 and c.get("status") == "ok":
            refs.setdefault(c["preset"], c["pp_y_m"])
    for name in ("fig9", "fig10", "fig11", "fig12_13", "fig14"):
        for c in out.get(name, []):
            A = c["overrides"].get("base_amplitude_m", 0.0)
            ok = c.get("status") == "ok" and A > 0
            ref = refs.get(c["preset"])
            c["amplitude_ratio_y"] = amplitude_ratio(c["pp_y_m"], ref) if ok and ref else math.nan
            c["transmissibility_y"] = transmissibility(c["pp_y_m"], A) if ok else math.nan
            c["fixed_foundation_pp_y_m"] = ref


def run_studies(
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | Callable | None = None,
    only: list[str] | None = None,
) -> dict:
    """Run every study; returns {study: [case results]} plus 'modes' and 'meta'."""
    t0 = time.perf_counter()
    cases = study_cases(quick)
    if only:
        cases = {k: v for k, v in cases.items() if k in only}
    flat = [(name, c) for name, lst in cases.items() for c in lst]
    # longest first (run-ups), so the two workers finish together
    order = sorted(range(len(flat)), key=lambda i: flat[i][1].get("runner") != "runup")
    results, backend = map_cases(
        _runner, [flat[i][1] for i in order], workers=workers, scheduler=scheduler, progress=progress, desc="studies"
    )
    out = {name: [] for name in cases}
    for i, res in zip(order, results):
        out[flat[i][0]].append((i, res))
    out = {k: [r for _, r in sorted(v, key=lambda t: t[0])] for k, v in out.items()}
    _add_amplitude_ratios(out)
    out["modes"] = modal_study(quick)
    if "stability" in out:
        out["stability_prediction"] = stability_prediction(sorted({c["rayleigh_xi"][0] for c in out["stability"]}))
    out["meta"] = dict(
        quick=quick,
        backend=backend,
        wall_s=time.perf_counter() - t0,
        n_cases=len(flat),
        presets={name: RotorParams.preset(name).values() for name in RINGS},
    )
    return out
