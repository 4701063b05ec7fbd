"""A time run in a foundation environment (tones, a record, random motion, a shock) and what it measures.

:func:`run_environment` integrates the coupled model from static equilibrium with the foundation's motion
(:mod:`rotor_core.base_motion`) on every support, records the midspan node and every link's coordinates at
every step, and :func:`summarise` reduces the record to what an engineer signs: the input's realised
spectrum (against its table for random motion), response spectra, RMS and peaks at midspan and each bearing,
the H1 transfer estimate from the foundation to midspan with its coherence, and each ball bearing's contact
(clearance-open fraction, peak ball load); for a shock, the input's shock response spectrum, the peak response
and whether any bearing lost contact. Analysis starts after ``discard_s`` of lead-in from rest.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .analysis import environment as env
from .base_motion import G_M_S2, BaseMotion, MotionError, PsdTable, shock_response_spectrum
from .elements import BallBearing
from .simulate import Simulation

MAX_RECORDED_VALUES = 60_000_000  # samples x recorded DOFs kept in memory (480 MB of float64)


@dataclass
class EnvironmentRun:
    """What :func:`run_environment` recorded after the lead-in: times [s], the foundation's displacement and
    acceleration (n, 2), the midspan node's (x, y) and the link coordinates (n, links) [m]."""

    t: np.ndarray
    base_displacement: np.ndarray
    base_acceleration: np.ndarray
    midspan: np.ndarray
    link_coordinates: np.ndarray
    dt_s: float
    discard_s: float
    status: str
    diverged_at_s: float | None
    wall_s: float
    n_steps: int
    node: int

    def after_lead_in(self) -> EnvironmentRun:
        """The record from ``discard_s`` on (what the spectra and statistics are taken over)."""
        keep = self.t > self.discard_s + 0.5 * self.dt_s
        return EnvironmentRun(
            self.t[keep],
            self.base_displacement[keep],
            self.base_acceleration[keep],
            self.midspan[keep],
            self.link_coordinates[keep],
            self.dt_s,
            self.discard_s,
            self.status,
            self.diverged_at_s,
            self.wall_s,
            self.n_steps,
            self.node,
        )


def run_environment(
    sim: Simulation,
    duration_s: float,
    discard_s: float = 0.0,
    progress: Callable[[float], None] | None = None,
) -> EnvironmentRun:
    """Advance ``sim`` (made with ``base_motion``) by ``discard_s`` then record ``duration_s``."""
    if sim.base_motion is None:
        raise ValueError("run_environment needs a Simulation made with base_motion")
    if duration_s <= 0 or discard_s < 0:
        raise ValueError("duration_s must be > 0 and discard_s >= 0")
    lasts = sim.base_motion.lasts_s()
    if lasts is not None and discard_s + duration_s > lasts - sim.dt * 1.5:
        raise MotionError(
            f"the base motion lasts {lasts:.6g} s: a lead-in of {discard_s:g} s and a record of {duration_s:g} s do "
            "not fit in it"
        )
    n_rec = int(round(duration_s / sim.dt))
    if n_rec * len(sim.rec_idx) > MAX_RECORDED_VALUES:
        raise MotionError(
            f"{n_rec:,} steps x {len(sim.rec_idx)} recorded DOFs is above the {MAX_RECORDED_VALUES:,} values this run "
            "keeps in memory; shorten it"
        )
    total = int(round(discard_s / sim.dt)) + n_rec
    chunks = []
    for chunk in sim.stream(discard_s + duration_s, chunk_s=max(0.05, (discard_s + duration_s) / 50)):
        chunks.append(chunk)  # the lead-in too: a run that diverges in it is fitted from it
        if progress:
            progress(sim.step / total)
    t = np.concatenate([c.t for c in chunks]) if chunks else np.zeros(0)
    values = np.concatenate([c.values for c in chunks]) if chunks else np.zeros((0, len(sim.rec_idx)))
    s = sim.system
    mid = [sim.dof_names.index(s.dofs.shaft_name(sim.node, c)) for c in "xy"]
    S = s.selection[:, sim.rec_idx]  # link coordinates from the recorded DOFs (record_names keeps all S reads)
    return EnvironmentRun(
        t=t,
        base_displacement=sim.base_motion.displacement(t),
        base_acceleration=sim.base_motion.acceleration(t),
        midspan=values[:, mid],
        link_coordinates=values @ S.T,
        dt_s=sim.dt,
        discard_s=discard_s,
        status=sim.status.name,
        diverged_at_s=sim.failed_at_s,
        wall_s=sim.wall_s,
        n_steps=sim.step,
        node=sim.node,
    )


def record_names(system, node: int) -> list[str]:
    """The DOFs an environment run records: the node's x and y and every DOF a link coordinate reads."""
    used = np.flatnonzero(np.any(system.selection != 0.0, axis=0))
    names = [system.dofs.shaft_name(node, c) for c in "xy"]
    return names + [system.dofs.names[i] for i in used if system.dofs.names[i] not in names]


def _station_of(system, link) -> str:
    node = getattr(link, "node", None)
    for key, n in system.stations:
        if n == node:
            return str(key)
    return f"node {node}"


def _series(f: np.ndarray, y: np.ndarray, f_max: float, max_points: int = 1500) -> dict:
    keep = f <= f_max
    f, y = f[keep], y[keep]
    step = max(1, int(np.ceil(len(f) / max_points)))
    return {"frequency_hz": f[::step].tolist(), "value": y[::step].tolist()}


def summarise(run: EnvironmentRun, sim: Simulation, table: PsdTable | None = None) -> dict:
    """The environment run's measured quantities (JSON-ready), each with how it was estimated."""
    s = sim.system
    motion: BaseMotion = sim.base_motion
    whole, run = run, run.after_lead_in()
    if run.status != "OK":
        return _diverged(whole, sim)
    plan = env.welch_plan(len(run.t), run.dt_s)
    shaken = [i for i, on in enumerate(motion.axes_used) if on]
    f_top = max(
        motion.top_frequency_hz,
        float(motion.facts.get("content_to_hz", 0.0)),
        sim.params.f_vc_hz if s.bearings else 0.0,
    )
    f_show = min(plan.fs_hz / 2, 1.5 * max(f_top, 50.0))
    out: dict = {
        "base_motion": motion.to_dict(),
        "time_step_s": run.dt_s,
        "discard_s": run.discard_s,
        "duration_s": len(run.t) * run.dt_s,
        "samples": len(run.t),
        "status": run.status,
        "diverged": False,
        "solver_wall_s": run.wall_s,
        "spectra": plan.to_dict(),
        "node": run.node,
    }
    inputs = {}
    for axis in shaken:
        a = run.base_acceleration[:, axis]
        f, p = env.psd(a, plan)
        item = {
            "rms_accel_m_s2": env.rms(a),
            "rms_accel_g": env.rms(a) / G_M_S2,
            "peak_accel_m_s2": float(np.max(np.abs(a))),
            "rms_displacement_m": env.rms(run.base_displacement[:, axis]),
            "psd_g2_hz": _series(f, p / G_M_S2**2, f_show),
        }
        if table is not None:  # the synthesised random part alone (tones on top excluded), over its period
            own = motion.sampled.acceleration[:, axis]
            fr, pr = env.psd(own, env.welch_plan(len(own), motion.sampled.dt_s))
            res = fr[1] - fr[0]
            item["realised_vs_table"] = env.band_ratio(
                fr, pr, table, float(table.frequency_hz[0]) + 2 * res, float(table.frequency_hz[-1]) - 2 * res
            )
            item["realised_vs_table"]["rms_ratio"] = env.rms(own) / table.rms_m_s2()
        inputs["xy"[axis]] = item
    out["input"] = inputs
    mid = {}
    for axis in range(2):
        y = run.midspan[:, axis]
        rel = y - run.base_displacement[:, axis]
        f, p = env.psd(y, plan)
        mid["xy"[axis]] = {
            "rms_m": env.rms(y),
            "rms_relative_to_base_m": env.rms(rel),
            "peak_relative_to_base_m": float(np.max(np.abs(rel - rel[0]))) if len(rel) else None,
            "psd_m2_hz": _series(f, p, f_show),
        }
    out["midspan"] = mid
    bearings = []
    angle = sim.system.speed.angle(run.t)
    for link, sl in zip(s.links.links, s.links.slices):
        r = run.link_coordinates[:, sl]
        item = {"station": _station_of(s, link), "law": type(link).__name__}
        for k, comp in enumerate("xy"[: r.shape[1]]):
            f, p = env.psd(r[:, k], plan)
            item[comp] = {
                "rms_m": env.rms(r[:, k]),
                "peak_m": float(np.max(np.abs(r[:, k]))) if len(r) else None,
                "psd_m2_hz": _series(f, p, f_show),
            }
        if isinstance(link, BallBearing):
            loads = link.ball_loads(r[:, 0], r[:, 1], link.cage_angle(angle))
            item.update(env.contact(loads))
        bearings.append(item)
    out["bearings"] = bearings
    transfer = {}
    for axis in shaken:
        h = env.h1(run.base_displacement[:, axis], run.midspan[:, axis], plan)
        lo, hi = (float(table.frequency_hz[0]), float(table.frequency_hz[-1])) if table is not None else (0.0, f_show)
        band = (h["frequency_hz"] > max(lo, 0.0)) & (h["frequency_hz"] <= min(hi, f_show))
        coh = h["coherence"][band]
        mag = np.where(coh >= 0.5, h["magnitude"][band], np.nan)  # lines where the input explains the output
        i = int(np.nanargmax(mag)) if np.any(np.isfinite(mag)) else None
        transfer["xy"[axis]] = {
            "estimator": "H1 = S_ub,y / S_ub,ub (base displacement to midspan displacement)",
            "peak_magnitude": float(mag[i]) if i is not None else None,
            "peak_frequency_hz": float(h["frequency_hz"][band][i]) if i is not None else None,
            "band_hz": [lo, min(hi, f_show)],
            "mean_coherence": float(np.nanmean(coh)) if coh.size else None,
            "magnitude": _series(h["frequency_hz"], h["magnitude"], f_show),
            "coherence": _series(h["frequency_hz"], h["coherence"], f_show),
        }
    out["transfer"] = transfer
    if motion.kind == "shock":
        axis = shaken[0]
        fmax = min(2000.0, 0.1 / run.dt_s)
        freqs = np.geomspace(5.0, fmax, 60)
        srs = shock_response_spectrum(motion.sampled.acceleration[:, axis], motion.sampled.dt_s, freqs)
        out["shock"] = {
            "srs_method": "maximax absolute acceleration, damping ratio 0.05 (Q = 10), first-order-hold filters",
            "srs_frequency_hz": freqs.tolist(),
            "srs_m_s2": srs.tolist(),
            "peak_midspan_relative_m": max(mid[c]["peak_relative_to_base_m"] or 0.0 for c in "xy"),
            "any_bearing_lost_contact": any(b.get("lost_contact", False) for b in bearings),
        }
    return out


def _diverged(run: EnvironmentRun, sim: Simulation) -> dict:
    """A run that left the bearings' bound: the growth fitted on its last record and the linearised mode that
    should be growing (physics, not a time to a bound alone)."""
    from .analysis import dominant_frequency, growth_rate
    from .modal import modal_summary
    from .results import divergence_explanation

    p = sim.params
    signal = np.hypot(run.midspan[:, 0] - run.midspan[0, 0], run.midspan[:, 1] - run.midspan[0, 1])
    for sl in sim.system.links.slices:  # the largest relative motion anywhere watched
        r = run.link_coordinates[:, sl]
        cand = np.hypot(*(r - r[0]).T[:2]) if r.shape[1] >= 2 else np.abs(r[:, 0] - r[0, 0])
        if len(cand) and np.max(cand) > np.max(signal, initial=0.0):
            signal = cand
    g = growth_rate(run.t, signal) if len(run.t) else None
    f = dominant_frequency(run.t, signal) if len(run.t) else None
    mode = modal_summary(p, sim.system, sim.static).predicted_growth(f)
    return {
        "base_motion": sim.base_motion.to_dict(),
        "time_step_s": run.dt_s,
        "discard_s": run.discard_s,
        "status": run.status,
        "diverged": True,
        "diverged_at_s": run.diverged_at_s,
        "divergence_bound_m": p.divergence_bound_m,
        "growth_rate_1_s": g,
        "growth_frequency_hz": f,
        "predicted_growth_mode": mode,
        "explanation": divergence_explanation(p),
        "solver_wall_s": run.wall_s,
        "node": run.node,
    }
