"""Studies streamed as they go, for the dashboard's study views (its worker only moves these events).

Four studies, each a generator started from one parameter set (``RotorParams``) and a :class:`StudySpec`:

- ``response``: the paper's Figs. 11/13 sweep over f_base (or the Fig. 14 sweep over A): a fixed-foundation
  reference case, then one steady run per value (:func:`rotor_core.sweep.run_case`), each point carrying the
  peak-to-peak, the amplitude ratio (p-p with base excitation over p-p on a fixed foundation, in the direction
  shaken) and the transmissibility (p-p / 2A); a diverged case carries its growth rate and frequency.
- ``runup``: a speed ramp with frames of the amplitude envelope and a short-window spectrum against speed (the
  cascade), with the Campbell crossings of 1X and the VC line (B_N x speed) over the same range.
- ``campbell``: natural frequencies against speed with whirl, damping and the closed-clearance stability at
  each speed, and the crossings with 1X and VC.
- ``bifurcation``: one steady run per f_base, its Poincare samples and its kind
  (:func:`rotor_core.analysis.classify`).

Each yields :class:`StudyStarted`, then :class:`StudyPoint` as results come (and :class:`StudyTick` while
waiting on other processes, so a caller can look for a cancel), then :class:`StudyDone` with the whole study as
a JSON-able dict. Closing the generator cancels it; throwing :class:`~rotor_core.live.StopRun` into it ends it
with what it has (``stopped=True``). Cases run in this process (``workers=1``), in local processes, or on a Dask
scheduler (``scheduler=``), as :func:`rotor_core.sweep.iter_cases` does.
"""

from __future__ import annotations

import csv
import io
import math
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field

import numpy as np

from .analysis import amplitude_ratio, amplitude_spectrum, campbell_crossings, peak_preserving, runup_envelope
from .analysis import transmissibility as transmissibility_of
from .atomic import atomic_path
from .live import StopRun
from .params import RotorParams, assumption_text, assumptions

KINDS = ("response", "runup", "campbell", "bifurcation", "environment")
#: what each response sweep varies, in words with its unit
RESPONSE_VARIABLES = {"base_frequency_hz": "base excitation frequency f_base [Hz]", "base_amplitude_m": "A [m]"}
#: the most cases or speeds one study takes (the CLI's sweep runs more)
MAX_POINTS = 400


@dataclass
class StudySpec:
    """What a study runs over. ``start``/``stop``/``n``: the swept range (f_base [Hz] or A [m] for response,
    speed [rpm] for run-up and Campbell, f_base [Hz] for bifurcation), ``n`` values inclusive (run-up: the
    number of frames)."""

    kind: str
    start: float
    stop: float
    n: int
    variable: str = "base_frequency_hz"  # response: base_frequency_hz or base_amplitude_m
    duration_s: float = 0.5  # response/bifurcation: steady window per case [s]
    max_discard_s: float = 4.0  # response/bifurcation: longest start-up discarded while waiting to settle [s]
    accel_rad_s2: float = 200.0  # run-up: angular acceleration [rad/s^2]
    unbalance_kgm: float = 1e-5  # run-up: unbalance [kg m] (the paper's run-ups: 10 g mm)
    with_base_excitation: bool = False  # run-up: keep the base excitation (the paper's run-ups have none)
    node: int | None = None  # bifurcation: shaft node sampled (None: midspan; response: always midspan)
    n_modes: int = 8  # Campbell: modes kept per speed
    harmonic_balance: bool = True  # response: draw the harmonic-balance curve first (rotor_core.frequency)
    hb_points: int = 60  # response: points of that curve
    hb_order: int | None = None  # response: one lattice order for all (None: frequency.default_orders)
    hb_budget_s: float = 60.0  # response: wall time the curve may take; past it the time simulations go on alone
    # environment: the foundation's motion (rotor_core.environment.motion_from_spec); duration_s is the analysed
    # record, max_discard_s the lead-in from rest before it
    motion: dict = field(default_factory=dict)

    def check(self, p: RotorParams) -> None:
        """Raise ValueError (one line, naming the field) when this study cannot run with ``p``."""
        if self.kind not in KINDS:
            raise ValueError(f"study: unknown kind {self.kind!r}; one of {', '.join(KINDS)}")
        for name in ("start", "stop", "duration_s", "max_discard_s", "accel_rad_s2"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"{name}: must be a finite number, got {v}")
        if not 1 <= int(self.n) <= MAX_POINTS:
            raise ValueError(f"points: {self.n} is outside the allowed range [1, {MAX_POINTS}]")
        if self.stop < self.start:
            raise ValueError(f"to: must not be below from ({self.start:g}), got {self.stop:g}")
        if self.kind in ("response", "bifurcation") and not 0 < self.duration_s <= 10:
            raise ValueError(f"steady window: {self.duration_s:g} s is outside the allowed range (0, 10] s")
        if self.kind == "response":
            if self.variable not in RESPONSE_VARIABLES:
                raise ValueError(f"variable: must be one of {', '.join(RESPONSE_VARIABLES)}, got {self.variable!r}")
            if self.start <= 0:
                raise ValueError(f"from: the swept {RESPONSE_VARIABLES[self.variable]} must be > 0, got {self.start:g}")
            if self.variable == "base_frequency_hz" and p.base_amplitude_m <= 0:
                raise ValueError("base excitation amplitude: must be > 0 for a sweep over f_base")
        if self.kind == "bifurcation":
            if self.start <= 0:
                raise ValueError(f"from: f_base must be > 0 Hz, got {self.start:g}")
            if p.base_amplitude_m <= 0:
                raise ValueError("base excitation amplitude: must be > 0 (the section samples the base period)")
        if self.kind == "runup":
            if self.stop <= self.start:
                raise ValueError(f"to: the run-up must end above its start ({self.start:g} rpm), got {self.stop:g}")
            if not 0 < self.accel_rad_s2 <= 1e5:
                raise ValueError(f"acceleration: {self.accel_rad_s2:g} rad/s^2 is outside the allowed range (0, 1e5]")
            if not (math.isfinite(self.unbalance_kgm) and 0 <= self.unbalance_kgm <= 1.0):
                raise ValueError(f"unbalance: {self.unbalance_kgm:g} kg m is outside the allowed range [0, 1]")
        if self.kind in ("runup", "campbell") and self.start < 0:
            raise ValueError(f"from: speed must be >= 0 rpm, got {self.start:g}")
        if self.kind == "environment":
            if not 0 < self.duration_s <= 60:
                raise ValueError(f"record: {self.duration_s:g} s is outside the allowed range (0, 60] s")
            self.environment_motion(p)
        for v in self.values():
            trial = self._params_at(p, v)
            trial.check()

    def environment_motion(self, p: RotorParams):
        """(BaseMotion, PsdTable or None) of an environment study; ValueError (one line) if it cannot be made."""
        from .base_motion import MotionError
        from .environment import motion_from_spec

        try:
            return motion_from_spec(dict(self.motion), without_sine(p), self.duration_s, self.max_discard_s)
        except MotionError as e:
            raise ValueError(str(e)) from None

    def values(self) -> list[float]:
        if self.kind == "environment":
            return []
        if self.kind == "runup":
            return [self.start, self.stop]
        return [float(v) for v in np.linspace(self.start, self.stop, int(self.n))]

    def _params_at(self, p: RotorParams, v: float) -> RotorParams:
        name = {"response": self.variable, "bifurcation": "base_frequency_hz"}.get(self.kind, "speed_rpm")
        try:
            if self.kind == "runup":
                return self.runup_params(p)
            return RotorParams(**dict(p.values(), **{name: float(v)}))
        except ValueError as e:
            raise ValueError(f"{name} = {v:g}: {e}") from None

    def runup_params(self, p: RotorParams) -> RotorParams:
        """``p`` ramped from ``start`` to ``stop`` rpm, with this spec's unbalance (and no base excitation unless
        ``with_base_excitation``)."""
        ramp = dict(
            speed_rpm=self.start,
            final_speed_rpm=self.stop,
            angular_accel_rad_s2=self.accel_rad_s2,
            unbalance_kgm=self.unbalance_kgm,
        )
        if not self.with_base_excitation:
            ramp["base_amplitude_m"] = 0.0
        return RotorParams(**dict(p.values(), **ramp))

    def runup_duration_s(self) -> float:
        return (self.stop - self.start) * 2 * math.pi / 60 / self.accel_rad_s2

    def estimated_steps(self, p: RotorParams) -> int:
        """Time steps the study takes at most (every case waiting the longest to settle); 0 for Campbell."""
        if self.kind == "campbell":
            return 0
        if self.kind == "environment":
            from .base_motion import time_step_for

            motion, _ = self.environment_motion(p)
            dt = motion.sampled.dt_s if motion.sampled is not None else time_step_for(without_sine(p), motion)
            return int(math.ceil((self.duration_s + self.max_discard_s) / dt))
        if self.kind == "runup":
            return self.runup_params(p).estimated_steps(self.runup_duration_s())
        per = p.estimated_steps(self.duration_s + self.max_discard_s)
        return per * (int(self.n) + (self.kind == "response"))


def without_sine(p: RotorParams) -> RotorParams:
    """``p`` with its base sine off (an environment's motion replaces it)."""
    return p if p.base_amplitude_m == 0 else RotorParams(**dict(p.values(), base_amplitude_m=0.0))


@dataclass
class StudyStarted:
    kind: str
    total: int  # points expected (cases, frames or speeds)
    text: str  # what is run, in words
    assumptions: dict
    meta: dict = field(default_factory=dict)


@dataclass
class StudyPoint:
    kind: str
    done: int
    total: int
    rows: list  # the new points (dicts)


@dataclass
class StudyCurve:
    """Part of the frequency response's harmonic-balance curve (rows in order of the swept value)."""

    kind: str
    rows: list  # {value, pp_x_m, pp_y_m, amplitude_ratio, transmissibility, stable, growth_rate_1_s, converged}
    done: bool  # the curve is complete
    jumps: list  # values where the natural continuation jumped (a fold between two points)
    text: str


@dataclass
class StudyTick:
    """Nothing new: cases are still running elsewhere (lets the caller look for a cancel)."""

    done: int
    total: int


@dataclass
class StudyDone:
    kind: str
    result: dict  # the whole study (JSON-able): kind, spec, rows, meta, assumptions, stopped, wall_s
    stopped: bool
    wall_s: float


def live_study(
    p: RotorParams,
    spec: StudySpec,
    workers: int | None = 1,
    scheduler: str | None = None,
    tick_s: float = 0.2,
    interrupt=None,
) -> Iterator:
    """The study ``spec.kind`` as a generator of events (checked first: ValueError before anything runs).

    ``interrupt()`` (optional) says whether the caller wants the study to end: looked at inside work that runs
    long between two events (a harmonic-balance point: every continuation step), which then ends early so the
    caller's Stop lands within about a second; between events the caller throws :class:`StopRun` in."""
    spec.check(p)
    run = {
        "response": _response,
        "runup": _runup,
        "campbell": _campbell,
        "bifurcation": _bifurcation,
        "environment": _environment,
    }[spec.kind]
    return run(p, spec, workers=workers, scheduler=scheduler, tick_s=tick_s, interrupt=interrupt)


def _finish(kind, spec, p, rows, meta, stopped, t0) -> StudyDone:
    wall = time.perf_counter() - t0
    result = dict(
        kind=kind,
        spec=asdict(spec),
        rows=rows,
        meta=meta,
        assumptions=assumptions(p),
        assumption_text=assumption_text(p),
        params=p.values(),
        stopped=stopped,
        wall_s=wall,
    )
    return StudyDone(kind, result, stopped, wall)


def _cases(func, payloads, workers, scheduler, tick_s):
    from .sweep import iter_cases

    return iter_cases(func, payloads, workers=workers, scheduler=scheduler, tick_s=tick_s)


# ---------------------------------------------------------------------------------------------- frequency response
def response_axis(p: RotorParams) -> str:
    """The direction the foundation shakes in ('y' for 'y' and 'xy'): the axis the amplitude ratio is taken on."""
    return "x" if p.base_direction == "x" else "y"


def _response(p: RotorParams, spec: StudySpec, workers, scheduler, tick_s, interrupt=None) -> Iterator:
    # the report's case runner: p-p at midspan, growth fitted on midspan and both bearing nodes (a conical mode,
    # such as the skew ring's backward one, has its node at midspan)
    from .studies import run_trace_case

    t0 = time.perf_counter()
    values = spec.values()
    axis = response_axis(p)
    base = dict(p.values(), name=None)
    base.pop("name")

    def payload(i, overrides):
        return dict(
            key=i,
            preset="paper",  # every value is in the overrides: the preset only names the defaults replaced
            overrides=overrides,
            duration_s=spec.duration_s,
            discard_s="auto",
            max_discard_s=spec.max_discard_s,
            traces=False,
        )

    payloads = [payload(0, dict(base, base_amplitude_m=0.0))]
    payloads += [payload(i + 1, dict(base, **{spec.variable: v})) for i, v in enumerate(values)]
    what = RESPONSE_VARIABLES[spec.variable]
    fixed = (
        f"A = {p.base_amplitude_m * 1e3:g} mm"
        if spec.variable == "base_frequency_hz"
        else f"f_base = {p.base_frequency_hz:g} Hz"
    )
    yield StudyStarted(
        "response",
        len(values),
        f"frequency response over {what} {spec.start:g} to {spec.stop:g} ({len(values)} cases, {fixed}, "
        f"{p.speed_rpm:g} rpm, {spec.duration_s:g} s steady window), plus a fixed-foundation reference; "
        f"amplitude ratio on {axis}",
        assumptions(p),
        dict(variable=spec.variable, axis=axis, values=values),
    )
    rows, waiting, ref = [], [], None
    stopped = False
    curve: list = []
    jumps: list = []
    cases = None
    try:
        if spec.harmonic_balance:
            for event in _hb_curve(p, spec, axis, interrupt):
                curve += event.rows
                jumps = event.jumps
                yield event
        cases = _cases(run_trace_case, payloads, workers, scheduler, tick_s)
        for item in cases:
            if item is None:
                yield StudyTick(len(rows), len(values))
                continue
            i, case = item
            if i == 0:
                ref = case
            else:
                waiting.append(_response_row(values[i - 1], case, p, spec.variable, axis, None))
            if ref is None:
                continue
            ref_pp = ref.get(f"pp_{axis}_m") if ref.get("status") == "ok" else None
            new = [_with_ratio(r, ref_pp) for r in waiting]
            waiting = []
            rows += new
            if new:
                yield StudyPoint("response", len(rows), len(values), new)
    except StopRun:
        stopped = True
    finally:
        if cases is not None:
            cases.close()
    rows.sort(key=lambda r: r["value"])
    meta = dict(
        variable=spec.variable,
        axis=axis,
        harmonic_balance=curve,
        hb_jumps=jumps,
        reference=None
        if ref is None
        else dict(status=ref.get("status"), pp_x_m=ref.get("pp_x_m"), pp_y_m=ref.get("pp_y_m")),
    )
    yield _finish("response", spec, p, rows, meta, stopped, t0)


def _hb_curve(p: RotorParams, spec: StudySpec, axis: str, interrupt=None) -> Iterator[StudyCurve]:
    """The harmonic-balance curve over the study's range, in chunks: natural continuation, each point's
    amplitude ratio against the harmonic balance's own fixed-foundation solution, and its stability by Hill's
    method (:func:`rotor_core.frequency.hill_stability`)."""
    from .frequency import HarmonicBalance
    from .frequency.continuation import curve_rows, reference_pp, sweep

    parameter = "f_base" if spec.variable == "base_frequency_hz" else "amplitude"
    q = RotorParams(**dict(p.values(), **{spec.variable: spec.start}))
    hb = HarmonicBalance(q, order=spec.hb_order)
    j = 0 if axis == "x" else 1
    ref_pp = reference_pp(hb)
    values = np.linspace(spec.start, spec.stop, max(int(spec.hb_points), 2))
    orders = ", ".join(f"{k} {v}" for k, v in hb.orders.items())
    text = (
        f"harmonic balance: orders {orders}, {len(values)} points, stability by Hill's method (solid stable, "
        f"dashed unstable), time budget {spec.hb_budget_s:g} s"
    )
    # one point at a time: each reaches the page as it is solved, and a Stop (looked for between events) or the
    # budget ends the curve after the point in hand, not after a chunk
    t0 = time.perf_counter()
    part = None
    jumps: list = []

    def must_stop() -> bool:  # the budget, or the caller's Stop (looked at every continuation step)
        return time.perf_counter() > t0 + spec.hb_budget_s or (interrupt is not None and interrupt())

    for a in range(len(values)):
        # each point continues the last; a point that has to be found from rest stops at the budget or a Stop
        part = sweep(hb, parameter, values[a : a + 1], after=part, deadline=must_stop)
        if interrupt is not None and interrupt():
            rows = [r for r in curve_rows(part, q, ref_pp, j) if r["converged"]]
            for r in rows:
                r["stable"] = bool(r["stable"])
            yield StudyCurve("response", rows, True, list(jumps), f"harmonic balance stopped after {a} points")
            return
        jumps += [f["value"] for f in part.folds]
        rows = curve_rows(part, q, ref_pp, j)
        for r in rows:
            r["stable"] = bool(r["stable"])  # not computed (no convergence) draws as not stable
        done = a + 1 >= len(values)
        spent = time.perf_counter() - t0
        if spent > spec.hb_budget_s and not (done and all(r["converged"] for r in rows)):
            stop_text = (
                f"harmonic balance stopped after {a + 1} of {len(values)} points: {spent:.0f} s, above its "
                f"{spec.hb_budget_s:g} s budget; the time simulations follow"
            )
            yield StudyCurve("response", rows, True, list(jumps), stop_text)
            return
        yield StudyCurve("response", rows, done, list(jumps), text)


def _response_row(value, case, p, variable, axis, ref_pp) -> dict:
    A = value if variable == "base_amplitude_m" else p.base_amplitude_m
    f = value if variable == "base_frequency_hz" else p.base_frequency_hz
    row = dict(
        value=float(value),
        base_frequency_hz=float(f),
        base_amplitude_m=float(A),
        status=case.get("status"),
        pp_x_m=case.get("pp_x_m", math.nan),
        pp_y_m=case.get("pp_y_m", math.nan),
        diverged=bool(case.get("diverged", False)),
        diverged_at_s=case.get("diverged_at_s", math.nan),
        growth_rate_1_s=case.get("growth_rate_1_s", math.nan),
        growth_frequency_hz=case.get("growth_frequency_hz", math.nan),
        settled=bool(case.get("settled", False)),
        wall_s=case.get("wall_s", math.nan),
        error=case.get("reason"),
        axis=axis,
    )
    ok = row["status"] == "ok"
    row["transmissibility"] = transmissibility_of(row[f"pp_{axis}_m"], A) if ok else math.nan
    return _with_ratio(row, ref_pp)


def _with_ratio(row: dict, ref_pp) -> dict:
    pp = row[f"pp_{row['axis']}_m"]
    ok = row["status"] == "ok" and ref_pp is not None and ref_pp > 0
    return dict(row, amplitude_ratio=amplitude_ratio(pp, ref_pp) if ok else math.nan)


# ---------------------------------------------------------------------------------------------- run-up
def _runup(p: RotorParams, spec: StudySpec, workers, scheduler, tick_s, interrupt=None) -> Iterator:
    from .assembly import build_system
    from .modal import campbell_analysis, linearise
    from .simulate import RunUpRecord

    t0 = time.perf_counter()
    q = spec.runup_params(p)
    duration = spec.runup_duration_s()
    system = build_system(q)
    speeds = np.linspace(spec.start, spec.stop, 41)
    camp = campbell_analysis(q, speeds, spec.n_modes, system, linearise(system))
    f_max = 1.25 * q.b_n_used * spec.stop / 60
    crossings = [dict(c, line="1X") for c in camp.crossings_1x] + [dict(c, line="VC") for c in camp.crossings_vc]
    frames = int(spec.n)
    yield StudyStarted(
        "runup",
        frames,
        f"run-up {spec.start:g} to {spec.stop:g} rpm at {spec.accel_rad_s2:g} rad/s^2 ({duration:.3g} s simulated, "
        f"unbalance {q.unbalance_kgm:g} kg m, "
        + (
            f"A = {q.base_amplitude_m * 1e3:g} mm at {q.base_frequency_hz:g} Hz)"
            if q.base_amplitude_m > 0
            else "fixed foundation)"
        ),
        assumptions(q),
        dict(b_n=q.b_n_used, f_max_hz=f_max, crossings=crossings, duration_s=duration),
    )
    rec = RunUpRecord(q)
    frame_s = duration / frames
    spec_s = min(max(frame_s, 0.1), duration)  # the cascade's window: at least 0.1 s (10 Hz resolution)
    rows = []
    stopped = False
    try:
        for c in rec.chunks(duration, chunk_s=frame_s):
            if len(c.t) < 2:  # a last sliver of a step or two: nothing to draw
                continue
            t_all = np.concatenate(rec.ts)
            tail = t_all >= t_all[-1] - spec_s
            y_all = np.concatenate(rec.ys)
            f, a = amplitude_spectrum(t_all[tail], y_all[tail] - np.mean(y_all[tail]))
            f, a = peak_preserving(f, a, f_max, 200)
            rpm = rec.sim.system.speed.rpm(c.t)
            s_env, a_env = runup_envelope(c.t, c.values[:, 1], rpm, 0.05)
            row = dict(
                speed_rpm=float(np.mean(rpm)),
                t_s=float(c.t[-1]),
                env_speed_rpm=s_env.tolist(),
                env_amp_y_m=a_env.tolist(),
                spec_f_hz=f.tolist(),
                spec_a_m=a.tolist(),
                spectrum_window_s=spec_s,
                frame_rpm=(spec.stop - spec.start) / frames,
            )
            rows.append(row)
            yield StudyPoint("runup", len(rows), frames, [row])
    except StopRun:
        stopped = True
    res = rec.result(0.05)
    meta = dict(
        b_n=q.b_n_used,
        f_max_hz=f_max,
        crossings=crossings,
        duration_s=duration,
        envelope=dict(speed_rpm=res.speed_rpm.tolist(), amp_x_m=res.amp_x_m.tolist(), amp_y_m=res.amp_y_m.tolist()),
        peaks=res.peaks,
        diverged=res.diverged,
        divergence_speed_rpm=res.divergence_speed_rpm,
        n_steps=res.n_steps,
        dt_s=res.dt_s,
    )
    yield _finish("runup", spec, q, rows, meta, stopped, t0)


# ---------------------------------------------------------------------------------------------- Campbell
def _campbell(p: RotorParams, spec: StudySpec, workers, scheduler, tick_s, interrupt=None) -> Iterator:
    from .assembly import build_system
    from .modal import campbell, closed_clearance_modes, linearise

    t0 = time.perf_counter()
    speeds = spec.values()
    system = build_system(p)
    lin = linearise(system)
    yield StudyStarted(
        "campbell",
        len(speeds),
        f"Campbell diagram {spec.start:g} to {spec.stop:g} rpm ({len(speeds)} speeds, {spec.n_modes} modes, "
        f"{p.ring_model} ring), about static equilibrium and with the clearance closed",
        assumptions(p),
        dict(b_n=p.b_n_used),
    )
    rows = []
    stopped = False
    try:
        for s in speeds:
            camp = campbell(p, [s], spec.n_modes, system, lin)
            cc, k_b = closed_clearance_modes(p, s, system, lin)
            unstable = [
                dict(freq_hz=float(cc.frequencies_hz[j]), damping_ratio=float(cc.damping_ratios[j]), whirl=cc.whirl[j])
                for j in cc.unstable_modes()
            ]
            row = dict(
                speed_rpm=float(s),
                frequencies_hz=camp.frequencies_hz[0].tolist(),
                damping_ratios=camp.damping_ratios[0].tolist(),
                whirl=list(camp.whirl[0]),
                stable=bool(camp.stable[0]),
                closed_clearance_stable=not unstable,
                closed_clearance_unstable=unstable,
                closed_clearance_k_n_m=k_b,
            )
            rows.append(row)
            yield StudyPoint("campbell", len(rows), len(speeds), [row])
    except StopRun:
        stopped = True
    meta = dict(b_n=p.b_n_used, crossings=campbell_crossings_of(rows, p.b_n_used))
    yield _finish("campbell", spec, p, rows, meta, stopped, t0)


def campbell_crossings_of(rows: list, b_n: float) -> list:
    """Crossings of the rows' mode curves with 1X and the VC line (B_N x speed), each tagged with its line."""
    if len(rows) < 2:
        return []
    s = np.array([r["speed_rpm"] for r in rows])
    F = np.array([r["frequencies_hz"] for r in rows])
    whirl = [r["whirl"] for r in rows]
    return [dict(c, line="1X") for c in campbell_crossings(s, F, 1.0, whirl)] + [
        dict(c, line="VC") for c in campbell_crossings(s, F, b_n, whirl)
    ]


# ---------------------------------------------------------------------------------------------- bifurcation
def _bifurcation(p: RotorParams, spec: StudySpec, workers, scheduler, tick_s, interrupt=None) -> Iterator:
    from .analysis import classify
    from .bifurcation import poincare_payloads, run_poincare_case

    t0 = time.perf_counter()
    values = spec.values()
    payloads = poincare_payloads(p, values, spec.duration_s, spec.node, spec.max_discard_s)
    test = classify(np.zeros(0), np.zeros(0))["test"]
    yield StudyStarted(
        "bifurcation",
        len(values),
        f"bifurcation diagram over f_base {spec.start:g} to {spec.stop:g} Hz ({len(values)} runs, "
        f"A = {p.base_amplitude_m * 1e3:g} mm, {p.speed_rpm:g} rpm, {spec.duration_s:g} s steady window); {test}",
        assumptions(p),
        dict(test=test),
    )
    rows = []
    stopped = False
    cases = _cases(run_poincare_case, payloads, workers, scheduler, tick_s)
    try:
        for item in cases:
            if item is None:
                yield StudyTick(len(rows), len(values))
                continue
            rows.append(item[1])
            yield StudyPoint("bifurcation", len(rows), len(values), [item[1]])
    except StopRun:
        stopped = True
    finally:
        cases.close()
    rows.sort(key=lambda r: r["f_base_hz"])
    yield _finish("bifurcation", spec, p, rows, dict(test=test), stopped, t0)


# ---------------------------------------------------------------------------------------------- environment
def _environment(p: RotorParams, spec: StudySpec, workers, scheduler, tick_s, interrupt=None) -> Iterator:
    """One run in a foundation environment (rotor_core.environment), its progress as points of a hundred,
    its measured quantities as the result's meta and one row per bearing."""
    from .assembly import build_system
    from .environment import collect, environment_rows, environment_steps, record_names, summarise
    from .simulate import Simulation

    t0 = time.perf_counter()
    motion, table = spec.environment_motion(p)
    p = without_sine(p)  # the environment's motion replaces the base sine
    system = build_system(p)
    node = p.middle_node if spec.node is None else spec.node
    sim = Simulation(p, record=record_names(system, node), node=node, system=system, base_motion=motion)
    yield StudyStarted(
        "environment",
        100,
        f"{motion.kind} foundation motion, {spec.max_discard_s:g} s of lead-in and a {spec.duration_s:g} s record "
        f"at {p.speed_rpm:g} rpm, {sim.dt * 1e6:.3g} us steps",
        assumptions(p),
        dict(motion=motion.to_dict()),
    )
    chunks: list = []
    stopped = False
    done = 0
    try:
        for fraction in environment_steps(sim, spec.duration_s, spec.max_discard_s, chunks):
            now = int(100 * min(fraction, 1.0))
            if now > done:
                done = now
                yield StudyPoint("environment", done, 100, [])
    except StopRun:
        stopped = True
    if stopped:
        meta = dict(motion=motion.to_dict(), stopped_at_s=sim.t)
        rows: list = []
    else:
        meta = summarise(collect(sim, chunks, spec.max_discard_s), sim, table)
        rows = environment_rows(meta)
    yield _finish("environment", spec, p, rows, meta, stopped, t0)


# ---------------------------------------------------------------------------------------------- export
def scalar_rows(result: dict) -> tuple[list[str], list[list]]:
    """The study's rows flattened to a table (header, rows): one row per case, speed or Poincare sample."""
    kind, rows = result["kind"], result["rows"]
    if kind == "response":
        cols = [
            "base_frequency_hz",
            "base_amplitude_m",
            "status",
            "pp_x_m",
            "pp_y_m",
            "amplitude_ratio",
            "transmissibility",
            "growth_rate_1_s",
            "growth_frequency_hz",
            "settled",
            "wall_s",
        ]
        return cols, [[r.get(c) for c in cols] for r in rows]
    if kind == "bifurcation":
        cols = ["f_base_hz", "kind", "period", "k_01", "sample", "poincare_x_m", "poincare_y_m"]
        out = []
        for r in rows:
            xs, ys = r.get("poincare_x_m") or [None], r.get("poincare_y_m") or [None]
            for j, (x, y) in enumerate(zip(xs, ys)):
                out.append([r["f_base_hz"], r["kind"], r.get("period"), r.get("k_01"), j, x, y])
        return cols, out
    if kind == "campbell":
        n = max((len(r["frequencies_hz"]) for r in rows), default=0)
        cols = ["speed_rpm", "stable", "closed_clearance_stable"]
        cols += [f"mode{j}_{k}" for j in range(n) for k in ("hz", "zeta", "whirl")]
        out = []
        for r in rows:
            line = [r["speed_rpm"], r["stable"], r["closed_clearance_stable"]]
            for f, z, w in zip(r["frequencies_hz"], r["damping_ratios"], r["whirl"]):
                line += [f, z, w]
            out.append(line)
        return cols, out
    if kind == "environment":
        from .environment import ROW_COLUMNS

        return list(ROW_COLUMNS), [[r.get(c) for c in ROW_COLUMNS] for r in rows]
    env = result["meta"].get("envelope", {})
    cols = ["speed_rpm", "amp_x_m", "amp_y_m"]
    return cols, [list(v) for v in zip(env.get("speed_rpm", []), env.get("amp_x_m", []), env.get("amp_y_m", []))]


def study_csv(result: dict) -> str:
    """The study as CSV: a comment line with its assumptions and spec, then :func:`scalar_rows`."""
    import json

    buf = io.StringIO()
    buf.write(f"# rotor_core {result['kind']} study: {result['assumption_text']}; spec {json.dumps(result['spec'])}")
    buf.write(" (stopped early)\n" if result["stopped"] else "\n")
    cols, rows = scalar_rows(result)
    w = csv.writer(buf)
    w.writerow(cols)
    w.writerows([("" if v is None else f"{v:.9g}" if isinstance(v, float) else v) for v in row] for row in rows)
    return buf.getvalue()


def study_npz(result: dict, path: str) -> None:
    """The study as NPZ: each table column as an array, plus the whole study as JSON (``study_json``)."""
    import json

    from .report import jsonable

    cols, rows = scalar_rows(result)
    arrays = {}
    for j, c in enumerate(cols):
        col = [r[j] for r in rows]
        arrays[c] = (
            np.array(["" if v is None else v for v in col])
            if any(isinstance(v, str) for v in col)
            else (np.array([np.nan if v is None else v for v in col], dtype=float))
        )
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, study_json=np.array(json.dumps(jsonable(result))), **arrays)
