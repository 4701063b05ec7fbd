"""Frequency response: the paper's Figs. 11/13 sweep over f_base (or the Fig. 14 sweep over A).

A fixed-foundation reference case, then one steady run per value (the report's case runner,
:func:`rotor_core.studies.paper.run_trace_case`), each point carrying the peak-to-peak, the amplitude ratio (p-p
with base excitation over p-p on a fixed foundation, in the direction shaken) and the transmissibility (p-p / 2A);
a diverged case carries its growth rate and frequency. Before the time simulations, the harmonic-balance curve over
the same range (``harmonic_balance``), with its stability by Hill's method, within a wall-time budget.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

from ..analysis import amplitude_ratio
from ..analysis import transmissibility as transmissibility_of
from ..live import StopRun
from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register, run_study
from .events import StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick
from .spec import Spec, check_window, motion_said, step_ratio, study_motion

#: what a response sweep varies, in words with its unit
VARIABLES = {"base_frequency_hz": "base excitation frequency f_base [Hz]", "base_amplitude_m": "A [m]"}
#: the export table's columns
COLUMNS = [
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


@dataclass
class ResponseSpec(Spec):
    """``start``..``stop``: f_base [Hz] or A [m] (``variable``), ``n`` cases."""

    variable: str = "base_frequency_hz"  # base_frequency_hz or base_amplitude_m
    duration_s: float = 0.5  # steady window per case [s]
    max_discard_s: float = 4.0  # longest start-up discarded while waiting to settle [s]
    harmonic_balance: bool = True  # draw the harmonic-balance curve first (rotor_core.frequency)
    hb_points: int = 60  # points of that curve
    hb_order: int | None = None  # one lattice order for all (None: frequency.default_orders)
    hb_budget_s: float = 60.0  # wall time the curve may take; past it the time simulations go on alone
    # a foundation motion on top of the swept sine (tones or random motion, as rotor_core.environment's
    # motion_from_spec takes it; {}: the sine alone); the fixed-foundation reference has none
    motion: dict = field(default_factory=dict)

    def swept_name(self) -> str:
        return self.variable

    def check_kind(self, p: RotorParams) -> None:
        check_window("steady window", self.duration_s, 100.0)
        if self.variable not in VARIABLES:
            raise ValueError(f"variable: must be one of {', '.join(VARIABLES)}, got {self.variable!r}")
        if self.start <= 0:
            raise ValueError(f"from: the swept {VARIABLES[self.variable]} must be > 0, got {self.start:g}")
        if self.variable == "base_frequency_hz" and p.base_amplitude_m <= 0:
            raise ValueError("base excitation amplitude: must be > 0 for a sweep over f_base")
        self.motion_at(p)

    def motion_at(self, p: RotorParams):
        """The motion on top of the sine, made for ``p`` (None: none); ValueError (one line)."""
        return study_motion(self.motion, p, self.duration_s, "frequency response", steady=True)

    def estimated_steps(self, p: RotorParams) -> int:
        ratio = step_ratio(p, self.motion_at(p))
        return math.ceil(ratio * p.estimated_steps(self.duration_s + self.max_discard_s)) * (int(self.n) + 1)


def response_axis(p: RotorParams) -> str:
    """The direction the foundation shakes in ('y' for 'y' and 'xy'): the axis the amplitude ratio is taken on."""
    return "x" if p.base_direction == "x" else "y"


class Response(StudyKind):
    name = "response"
    title = "frequency response"
    spec = ResponseSpec

    def run(self, p: RotorParams, spec: ResponseSpec, ctx: Context) -> Iterator:
        # the report's case runner: p-p at midspan, growth fitted on midspan and both bearing nodes (a conical
        # mode, such as the skew ring's backward one, has its node at midspan)
        from .paper import run_trace_case

        t0 = time.perf_counter()
        values = spec.values()
        axis = response_axis(p)
        base = dict(p.values())
        base.pop("name", None)

        motion = spec.motion_at(p)

        def payload(i, overrides, moved=True):
            return dict(
                key=i,
                preset="paper",  # every value is in the overrides: the preset only names the defaults replaced
                overrides=overrides,
                duration_s=spec.duration_s,
                discard_s="auto",
                max_discard_s=spec.max_discard_s,
                traces=False,
                **({"motion": dict(spec.motion)} if spec.motion and moved else {}),
            )

        payloads = [payload(0, dict(base, base_amplitude_m=0.0), moved=False)]  # the fixed foundation's
        payloads += [payload(i + 1, dict(base, **{spec.variable: v})) for i, v in enumerate(values)]
        fixed = (
            f"A = {p.base_amplitude_m * 1e3:g} mm"
            if spec.variable == "base_frequency_hz"
            else f"f_base = {p.base_frequency_hz:g} Hz"
        ) + motion_said(motion)
        yield StudyStarted(
            self.name,
            len(values),
            f"frequency response over {VARIABLES[spec.variable]} {spec.start:g} to {spec.stop:g} ({len(values)} "
            f"cases, {fixed}, {p.speed_rpm:g} rpm, {spec.duration_s:g} s steady window), plus a fixed-foundation "
            f"reference; amplitude ratio on {axis}",
            assumptions(p),
            dict(variable=spec.variable, axis=axis, values=values, **({"motion": motion.to_dict()} if motion else {})),
        )
        rows, waiting, ref = [], [], None
        stopped = False
        curve: list = []
        jumps: list = []
        hb_said = ""  # what the harmonic-balance curve last said of itself (its orders, or where and why it stopped)
        cases = None
        try:
            if spec.harmonic_balance and motion is not None and motion.kind != "tones":
                # said, not dropped: the lattice's base frequencies are the sine's, the VC's and the speed's
                hb_said = (
                    f"harmonic balance: not drawn: {motion.kind} motion has no lattice (tones do: each a base "
                    "frequency); the time simulations carry it"
                )
                yield StudyCurve("response", [], True, [], hb_said)
            elif spec.harmonic_balance:
                try:
                    for event in hb_curve(p, spec, axis, ctx.interrupt):
                        curve += event.rows
                        jumps = event.jumps
                        hb_said = event.text
                        yield event
                except ValueError as e:  # a lattice refused (its memory) or a tone it cannot take: said, and the
                    # time simulations follow
                    hb_said = f"harmonic balance: not drawn: {e}"
                    yield StudyCurve("response", [], True, list(jumps), hb_said)
            cases = ctx.cases(run_trace_case, payloads)
            for item in cases:
                if item is None:
                    yield StudyTick(len(rows), len(values))
                    continue
                i, case = item
                if i == 0:
                    ref = case
                else:
                    waiting.append(response_row(values[i - 1], case, p, spec.variable, axis))
                if ref is None:
                    continue
                ref_pp = ref.get(f"pp_{axis}_m") if ref.get("status") == "ok" else None
                new = [with_ratio(r, ref_pp) for r in waiting]
                waiting = []
                rows += new
                if new:
                    yield StudyPoint(self.name, len(rows), len(values), new)
        except StopRun:
            stopped = True
        finally:
            if cases is not None:
                cases.close()
        rows.sort(key=lambda r: r["value"])
        meta = dict(
            variable=spec.variable,
            axis=axis,
            **({"motion": motion.to_dict()} if motion else {}),
            harmonic_balance=curve,
            hb_jumps=jumps,
            hb_said=hb_said,
            reference=None
            if ref is None
            else dict(status=ref.get("status"), pp_x_m=ref.get("pp_x_m"), pp_y_m=ref.get("pp_y_m")),
        )
        yield finish(spec, p, rows, meta, stopped, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        return list(COLUMNS), [[r.get(c) for c in COLUMNS] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        from ..report.study_figures import why_no_steady_state

        rows, meta = result["rows"], result["meta"]
        if not rows:
            return "no points"
        ok = [r for r in rows if r["status"] == "ok"]
        bad = [r for r in rows if r["status"] != "ok"]
        unit, scale = ("Hz", 1.0) if meta["variable"] == "base_frequency_hz" else ("mm", 1e3)
        parts = []
        if ok:
            top = max(ok, key=lambda r: r["transmissibility"])
            pp = top["pp_" + top["axis"] + "_m"]
            parts.append(
                f"largest transmissibility {top['transmissibility']:.3g} (the paper's amplitude ratio "
                f"{top['amplitude_ratio']:.3g}, p-p {pp * 1e6:.3g} um) at {top['value'] * scale:.4g} {unit}"
            )
        ref = meta.get("reference") or {}
        ref_pp = ref.get(f"pp_{meta['axis']}_m") if ref.get("status") == "ok" else None
        parts.append(
            f"the paper's amplitude ratio divides by the fixed-foundation p-p {meta['axis']} of "
            f"{ref_pp * 1e6:.3g} um (the varying compliance alone)"
            if ref_pp
            else "no fixed-foundation reference, so no amplitude ratio"
        )
        if bad:
            parts.append(
                f"{len(bad)} of {len(rows)} without a steady state: "
                + "; ".join(f"{r['value'] * scale:.4g} {unit} {why_no_steady_state(r)}" for r in bad[:6])
            )
        if meta.get("hb_said"):
            curve = meta.get("harmonic_balance") or []
            parts.append(f"{meta['hb_said']} ({len(curve)} points drawn)")
        return "; ".join(parts)

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf
        from ..report.figures import _bk, source

        _, _, layouts = _bk()
        rows, meta = result["rows"], result["meta"]
        variable = meta["variable"]
        curve = meta.get("harmonic_balance") or []
        figs = sf.response_plots(
            source(**sf.response_columns(rows, variable)),
            source(**sf.response_diverged_columns(rows, variable)),
            variable,
            hb_src=source(**sf.hb_columns(curve, variable)) if curve else None,
            jump_src=source(**sf.jump_columns(meta.get("hb_jumps", []), curve, variable)) if curve else None,
        )
        return [layouts.row(*figs)]


def hb_curve(p: RotorParams, spec: ResponseSpec, axis: str, interrupt=None) -> Iterator[StudyCurve]:
    """The harmonic-balance curve over the study's range, point by point: the :mod:`.frc` study (natural
    continuation, each point's amplitude ratio against the harmonic balance's own fixed-foundation solution and
    its stability by Hill's method) within the spec's budget, its events as :class:`StudyCurve`."""
    from .frc import FrcSpec, row_key

    n = max(int(spec.hb_points), 2)
    # Hill's method alone: the live curve is drawn within its budget, and a monodromy takes seconds a point
    frc = FrcSpec(
        spec.start,
        spec.stop,
        n,
        variable=spec.variable,
        order=spec.hb_order,
        budget_s=spec.hb_budget_s,
        stability="hill",
        motion=dict(spec.motion),  # tones: each a base frequency of the lattice
    )
    key = row_key(spec.variable)
    text, jumps = "", []
    events = run_study(p, frc, Context(interrupt=interrupt))
    try:
        for e in events:
            if isinstance(e, StudyStarted):
                orders = ", ".join(f"{k} {v}" for k, v in e.meta["orders"].items())
                text = (
                    f"harmonic balance: orders {orders}, {n} points, stability by Hill's method (solid stable, "
                    f"dashed unstable), time budget {spec.hb_budget_s:g} s"
                )
            elif isinstance(e, StudyPoint):
                # the response's rows: the swept value as ``value``; not computed (no convergence) draws unstable
                rows = [dict(r, value=r.pop(key), stable=bool(r["stable"])) for r in e.rows]
                jumps = e.so_far["jumps"]
                if interrupt is not None and interrupt():  # the caller's Stop, inside the point or after it
                    rows = [r for r in rows if r["converged"]]
                    yield StudyCurve(
                        "response", rows, True, list(jumps), f"harmonic balance stopped after {e.done - 1} points"
                    )
                    return
                yield StudyCurve("response", rows, e.done >= e.total, list(jumps), text)
            elif isinstance(e, StudyDone) and e.stopped:
                done = len(e.result["rows"])
                yield StudyCurve(
                    "response",
                    [],
                    True,
                    list(jumps),
                    f"harmonic balance stopped after {done} of {n} points: {e.wall_s:.0f} s, above its "
                    f"{spec.hb_budget_s:g} s budget; the time simulations follow",
                )
    finally:
        events.close()


def response_row(value, case, p, variable, axis) -> dict:
    """One case's row (the fixed-foundation reference not yet known: its amplitude ratio is NaN)."""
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
    return with_ratio(row, None)


def with_ratio(row: dict, ref_pp) -> dict:
    """``row`` with its amplitude ratio against the fixed-foundation p-p ``ref_pp`` (NaN when there is none)."""
    pp = row[f"pp_{row['axis']}_m"]
    ok = row["status"] == "ok" and ref_pp is not None and ref_pp > 0
    return dict(row, amplitude_ratio=amplitude_ratio(pp, ref_pp) if ok else math.nan)


register(Response())
