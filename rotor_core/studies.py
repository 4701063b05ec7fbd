"""The paper's figures and table as named studies (MODEL-NOTES section 5), run in parallel.

Every time-domain case is run twice: with the paper's preset (skew ring, eq. 10) and with the passive
(equivalent viscous) ring, so that where the paper's ring diverges the report still has a bounded answer
beside it. ``quick=True`` shrinks every study (fewer cases, shorter windows, a faster run-up) for tests.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .analysis import (amplitude_spectrum, decimate_max, response_peaks,
                       result_combination_table, runup_envelope, spectral_peaks)
from .params import RotorParams
from .sweep import map_cases

RINGS = {"paper": "skew ring (paper, eq. 10)", "passive": "viscous ring (passive)"}
ORBIT_POINTS = 3000
SPECTRUM_POINTS = 1500


def run_trace_case(payload: dict) -> dict:
    """One steady-state case with what the report draws: orbit, waveform, spectrum, combination table."""
    from .simulate import Simulation
    t0 = time.perf_counter()
    out = dict(key=payload["key"], preset=payload["preset"], overrides=payload["overrides"])
    try:
        p = RotorParams.preset(payload["preset"], **payload["overrides"])
        r = Simulation(p).run(duration_s=payload["duration_s"], discard_s=payload.get("discard_s", "auto"),
                              max_discard_s=payload.get("max_discard_s", 8.0))
        x, y = r.orbit()
        out.update(status="diverged" if r.diverged else "ok", diverged=r.diverged, diverged_at_s=r.diverged_at_s,
                   reason=r.divergence_reason, settled=r.settled, settle_change=r.settle_change,
                   discard_s=r.discard_s, f_vc_hz=r.f_vc_hz, f_rot_hz=r.f_rot_hz, dt_s=r.dt_s)
        # a diverged run has no steady state: no amplitudes, spectra or tones are drawn from its growth
        if not r.diverged and len(x) >= 8 and np.all(np.isfinite(x)) and np.all(np.isfinite(y)):
            traces = payload.get("traces", True)      # curves for plots; scalar studies keep numbers only
            span = min(payload.get("orbit_s", 0.25), r.t[-1] - r.t[0])
            sel = r.t >= r.t[-1] - span
            k = max(1, int(sel.sum() // ORBIT_POINTS))
            out.update(pp_x_m=float(np.ptp(x)), pp_y_m=float(np.ptp(y)),
                       x_mean=float(np.mean(x)), y_mean=float(np.mean(y)))
            if traces:
                out.update(t=r.t[sel][::k], x=x[sel][::k], y=y[sel][::k])
            f_max = payload.get("f_max_hz", 1000.0)
            for name, sig in (("x", x), ("y", y)):
                f, a = amplitude_spectrum(r.t, sig)
                out[f"peaks_{name}"] = spectral_peaks(f, a)
                if traces:
                    out[f"spec_f_{name}"], out[f"spec_a_{name}"] = decimate_max(f, a, f_max, SPECTRUM_POINTS)
                if p.base_amplitude_m > 0:
                    out[f"base_line_{name}_m"] = float(a[np.argmin(np.abs(f - p.base_frequency_hz))])
            out["combination_table"] = [dict(row, diverged=False) for row in result_combination_table(r)]
        else:
            out.update(pp_x_m=math.nan, pp_y_m=math.nan, combination_table=[])
    except Exception as e:  # recorded; the study goes on
        out.update(status="failed", diverged=False, reason=f"{type(e).__name__}: {e}", combination_table=[],
                   pp_x_m=math.nan, pp_y_m=math.nan)
    out["wall_s"] = time.perf_counter() - t0
    return out


def run_runup(p: RotorParams, duration_s: float, record_every: int = 10, window_s: float = 0.05,
              progress=None) -> dict:
    """A speed ramp (p.angular_accel_rad_s2 from p.speed_rpm to p.final_speed_rpm): the single-amplitude
    envelope of the node's X and Y in windows of window_s against speed, its peaks, and the run's status.
    ``progress(fraction)`` is called after each simulated second."""
    from .simulate import Simulation
    t0 = time.perf_counter()
    sim = Simulation(p, record_every=record_every)
    ts, xs, ys = [], [], []
    for c in sim.stream(duration_s, chunk_s=1.0):
        ts.append(c.t); xs.append(c.values[:, 0]); ys.append(c.values[:, 1])
        if progress:
            progress(min(sim.t / duration_s, 1.0))
    t = np.concatenate(ts) if ts else np.zeros(0)
    rpm = sim.system.speed.omega(t) * 60 / (2 * np.pi)
    s_x, a_x = runup_envelope(t, np.concatenate(xs) if xs else t, rpm, window_s)
    s_y, a_y = runup_envelope(t, np.concatenate(ys) if ys else t, rpm, window_s)
    return dict(status="diverged" if sim.status else "ok", diverged=bool(sim.status), diverged_at_s=sim.failed_at_s,
                divergence_speed_rpm=float(sim.system.speed.omega(sim.failed_at_s) * 60 / (2 * np.pi))
                if sim.status else None,
                speed_rpm=s_y, amp_x_m=a_x, amp_y_m=a_y, peaks=response_peaks(s_y, a_y), n_steps=sim.step,
                dt_s=sim.dt, wall_s=time.perf_counter() - t0)


def run_runup_case(payload: dict) -> dict:
    """:func:`run_runup` for one study payload (picklable, for the worker pool)."""
    out = dict(key=payload["key"], preset=payload["preset"], overrides=payload["overrides"])
    p = RotorParams.preset(payload["preset"], **payload["overrides"])
    out.update(run_runup(p, payload["duration_s"], payload.get("record_every", 10), payload.get("window_s", 0.05)))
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
    cases["fig6"] = _both("300 rpm", dict(speed_rpm=300.0), duration_s=2.0 if not quick else 1.0,
                          discard_s=2.0 if not quick else 1.0, orbit_s=1.0, f_max_hz=120.0)
    f9 = [0, 10, 20, 40, 80, 100, 128, 224] if not quick else [0, 80, 100, 224]
    cases["fig9"] = [c for fb in f9 for c in _both(f"f_base {fb} Hz", dict(base_amplitude_m=A if fb else 0.0,
                                                                                 base_frequency_hz=float(fb)),
                                                    duration_s=dur)]
    cases["fig10"] = [c for lab, ratio in (("f_vc/3", 1 / 3), ("f_vc/2", 0.5), ("2 f_vc", 2.0), ("3 f_vc", 3.0))
                      for c in _both(lab, dict(base_amplitude_m=A, base_frequency_hz=f_vc * ratio),
                                     duration_s=dur, f_max_hz=1500.0)]
    f11 = list(np.linspace(10, 300, 30 if not quick else 5))
    amps = [2e-4, 4e-4, 8e-4] if not quick else [2e-4, 8e-4]
    cases["fig11"] = [c for a in amps for fb in f11
                      for c in _both(f"A {a:g} f {fb:.0f}", dict(base_amplitude_m=a, base_frequency_hz=float(fb)),
                                     duration_s=0.5 if not quick else 0.3, traces=False)]
    cases["fig11"] += _both("fixed foundation", dict(base_amplitude_m=0.0), duration_s=0.5 if not quick else 0.3,
                            traces=False)
    f12 = [10.0, 112.0, 224.0, 672.0] if not quick else [10.0, 224.0]
    cases["fig12_13"] = [c for fb in f12 for a in amps
                         for c in _both(f"f_base {fb:g} Hz A {a:g}", dict(base_amplitude_m=a, base_frequency_hz=fb),
                                        duration_s=dur, f_max_hz=1500.0)]
    f14 = [10.0, 40.0, 100.0, 112.0, 140.0, 224.0] if not quick else [10.0, 224.0]
    a14 = [1e-4, 2e-4, 4e-4, 6e-4, 8e-4] if not quick else [2e-4, 8e-4]
    cases["fig14"] = [c for fb in f14 for a in a14
                      for c in _both(f"f {fb:g} A {a:g}", dict(base_amplitude_m=a, base_frequency_hz=fb),
                                     duration_s=0.5 if not quick else 0.3, traces=False)]
    speeds = np.arange(600, 9001, 200) if not quick else np.array([900, 1500, 3000, 4500, 6000])
    cases["fig8"] = [c for s in speeds for c in _both(f"{s:.0f} rpm", dict(speed_rpm=float(s), unbalance_kgm=1e-5),
                                                      duration_s=0.5 if not quick else 0.3, traces=False)]
    ramp_s = 20.0 if not quick else 2.0
    alpha = 105.0 if not quick else 2 * math.pi * 20000 / 60 / ramp_s
    runup = dict(speed_rpm=0.0, angular_accel_rad_s2=alpha, final_speed_rpm=20000.0, unbalance_kgm=1e-5)
    cases["fig7"] = [dict(key="no ring", preset="paper", overrides=dict(runup, ring_model="none"),
                          duration_s=ramp_s, runner="runup")]
    for eta in (0.1, 0.2, 0.3, 0.4):
        cases["fig7"] += [dict(c, runner="runup") for c in _both(f"eta {eta}", dict(runup, loss_factor=eta),
                                                                 duration_s=ramp_s)]
    return _limit(cases, **settle_max)


def _runner(payload):
    return run_runup_case(payload) if payload.get("runner") == "runup" else run_trace_case(payload)


def modal_study(quick: bool = False) -> dict:
    from .modal import campbell_analysis, closed_clearance_modes, coupled_modes, linearise
    from .assembly import build_system
    out = {}
    for preset in RINGS:
        p = RotorParams.preset(preset)
        system = build_system(p)
        lin = linearise(system)
        m = coupled_modes(p, system=system, lin=lin)
        cc, k_b = closed_clearance_modes(p, system=system, lin=lin)
        camp = campbell_analysis(p, np.linspace(0, 20000, 11 if quick else 41), 8, system, lin)
        flexible = m.frequencies_hz[m.frequencies_hz > 1]
        out[preset] = dict(
            modes=m.to_dict(12), first_natural_hz=float(flexible[0]), closed_clearance=cc.to_dict(12),
            closed_clearance_k_n_m=k_b,
            closed_clearance_unstable=[dict(freq_hz=float(cc.frequencies_hz[i]), zeta=float(cc.damping_ratios[i]),
                                            whirl=cc.whirl[i]) for i in cc.unstable_modes()],
            campbell=camp, crossings_1x=camp["crossings_1x"], crossings_vc=camp["crossings_vc"],
            b_n=p.b_n_used, b_n_geometric=p.b_n_geometric, rayleigh=system.rayleigh)
    return out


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
            c["amplitude_ratio_y"] = c["pp_y_m"] / ref if ok and ref else math.nan
            c["transmissibility_y"] = c["pp_y_m"] / (2 * A) if ok else math.nan
            c["fixed_foundation_pp_y_m"] = ref


def run_studies(quick: bool = False, workers: int | None = None, scheduler: str | None = None,
                progress=None, only=None) -> dict:
    """Run every study; returns {study: [case results]} plus 'modes' and 'meta'."""
    t0 = time.perf_counter()
    cases = study_cases(quick)
    if only:
        cases = {k: v for k, v in cases.items() if k in only}
    flat = [(name, c) for name, lst in cases.items() for c in lst]
    # longest first (run-ups), so the two workers finish together
    order = sorted(range(len(flat)), key=lambda i: flat[i][1].get("runner") != "runup")
    results, backend = map_cases(_runner, [flat[i][1] for i in order], workers=workers, scheduler=scheduler,
                                 progress=progress, desc="studies")
    out = {name: [] for name in cases}
    for i, res in zip(order, results):
        out[flat[i][0]].append((i, res))
    out = {k: [r for _, r in sorted(v, key=lambda t: t[0])] for k, v in out.items()}
    _add_amplitude_ratios(out)
    out["modes"] = modal_study(quick)
    out["meta"] = dict(quick=quick, backend=backend, wall_s=time.perf_counter() - t0, n_cases=len(flat))
    return out
