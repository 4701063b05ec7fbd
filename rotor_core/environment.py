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

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import numpy as np

from .analysis import environment as env
from .analysis.measures import node_measures
from .base_motion import G_M_S2, BaseMotion, MotionError, PsdTable, shock_response_spectrum
from .elements import BallBearing
from .simulate import SETTLE_TOL, Simulation

#: H1 is read only where the foundation's acceleration PSD is above this fraction of its largest line (30 dB,
#: about the Hann window's first sidelobe): elsewhere (between tones, outside a table's band) both spectra are
#: leakage and round-off, and their ratio means nothing
INPUT_FLOOR = 1e-3
MAX_RECORDED_VALUES = 60_000_000  # samples x recorded DOFs kept in memory (480 MB of float64)


@dataclass
class EnvironmentRun:
    """What :func:`run_environment` recorded, lead-in included (:meth:`after_lead_in` drops it): times [s],
    the foundation's displacement and acceleration (n, 2), the node's (x, y) and the link coordinates
    (n, links) [m]."""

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
    static_midspan: np.ndarray  # the node's static (x, y) [m]: where excursions are measured from
    values: np.ndarray | None = None  # every recorded DOF (n, len(sim.dof_names)) [m, rad]
    # a lead-in that settled window by window (discard_s="auto"): whether two windows agreed, and their change
    settled: bool | None = None
    settle_change: float | None = None

    def after_lead_in(self) -> EnvironmentRun:
        """The record from ``discard_s`` on (what the spectra and statistics are taken over)."""
        keep = self.t > self.discard_s + 0.5 * self.dt_s
        return replace(
            self,
            t=self.t[keep],
            base_displacement=self.base_displacement[keep],
            base_acceleration=self.base_acceleration[keep],
            midspan=self.midspan[keep],
            link_coordinates=self.link_coordinates[keep],
            values=None if self.values is None else self.values[keep],
        )

    def to_result(self, sim: Simulation):
        """The analysed record as a :class:`~rotor_core.results.SimulationResult` (what ``--out`` saves and a
        run's report draws): the whole record for a run that diverged (its growth is fitted from it), else the
        record after the lead-in; ``settled`` compares its two halves, as a run with a set lead-in does."""
        from .results import window_change

        run = self if self.status != "OK" else self.after_lead_in()
        half = len(run.t) // 2
        change = window_change(run.values[:half], run.values[half : 2 * half], sim.settle_floor_m)
        stationary = sim.base_motion.kind != "shock"
        settled = self.status == "OK" and stationary and change <= SETTLE_TOL
        return sim.result_from(run.t, run.values, settled, change, self.discard_s)


def run_environment(
    sim: Simulation,
    duration_s: float,
    discard_s: float | str = 0.0,
    progress: Callable[[float], None] | None = None,
) -> EnvironmentRun:
    """Advance ``sim`` (made with ``base_motion``) by ``discard_s`` then record ``duration_s``.

    ``discard_s="auto"`` (tones only: a periodic or quasi-periodic motion has a steady state): the lead-in of a
    sine run, :meth:`Simulation.run`'s window-by-window settling, so tones and the knobs' sine give one run."""
    if discard_s == "auto":
        if sim.base_motion is None or sim.base_motion.sampled is not None:
            raise ValueError("discard_s='auto' is for tones (a motion with a steady state); give the lead-in [s]")
        result = sim.run(duration_s, "auto", progress=progress)
        change = float(result.settle_change) if np.isfinite(result.settle_change) else None
        return replace(collect(sim, [result], result.discard_s), settled=result.settled, settle_change=change)
    chunks: list = []
    for fraction in environment_steps(sim, duration_s, discard_s, chunks):
        if progress:
            progress(fraction)
    return collect(sim, chunks, discard_s)


def environment_steps(sim: Simulation, duration_s: float, discard_s: float, chunks: list) -> Iterator[float]:
    """The run as a generator: appends each recorded chunk to ``chunks`` (the lead-in too: a run that diverges
    in it is fitted from it) and yields the fraction done; the caller may stop it and :func:`collect` what
    it has."""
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
    for chunk in sim.stream(discard_s + duration_s, chunk_s=max(0.05, (discard_s + duration_s) / 50)):
        chunks.append(chunk)
        yield sim.step / total


def collect(sim: Simulation, chunks: list, discard_s: float) -> EnvironmentRun:
    """The :class:`EnvironmentRun` of the chunks a run recorded (anything with ``t`` and ``values``: a
    :class:`~rotor_core.simulate.Chunk` or a :class:`~rotor_core.results.SimulationResult`)."""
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
        static_midspan=sim.static.displacement[s.dofs.indices([s.dofs.shaft_name(sim.node, c) for c in "xy"])],
        values=values,
    )


#: what an environment's description (a study's ``motion``, the CLI's flags) may hold
MOTION_KEYS = ("tones", "psd_csv", "psd_path", "record_path", "shock", "seed")


def motion_from_spec(motion: dict, p, duration_s: float, discard_s: float) -> tuple[BaseMotion, PsdTable | None]:
    """The foundation motion a description asks for, on the step it needs, and its PSD table (random motion).

    ``motion``: ``tones`` ("f:A[:phase[:dir]],..."), and at most one of ``psd_csv`` (CSV text) or ``psd_path``
    (random motion; tones on top), ``record_path`` (a recorded acceleration), ``shock``
    ("half-sine|haversine:PEAK_G:MS"); ``seed`` for random motion. Directions default to ``p.base_direction``.
    Raises :class:`MotionError` (one line) for anything it cannot use."""
    from .base_motion import (
        parse_tones,
        psd_from_text,
        random_motion,
        read_psd,
        read_record,
        shock_motion,
        time_step_for,
        tones_motion,
    )

    unknown = set(motion) - set(MOTION_KEYS)
    if unknown:
        raise MotionError(f"base motion: unknown entries {', '.join(sorted(unknown))}")
    direction = p.base_direction
    tones = parse_tones(motion["tones"], direction) if motion.get("tones") else ()
    kinds = [k for k in ("psd_csv", "psd_path", "record_path", "shock") if motion.get(k)]
    if len(kinds) > 1:
        raise MotionError("give one of a PSD table, a record or a shock (got several)")
    if tones and kinds and kinds[0] not in ("psd_csv", "psd_path"):
        raise MotionError("tones combine with random motion only (sine on random)")
    if not tones and not kinds:
        raise MotionError("base motion: nothing given (tones, a PSD table, a record or a shock)")
    if kinds and kinds[0] in ("psd_csv", "psd_path"):
        table = psd_from_text(motion["psd_csv"]) if kinds[0] == "psd_csv" else read_psd(motion["psd_path"])
        # the step resolves the table's top (the paper's rule, with it among the excitations)
        dt = p.dt_s or min(time_step_for(p, tones_motion(tones)), 1.0 / (p.steps_per_period * table.frequency_hz[-1]))
        seed = motion.get("seed", 1)
        if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**32:
            raise MotionError(f"seed: must be an integer in [0, 2^32), got {seed!r}")
        return random_motion(table, duration_s, dt, seed, direction, tones), table
    if kinds and kinds[0] == "record_path":
        return read_record(motion["record_path"], p.dt_s or p.time_step(), direction), None
    if kinds:
        parts = str(motion["shock"]).split(":")
        if len(parts) != 3:
            raise MotionError("--base-shock: write SHAPE:PEAK_G:MS, e.g. half-sine:20:11")
        try:
            peak_g, ms = float(parts[1]), float(parts[2])
        except ValueError:
            raise MotionError("--base-shock: the peak [g] and the duration [ms] must be numbers") from None
        if not (math.isfinite(ms) and ms > 0):
            raise MotionError("--base-shock: the duration must be a positive number of milliseconds")
        pulse = ms * 1e-3
        probe = BaseMotion("shock", (), None, {"top_frequency_hz": 10.0 / pulse})
        dt = time_step_for(p, probe)
        # the pulse starts where the lead-in ends, so the analysed record holds it (before: at t = 0, inside a
        # discarded lead-in, and the reported peak was the ringing's tail)
        total = discard_s + duration_s + 2 * dt
        return shock_motion(parts[0], peak_g * G_M_S2, pulse, total, dt, direction, start_s=discard_s), None
    return tones_motion(tones), None


#: what a study whose steady state is measured (frequency response, bifurcation) takes on top of its swept sine
STEADY_MOTIONS = ("tones", "random")


def motion_kind_of(motion: dict) -> str:
    """The kind a description asks for: "random", "record", "shock" or "tones" ("" for none)."""
    if motion.get("psd_csv") or motion.get("psd_path"):
        return "random"
    if motion.get("record_path"):
        return "record"
    return "shock" if motion.get("shock") else ("tones" if motion.get("tones") else "")


def study_motion(motion: dict, p, duration_s: float, what: str, steady: bool) -> BaseMotion | None:
    """The foundation motion a study's case runs in on top of the sine of ``p`` (None: no motion described).

    ``steady``: the study measures a steady state in windows of ``duration_s`` (a frequency response, a
    bifurcation diagram): tones, or random motion periodic in that window (every window then sees the same
    realisation, so a run settles and its p-p is the realisation's); a shock or a record is a transient, refused.
    Otherwise (a run-up of ``duration_s``) any motion, a shock at t = 0, a record at least as long as the run.
    MotionError (one line naming ``what``) for anything it cannot use."""
    if not motion:
        return None
    kind = motion_kind_of(motion)
    if steady and kind not in STEADY_MOTIONS:
        raise MotionError(
            f"{what}: a {kind or 'motion'} is a transient, not a steady state; give tones or random motion here "
            "(a shock or a record is one run: simulate or the environment view)"
        )
    made, _ = motion_from_spec(dict(motion), p, duration_s, 0.0)
    lasts = made.lasts_s()
    if not steady and lasts is not None and lasts < duration_s:
        raise MotionError(f"{what}: the record lasts {lasts:.6g} s, shorter than the {duration_s:.6g} s run")
    return made


def environment_simulation(
    p,
    motion: dict,
    duration_s: float,
    discard_s: float,
    node: int,
    system=None,
    rotation=None,
    record_all: bool = False,
) -> tuple[Simulation, PsdTable | None, float]:
    """(Simulation, PSD table or None, record length [s]) for the motion description ``motion``
    (:func:`motion_from_spec`) on ``p`` (whose own sine must be off: the motion replaces it), recording the
    node, its bearings' nodes and every link coordinate (``record_all``: every DOF). A record is analysed to its
    end: the length is cut to what it holds after the lead-in. MotionError or ValueError (one line)."""
    from .assembly import build_system
    from .model.resolve import bearing_nodes

    if p.base_amplitude_m > 0:
        raise ValueError("the parameters' own sine is on: set base_amplitude_m = 0 (the motion replaces it)")
    base, table = motion_from_spec(motion, p, duration_s, discard_s)
    duration = duration_s
    lasts = base.lasts_s()
    if motion.get("record_path") and duration + discard_s > lasts:
        duration = lasts - discard_s - 2 * base.sampled.dt_s
        if duration <= 0:
            raise MotionError(f"the record lasts {lasts:.6g} s, under the lead-in (--discard) of {discard_s:g} s")
    system = system or build_system(p)
    record = record_names(system, node, bearing_nodes(p.values()))
    if record_all:
        record += [n for n in system.dofs.names if n not in record]
    sim = Simulation(p, record=record, node=node, system=system, base_motion=base, base_rotation=rotation)
    return sim, table, duration


def record_names(system, node: int, bearing_nodes=()) -> list[str]:
    """The DOFs a run records (a sine run's and an environment run's alike, so both settle on the same signals):
    the node's x and y, every DOF a link coordinate reads, and x and y at each of ``bearing_nodes``."""
    used = np.flatnonzero(np.any(system.selection != 0.0, axis=0))
    names = [system.dofs.shaft_name(j, c) for j in dict.fromkeys([node, *bearing_nodes]) for c in "xy"]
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
    stationary = motion.kind != "shock"
    out: dict = {
        "base_motion": motion.to_dict(),
        "time_step_s": run.dt_s,
        "discard_s": run.discard_s,
        "duration_s": len(run.t) * run.dt_s,
        "samples": len(run.t),
        "status": run.status,
        "diverged": False,
        "solver_wall_s": run.wall_s,
        "settled": run.settled,  # None: a set lead-in (random motion, a record, a shock)
        "settle_change": run.settle_change,
        # a shock is a transient: peaks, contact and its SRS; spectra, RMS and H1 are for stationary motion
        "spectra": plan.to_dict() if stationary else None,
        "node": run.node,
    }
    inputs = {}
    for axis in shaken:
        a = run.base_acceleration[:, axis]
        f, p = env.psd(a, plan)
        item = {"peak_accel_m_s2": float(np.max(np.abs(a)))}
        if stationary:
            item.update(
                rms_accel_m_s2=env.rms(a),
                rms_accel_g=env.rms(a) / G_M_S2,
                rms_displacement_m=env.rms(run.base_displacement[:, axis]),
                psd_g2_hz=_series(f, p / G_M_S2**2, f_show),
            )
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
    # the node in the one vocabulary of every run (analysis.measures): a sine run's keys, the same numbers
    measured = node_measures(run.midspan, run.base_displacement, run.static_midspan)
    if not stationary:  # a transient's RMS depends on the window chosen: not a measure of it
        measured.update({k: None for k in measured if k.startswith("rms_")})
    out.update(measured)
    # the node's response PSDs (absolute) for the spectra file and the figures
    out["midspan"] = {c: {"psd_m2_hz": _series(*env.psd(run.midspan[:, k], plan), f_show)} for k, c in enumerate("xy")}
    bearings = []
    angle = sim.system.speed.angle(run.t)
    for link, sl in zip(s.links.links, s.links.slices):
        r = run.link_coordinates[:, sl]
        item = {"station": _station_of(s, link), "law": type(link).__name__}
        for k, comp in enumerate("xy"[: r.shape[1]]):
            f, p = env.psd(r[:, k], plan)
            item[comp] = {"peak_m": float(np.max(np.abs(r[:, k]))) if len(r) else None}
            if stationary:
                item[comp].update(rms_m=env.rms(r[:, k]), psd_m2_hz=_series(f, p, f_show))
        if isinstance(link, BallBearing):
            loads = link.ball_loads(r[:, 0], r[:, 1], link.cage_angle(angle))
            item.update(env.contact(loads))
        bearings.append(item)
    out["bearings"] = bearings
    transfer = {}
    for axis in shaken if stationary else ():
        h = env.h1(run.base_displacement[:, axis], run.midspan[:, axis], plan)
        lo, hi = (float(table.frequency_hz[0]), float(table.frequency_hz[-1])) if table is not None else (0.0, f_show)
        _, suu = env.psd(run.base_acceleration[:, axis], plan)
        band = (h["frequency_hz"] > max(lo, 0.0)) & (h["frequency_hz"] <= min(hi, f_show))
        band &= suu > INPUT_FLOOR * suu.max()  # lines the foundation drives (a tone's, a table's band)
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
            "peak_midspan_relative_m": max(measured[f"peak_{c}_relative_to_base_m"] or 0.0 for c in "xy"),
            "any_bearing_lost_contact": any(b.get("lost_contact", False) for b in bearings),
        }
    return out


def _diverged(run: EnvironmentRun, sim: Simulation) -> dict:
    """A run that left the bearings' bound: the growth fitted on its record as a sine run's is (the median of
    the shaft's recorded translations, analysis.steady) and the linearised mode that should be growing
    (physics, not a time to a bound alone)."""
    from .analysis import steady_state
    from .modal import modal_summary
    from .results import divergence_explanation

    p = sim.params
    st = steady_state(run.to_result(sim))
    g, f = st.growth_rate_1_s, st.growth_frequency_hz
    mode = modal_summary(p, sim.system, sim.static).predicted_growth(f)
    return {
        "base_motion": sim.base_motion.to_dict(),
        "time_step_s": run.dt_s,
        "discard_s": run.discard_s,
        "status": run.status,
        "diverged": True,
        "diverged_at_s": run.diverged_at_s,
        "divergence_bound_m": p.divergence_bound_m,
        "divergence_reason": sim.divergence_reason(),
        "growth_rate_1_s": g,
        "growth_frequency_hz": f,
        "growth_phase": st.growth_phase,
        "predicted_growth_rate_1_s": mode["growth_rate_1_s"] if mode else None,
        "predicted_growth_mode": mode,
        "explanation": divergence_explanation(p, f"the foundation's {sim.base_motion.kind} motion"),
        "solver_wall_s": run.wall_s,
        "node": run.node,
    }


#: an environment's table: one row per bearing (then the node), what the dashboard and the study's CSV show
ROW_COLUMNS = (
    "where",
    "measured",
    "rms_x_m",
    "rms_y_m",
    "peak_x_m",
    "peak_y_m",
    "clearance_open_fraction",
    "peak_ball_load_n",
    "lost_contact",
)


#: what each row's RMS and peak are of, said in the row: a bearing's in its clearance, the node's excursion
BEARING_MEASURED = "shaft relative to its outer ring (the clearance's own coordinate, static offset included)"
NODE_MEASURED = "relative to the foundation; peak from the static position"


def bearing_text(station: str) -> str:
    """A bearing station as a row or line names it: "bearing left", but "fan-side bearing" as it is (a station
    whose name says bearing is not called "bearing fan-side bearing")."""
    return station if "bearing" in station.lower() else f"bearing {station}"


def environment_rows(summary: dict) -> list[dict]:
    """The summary's per-place numbers as rows (each bearing's relative displacement; the node's relative
    to the foundation); a diverged run has none."""
    if summary.get("diverged"):
        return []
    rows = []
    for b in summary["bearings"]:
        rows.append(
            {
                "where": bearing_text(b["station"]),
                "measured": BEARING_MEASURED,
                "rms_x_m": b["x"].get("rms_m"),
                "rms_y_m": b["y"].get("rms_m"),
                "peak_x_m": b["x"]["peak_m"],
                "peak_y_m": b["y"]["peak_m"],
                "clearance_open_fraction": b.get("clearance_open_fraction"),
                "peak_ball_load_n": b.get("peak_ball_load_n"),
                "lost_contact": b.get("lost_contact"),
            }
        )
    rows.append(
        {
            "where": f"node {summary['node']}",
            "measured": NODE_MEASURED,
            "rms_x_m": summary["rms_x_relative_to_base_m"],
            "rms_y_m": summary["rms_y_relative_to_base_m"],
            "peak_x_m": summary["peak_x_relative_to_base_m"],
            "peak_y_m": summary["peak_y_relative_to_base_m"],
        }
    )
    return rows


def summary_text(out: dict) -> str:
    """What an environment run measured, in lines of computed numbers (the CLI prints it; the dashboard shows
    it under its figures)."""
    lines: list[str] = []
    if out["diverged"]:
        g = out["growth_rate_1_s"]
        mode = out["predicted_growth_mode"]
        lines.append(
            f"diverged at t = {out['diverged_at_s']:.4f} s ({out['divergence_reason']})"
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
    settling = ""
    if out.get("settled") is not None:
        change = out["settle_change"]
        differ = f", last windows differ by {100 * change:.2g} %" if change is not None else ""
        verdict = "settled" if out["settled"] else "NOT settled"
        settling = f" ({verdict}: run window by window until two agree{differ})"
    lines.append(
        f"analysed {out['duration_s']:.3g} s after {out['discard_s']:.3g} s of lead-in from rest{settling}"
        + (
            f"; spectra: {sp['method']}, {sp['resolution_hz']:.3g} Hz resolution, {sp['averages']} averages"
            if sp
            else ""
        )
    )
    if sp is None:
        return "\n".join(lines + _shock_lines(out))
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
    for c in "xy":
        lines.append(
            f"node {out['node']} {c}: p-p {out[f'pp_{c}_m'] * 1e6:.4g} um, RMS {out[f'rms_{c}_m'] * 1e6:.3g} um; "
            f"relative to the foundation p-p {out[f'pp_{c}_relative_to_base_m'] * 1e6:.4g} um, RMS "
            f"{out[f'rms_{c}_relative_to_base_m'] * 1e6:.3g} um, peak from static "
            f"{out[f'peak_{c}_relative_to_base_m'] * 1e6:.3g} um"
        )
    for b in out["bearings"]:
        rms_x, rms_y = b["x"]["rms_m"] * 1e6, b["y"]["rms_m"] * 1e6
        text = f"{bearing_text(b['station'])}: relative RMS x {rms_x:.3g} um, y {rms_y:.3g} um"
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
    lines.append(
        f"{out['samples']} samples at {out['time_step_s'] * 1e6:.3g} us steps; solver {out['solver_wall_s']:.2f} s"
    )
    return "\n".join(lines)


def _shock_lines(out: dict) -> list[str]:
    sh = out["shock"]
    m = out["base_motion"]
    srs = sh["srs_m_s2"]
    k = max(range(len(srs)), key=srs.__getitem__)
    lines = [
        f"input: peak {m['peak_m_s2']:.4g} m/s^2 for {m['pulse_s'] * 1e3:.4g} ms "
        f"from t = {m.get('start_s', 0.0):.4g} s, "
        f"velocity change {m['velocity_change_m_s']:.4g} m/s; SRS "
        f"({sh['srs_method']}) peaks at {srs[k]:.4g} m/s^2 at {sh['srs_frequency_hz'][k]:.1f} Hz"
    ]
    for c in "xy":
        lines.append(
            f"node {out['node']} {c}: peak displacement relative to the foundation, from static "
            f"{out[f'peak_{c}_relative_to_base_m'] * 1e6:.4g} um"
        )
    for b in out["bearings"]:
        x, y = b["x"]["peak_m"] * 1e6, b["y"]["peak_m"] * 1e6
        text = f"{bearing_text(b['station'])}: peak relative x {x:.4g} um, y {y:.4g} um"
        if b.get("clearance_open_fraction") is not None:
            text += (
                f"; clearance open {100 * b['clearance_open_fraction']:.3g} % of the time, peak ball load "
                f"{b['peak_ball_load_n']:.4g} N, " + ("lost contact" if b["lost_contact"] else "kept contact")
            )
        lines.append(text)
    lines.append(
        f"{out['samples']} samples at {out['time_step_s'] * 1e6:.3g} us steps; solver {out['solver_wall_s']:.2f} s"
    )
    return lines


def motion_text(m: dict) -> str:
    """The foundation motion of a summary's ``base_motion``, in words."""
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
